"""The cases of issue 27, each through a real ``uuvkit`` process: a one-line exit-2 error naming
the file and the field (or a correct result), within 2 s of CPU time and 500 MB.

The inputs are the regression corpus ``fuzz/crashes/issue27-*`` (written by
``fuzz/make_corpus.py``; its first byte says the reader), put where a scene or
``check-mission`` names them. Each process runs with its address space capped
(``RLIMIT_AS``, :data:`ADDRESS_SPACE`), so an allocation bomb dies as a MemoryError (exit 70,
an internal error: a failure here), and its peak resident memory and CPU time come from
``os.wait4``. CPU time, not wall time: the suite shares two cores with others, and a process
waiting for a core is not slow (a loaded machine's cache misses still add some: the best of
three runs counts).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from benchmarks.long_path import survey_document
from hardening_helpers import SCENE_TOML, path_document, write_json

FUZZ = Path(__file__).resolve().parents[2] / "fuzz" / "crashes"
UUVKIT = str(Path(sys.executable).parent / "uuvkit")
#: Address space of each process: the imports of numpy, numba and xarray map about 1 GB of it
#: (not resident); 500 MB resident is checked separately.
ADDRESS_SPACE = 2 * 1024**3
MAX_RSS_MB = 500.0
MAX_CPU_S = 2.0
ORIGIN = "54.33,10.15"


@dataclass(frozen=True)
class Case:
    name: str
    argv: list[str]
    expect: list[str]  # substrings of the one line (file and field)
    codes: tuple[int, ...] = (2,)
    files: dict[str, bytes] = field(default_factory=dict)


def corpus(name: str) -> bytes:
    """A kept input without its first (reader-choosing) byte: the file itself."""
    return (FUZZ / f"issue27-{name}").read_bytes()[1:]


SCENE_HEAD = ('name = "t"\nstart = [-8.0, 0.0, -3.0]\ngoal = [8.0, 0.0, -3.0]\n'
              "[bounds]\nmin = [-10.0, -10.0, -12.0]\nmax = [10.0, 10.0, 0.0]\n"
              "[origin]\nlatitude = 54.33\nlongitude = 10.15\n")


def scene_with(table: str, file: str, data: bytes) -> dict[str, bytes]:
    return {"scene.toml": (SCENE_HEAD + table.format(file=file)).encode(), file: data}


TERRAIN = '[terrain]\nfile = "{file}"\n'
CURRENT = '[current]\nfile = "{file}"\n'
MESH = '[[obstacles]]\ntype = "mesh"\nfile = "{file}"\n'


def terrain_case(name: str, file: str) -> Case:
    return Case(f"terrain-{name}", ["scene", "check", "scene.toml"],
                ["scene.toml", "terrain.file", file], files=scene_with(TERRAIN, file,
                                                                       corpus(name)))


def geotiff_case(name: str, cut: slice, flip: tuple[int, ...] = ()) -> Case:
    """A corrupt copy of the GeoTIFF seed: ``cut`` of its bytes, bytes ``flip`` inverted. GDAL
    printed its own "Warning 1: TIFFReadDirectory..." lines besides uuvkit's one."""
    data = bytearray((FUZZ.parent / "corpus" / "terrain-geotiff").read_bytes()[1:][cut])
    for at in flip:
        data[at] ^= 0xFF
    return Case(f"geotiff-{name}", ["scene", "check", "scene.toml"],
                ["scene.toml", "terrain.file", "bad.tif"],
                files=scene_with(TERRAIN, "bad.tif", bytes(data)))


def mission_case(name: str, file: str, field_name: str) -> Case:
    return Case(f"mission-{name}", ["check-mission", file, "--scene", "holed-wall",
                                    "--origin", ORIGIN], [file, field_name],
                files={file: corpus(name)})


CASES = [
    terrain_case("netcdf-100000x100000", "big.nc"),
    terrain_case("netcdf-20000x20000", "big.nc"),
    terrain_case("geotiff-100000x100000", "big.tif"),
    geotiff_case("data-cut", slice(0, -30)),  # printed "Warning 1: ...StripByteCounts"
    geotiff_case("header-only", slice(0, 100)),
    geotiff_case("tags-garbled", slice(None), flip=tuple(range(20, 200, 7))),
    terrain_case("asc-ncols-inf", "grid.asc"),
    terrain_case("asc-100000x100000", "grid.asc"),
    terrain_case("asc-cellsize-1e308", "grid.asc"),
    Case("current-1e9-times", ["scene", "check", "scene.toml"],
         ["scene.toml", "current.file", "declares dimension 'time'"],
         files=scene_with(CURRENT, "c.nc", corpus("current-1e9-times"))),
    # a one-byte change in a netCDF-4 file hung the HDF5 library (netCDF4 and h5py alike)
    terrain_case("hdf5-heap-free-space-0", "seabed.nc"),
    Case("current-hdf5-heap-free-space-0", ["scene", "check", "scene.toml"],
         ["scene.toml", "current.file", "c.nc", "corrupt HDF5"],
         files=scene_with(CURRENT, "c.nc", corpus("hdf5-heap-free-space-0"))),
    Case("current-1e300", ["scene", "check", "scene.toml"],
         ["scene.toml", "current.file", "c.nc"],
         files=scene_with(CURRENT, "c.nc", corpus("current-1e300"))),
    Case("stl-truncated", ["scene", "check", "scene.toml"],
         ["scene.toml", "obstacles[0].file", "part.stl", "truncated"],
         files=scene_with(MESH, "part.stl", corpus("stl-truncated"))),
    mission_case("plan-frame-three", "m.plan", "mission.items[0].frame"),
    mission_case("plan-frame-null", "m.plan", "mission.items[0].frame"),
    mission_case("plan-frame-3.9", "m.plan", "mission.items[0].frame"),
    mission_case("plan-altitude-1e308", "m.plan", "mission.items[1].altitude"),
    mission_case("waypoints-nan-altitude", "m.waypoints", "line 4.altitude"),
    mission_case("geojson-coordinates-5", "m.geojson", "features[0].geometry.coordinates"),
    mission_case("geojson-geometry-null", "m.geojson", "items"),
    mission_case("geojson-altitude-null", "m.geojson", "features[0].geometry.coordinates"),
    mission_case("geojson-features-7", "m.geojson", "features"),
    Case("bounds-1e9", ["plan", "b.toml", "--iterations", "5", "--out", "o"],
         ["b.toml", "bounds.min", "within 1e+07 m"],
         files={"b.toml": SCENE_TOML.replace("[-1.0, -5.0, -10.0]", "[-1e9, -1e9, -1e9]")
                .encode()}),
    Case("bounds-1e308", ["plan", "b.toml", "--iterations", "5", "--out", "o"],
         ["b.toml", "bounds.min"],
         files={"b.toml": SCENE_TOML.replace("[-1.0, -5.0, -10.0]", "[-1e308, -1e308, -1e308]")
                .encode()}),
    Case("experiment-runs-1e9", ["experiment", "table6", "--runs", "1000000000", "--out", "o"],
         ["--runs", "10000"]),
    Case("out-below-a-file", ["plan", "s.toml", "--iterations", "5", "--out", "f/sub"],
         ["f/sub", "is below the file"], files={"s.toml": SCENE_TOML.encode(), "f": b"x"}),
    Case("out-in-a-system-folder", ["plan", "s.toml", "--iterations", "5", "--out",
                                    "/proc/uuvkit-out"],
         ["/proc/uuvkit-out", "cannot write"], files={"s.toml": SCENE_TOML.encode()}),
    Case("out-holding-a-users-tmp", ["plan", "s.toml", "--iterations", "5", "--out", "u"],
         ["u", "holds other files (.backup.tmp)"],
         files={"s.toml": SCENE_TOML.encode(), "u/.backup.tmp": b"x\n"}),
]


def _wpl(*points: tuple[float, float, float]) -> bytes:
    """A QGC WPL mission: home, then ``(latitude, longitude, altitude)`` waypoints."""
    rows = ["QGC WPL 110", "0\t1\t0\t16\t0\t0\t0\t0\t54.33\t10.15\t0\t1"]
    rows += [f"{k}\t0\t3\t16\t0\t0\t0\t0\t{lat}\t{lon}\t{alt}\t1"
             for k, (lat, lon, alt) in enumerate(points, start=1)]
    return ("\n".join(rows) + "\n").encode()


MISSION = _wpl((54.33, 10.15, -5.0), (54.33, 10.1501, -5.0))
FLY = ["fly", "m.waypoints", "--scene", "holed-wall", "--origin", ORIGIN, "--out", "o"]
SURVEY = ["survey", "ridge-crossing", "--area", "0,0 10,0 10,10", "--altitude", "10", "--fov",
          "70", "--out", "o"]


def _with(argv: list[str], option: str, value: str) -> list[str]:
    """``argv`` with ``option``'s value replaced (or the option added)."""
    out = list(argv)
    if option in out:
        out[out.index(option) + 1] = value
    else:
        out[-2:-2] = [option, value]
    return out


#: uuvkit fly and survey (added after the issue): bad inputs refused before any work, and
#: nothing written
FLY_SURVEY_CASES = [
    Case("fly-nan-altitude", FLY, ["m.waypoints", "line 4.altitude"],
         files={"m.waypoints": corpus("waypoints-nan-altitude")}),
    Case("fly-plan-frame-null", ["fly", "m.plan", *FLY[2:]],
         ["m.plan", "mission.items[0].frame"], files={"m.plan": corpus("plan-frame-null")}),
    Case("fly-a-leg-of-1000-km", FLY, ["m.waypoints", "legs", "longer than"],
         files={"m.waypoints": _wpl((54.33, 10.15, -5.0), (63.33, 10.15, -5.0))}),
    Case("fly-lookahead-0", _with(FLY, "--lookahead", "0"), ["--lookahead", "> 0"],
         files={"m.waypoints": MISSION}),
    Case("fly-acceptance-nan", _with(FLY, "--acceptance", "nan"), ["--acceptance", "finite"],
         files={"m.waypoints": MISSION}),
    Case("fly-start-time-inf", _with(FLY, "--start-time", "inf"), ["--start-time", "finite"],
         files={"m.waypoints": MISSION}),
    Case("fly-bad-vehicle", _with(FLY, "--vehicle", "boat.toml"), ["boat.toml", "TOML"],
         files={"m.waypoints": MISSION, "boat.toml": b"mass = [\n"}),
    Case("fly-plan-version-99", _with(FLY, "--plan", "v99.json"), ["v99.json", "version"],
         files={"m.waypoints": MISSION}),
    Case("fly-out-below-a-file", _with(FLY, "--out", "f/sub"), ["f/sub", "below the file"],
         files={"m.waypoints": MISSION, "f": b"x"}),
    Case("survey-altitude-1e308", _with(SURVEY, "--altitude", "1e308"),
         ["--altitude", "not within the scene's bounds"]),
    Case("survey-overlap-0.999999", _with(SURVEY, "--overlap", "0.999999"),
         ["--area", "knots", "path.json"]),
    Case("survey-fov-1e-9", _with(SURVEY, "--fov", "1e-9"), ["--area", "more than"]),
    Case("survey-area-nan", _with(SURVEY, "--area", "0,0 nan,0 10,10"), ["--area", "finite"]),
    Case("survey-area-geometry-null", _with(SURVEY, "--area", "a.geojson"), ["a.geojson"],
         files={"a.geojson": corpus("geojson-geometry-null")}),
    Case("survey-bad-vehicle", _with(SURVEY, "--vehicle", "boat.toml"), ["boat.toml", "TOML"],
         files={"boat.toml": b"mass = [\n"}),
    Case("survey-out-below-a-file", _with(SURVEY, "--out", "f/sub"), ["f/sub", "below the file"],
         files={"f": b"x"}),
]


def _documents(folder: Path) -> None:
    """The path/track/params documents of the version and bad-obstacle cases."""
    write_json(folder / "v99.json", path_document(version=99))
    bad = json.loads(json.dumps(path_document()))  # a copy: the helper shares its scene
    bad["scene"]["obstacles"][0]["radius"] = -1.0
    write_json(folder / "bad.json", bad)
    params = json.loads(Path(__file__).resolve().parents[2].joinpath(
        "fuzz", "corpus", "params-pid").read_bytes()[1:])
    params["version"] = 99
    write_json(folder / "params.json", params)


DOCUMENT_CASES = [
    Case("path-version-99", ["track", "v99.json", "--controller", "pid", "--out", "o"],
         ["v99.json", "version"]),
    Case("params-version-99", ["track", "ok.json", "--controller", "pid", "--params",
                               "params.json", "--out", "o"], ["params.json", "version"]),
    Case("view-bad-obstacle", ["view", "bad.json", "--out", "o/view.html"],
         ["bad.json", "scene.obstacles[0].radius"]),
]


#: The measuring launcher: a small Python process forks the case's uuvkit, caps its address
#: space and reports its rusage. Measured from the pytest worker directly, a forked child's
#: peak RSS starts at the worker's own (Linux keeps the pre-exec image's high-water mark in
#: ru_maxrss: a worker grown to 550 MB made every case read 554 MB).
LAUNCHER = """
import json, os, resource, subprocess, sys
cap, out, err, argv = int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4:]
def limit():
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
with open(out, "wb") as o, open(err, "wb") as e:
    proc = subprocess.Popen(argv, stdout=o, stderr=e, preexec_fn=limit)
    _, status, usage = os.wait4(proc.pid, 0)
print(json.dumps([os.waitstatus_to_exitcode(status), usage.ru_utime + usage.ru_stime,
                  usage.ru_maxrss / 1024.0]))
"""


def run(folder: Path, argv: list[str]) -> tuple[int, str, str, float, float]:
    """``uuvkit argv`` in ``folder`` with the address space capped: exit code, stdout,
    stderr, CPU seconds and peak resident MB (of the uuvkit process alone)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out, err = folder / ".stdout", folder / ".stderr"
    report = subprocess.run([sys.executable, "-c", LAUNCHER, str(ADDRESS_SPACE), str(out),
                             str(err), UUVKIT, *argv], cwd=folder, env=env, check=True,
                            capture_output=True, text=True)
    code, cpu, rss = json.loads(report.stdout)
    return int(code), out.read_text(), err.read_text(), float(cpu), float(rss)


def _materialise(folder: Path, case: Case) -> None:
    for name, data in case.files.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_bytes(data)


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES + DOCUMENT_CASES + FLY_SURVEY_CASES,
                         ids=lambda c: c.name)
def test_each_case_is_one_line_exit_2_within_2_s_and_500_mb(case: Case, tmp_path: Path):
    _materialise(tmp_path, case)
    _documents(tmp_path)
    write_json(tmp_path / "ok.json", path_document())
    before = sorted(p.name for p in tmp_path.rglob("*"))
    code, _, err, cpu, rss = run(tmp_path, case.argv)
    lines = err.splitlines()
    assert code in case.codes, (code, err)
    assert len(lines) == 1 and lines[0].startswith("uuvkit: "), err
    assert "internal error" not in err and "Warning" not in err, err
    for text in case.expect:
        assert text in lines[0], (text, lines[0])
    for _ in range(2):  # a loaded machine's cache misses: the best of three runs counts
        if cpu < MAX_CPU_S:
            break
        cpu = min(cpu, run(tmp_path, case.argv)[3])
    assert cpu < MAX_CPU_S, f"{cpu:.2f} s of CPU"
    assert rss < MAX_RSS_MB, f"{rss:.0f} MB resident"
    after = sorted(p.name for p in tmp_path.rglob("*") if not p.name.startswith(".std"))
    assert after == [n for n in before if not n.startswith(".std")]  # nothing written
    if case.name == "out-holding-a-users-tmp":
        assert (tmp_path / "u" / ".backup.tmp").read_bytes() == b"x\n"


#: command -> (argv with the output folder as {out}, exit code): export and view give a
#: result, track refuses the 5 days its reference would last at 0.2 m/s (the issue: all three
#: asked for 74.5 GiB).
LONG_PATH = {
    "export": (["export", "long.json", "--format", "qgc-plan", "--out", "{out}"], 0),
    "view": (["view", "long.json", "--out", "{out}/view.html"], 0),
    "track": (["track", "long.json", "--controller", "pid", "--out", "{out}"], 2),
}


@pytest.mark.slow
@pytest.mark.parametrize("command", LONG_PATH)
def test_a_path_of_100k_knots_within_2_s_and_500_mb(command: str, tmp_path: Path):
    write_json(tmp_path / "long.json", survey_document(100_000))
    argv, expected = LONG_PATH[command]
    code, out, err, cpu, rss = run(tmp_path, [a.format(out="o") for a in argv])
    assert code == expected, (code, err)
    if expected:
        assert len(err.splitlines()) == 1 and "--speed" in err and "samples" in err, err
        # the file and its field first: the path's length is the problem, the speed the remedy
        assert err.startswith("uuvkit: long.json: knots: the path is too long to track"), err
        assert not (tmp_path / "o").exists()
    elif command == "export":
        from uuvkit.export.formats import read_mission

        mission = read_mission(tmp_path / "o" / "mission.plan")
        assert 200 <= len(mission.latitude) <= 1000, out  # two or more per line, not 10^5
        assert "every leg certified" in out
    else:
        assert (tmp_path / "o" / "view.html").stat().st_size > 0
    for again in range(2):  # a loaded machine's cache misses: the best of three runs counts
        if cpu < MAX_CPU_S:
            break
        cpu = min(cpu, run(tmp_path, [a.format(out=f"again{again}") for a in argv])[3])
    assert cpu < MAX_CPU_S, f"{cpu:.2f} s of CPU"
    assert rss < MAX_RSS_MB, f"{rss:.0f} MB resident"


def _leg_file(folder: Path, axis: str) -> Path:
    """A scene whose cylinder (axis ``axis``) stands across the middle leg of a mission."""
    from uuvkit.export.formats import Mission, qgc_wpl
    from uuvkit.scene.geodesy.frame import LocalFrame

    (folder / "scene.toml").write_text(
        'name = "axis"\nstart = [0.0, -6.0, -5.0]\ngoal = [10.0, -6.0, -5.0]\n'
        "bounds = { min = [-1.0, -8.0, -10.0], max = [11.0, 8.0, 0.0] }\n"
        "[origin]\nlatitude = 54.33\nlongitude = 10.15\n"
        f'[[obstacles]]\ntype = "cylinder"\ncenter = [5.0, 0.0, -5.0]\nradius = 1.5\n'
        f"axis = {axis}\n")
    points = np.array([[0.0, -6.0, -5.0], [5.0, -3.0, -5.0], [5.0, 3.0, -5.0],
                       [10.0, -6.0, -5.0]])
    mission = Mission(points=points, frame=LocalFrame(latitude=54.33, longitude=10.15),
                      speed=0.5)
    file = folder / "m.waypoints"
    file.write_text(qgc_wpl(mission) + "\n")  # a trailing blank line: still a valid file
    return file


@pytest.mark.slow
def test_a_cylinder_with_a_tiny_axis_is_not_certified_through():
    # issue 27: axis [0, 0, 1e-200] certified "safe, smallest clearance 0.5000 m"; with the unit
    # axis the same leg is UNSAFE at -1.50 m. Both now say UNSAFE at the same clearance.
    import tempfile

    verdicts = []
    for axis in ("[0.0, 0.0, 1.0]", "[0.0, 0.0, 1e-200]", "[0.0, 0.0, 1e200]"):
        with tempfile.TemporaryDirectory() as folder:
            mission = _leg_file(Path(folder), axis)
            code, out, err, cpu, rss = run(Path(folder), ["check-mission", str(mission),
                                                          "--scene", "scene.toml"])
            assert code == 1, (code, out, err)
            leg = next(line for line in out.splitlines() if line.startswith("leg 1 "))
            verdicts.append(leg)
            assert rss < MAX_RSS_MB
    assert "UNSAFE" in verdicts[0] and "-1.4" in verdicts[0], verdicts  # 1.5 m inside
    assert verdicts[1] == verdicts[0] and verdicts[2] == verdicts[0], verdicts


def test_the_largest_path_json_plan_writes_is_read_back():
    """Limits and sample spacing agree: the dense samples a path.json can hold, at the widest
    text each takes, fit in what every command reads (a 5 km robust plan wrote 18.4 MB and
    was refused at 16 MiB)."""
    from uuvkit.io import MAX_RESULT_BYTES
    from uuvkit.planning.result import MAX_DENSE_SAMPLES, SAMPLE_JSON_BYTES

    widest = json.dumps({"samples": [[-123456.78901234567, -1.2345678901234567e-05,
                                      -9876.543210987654]]}, indent=2)
    per_sample = len(widest) - len(json.dumps({"samples": []}, indent=2))
    assert per_sample <= SAMPLE_JSON_BYTES
    assert MAX_DENSE_SAMPLES * SAMPLE_JSON_BYTES < MAX_RESULT_BYTES / 2  # room for the rest
