"""A corpus of malformed inputs for every command: one line on stderr naming the file, the field
and the problem, exit code 2, and no file written.

Each case is run in-process through ``uuvkit.cli.main.main`` (fast); ``test_cli_subprocess.py``
runs a few through a real process.
"""

from __future__ import annotations

import json
import os
import random
import re

import pytest
from hardening_helpers import (
    SCENE,
    SCENE_TOML,
    path_document,
    run_cli,
    tree,
    vehicle_toml,
)


def _sub(text: str, pattern: str, replacement: str) -> str:
    out, count = re.subn(pattern, replacement, text, count=1, flags=re.M)
    assert count == 1, pattern  # the corpus must really change the file it claims to change
    return out


def _garbage(n: int = 600, seed: int = 7) -> bytes:
    rng = random.Random(seed)
    return bytes(rng.randrange(256) for _ in range(n))


def _deep(depth: int) -> str:
    return "[" * depth + "]" * depth


S = SCENE_TOML
#: name -> (file bytes, text the one-line message must contain)
SCENE_CASES: dict[str, tuple[bytes, str]] = {
    "wrong type": (_sub(S, r"^start = .*$", 'start = "here"').encode(), "start: must be"),
    "short vector": (_sub(S, r"^start = .*$", "start = [0.0, 0.0]").encode(), "start"),
    "empty list": (_sub(S, r"^start = .*$", "start = []").encode(), "start"),
    "bool as number": (_sub(S, r"^radius = .*$", "radius = true").encode(),
                       "obstacles[0].radius"),
    "nan": (_sub(S, r"^goal = .*$", "goal = [nan, 0.0, -5.0]").encode(), "goal"),
    "infinity": (_sub(S, r"^radius = .*$", "radius = inf").encode(), "obstacles[0].radius"),
    "overflow to infinity": (_sub(S, r"^radius = .*$", "radius = 1e400").encode(),
                             "obstacles[0].radius"),
    "negative size": (_sub(S, r"^radius = .*$", "radius = -1.0").encode(),
                      "obstacles[0].radius"),
    "zero size": (_sub(S, r"^radius = .*$", "radius = 0.0").encode(), "obstacles[0].radius"),
    "negative clearance": (_sub(S, r"^clearance = .*$", "clearance = -0.5").encode(),
                           "clearance"),
    "empty bounds": (_sub(S, r"^bounds = .*$", "bounds = { min = [], max = [] }").encode(),
                     "bounds.min"),
    "inverted bounds": (_sub(S, r"^bounds = .*$",
                             "bounds = { min = [11.0, 5.0, 0.0], max = [-1.0, -5.0, -10.0] }"
                             ).encode(), "bounds"),
    "start inside obstacle": (_sub(S, r"^start = .*$", "start = [5.0, 2.0, -5.0]").encode(),
                              "start: inside obstacles[0]"),
    "goal outside bounds": (_sub(S, r"^goal = .*$", "goal = [50.0, 0.0, -5.0]").encode(),
                            "goal: outside the bounds"),
    "integer beyond 64 bits": (_sub(S, r"^goal = .*$", "goal = [1" + "0" * 30 + ", 0, -5]"
                                    ).encode(), "goal[0]: integer out of the 64-bit range"),
    "duplicated key": (S.replace('name = "probe"', 'name = "probe"\nname = "again"').encode(),
                       "malformed TOML"),
    "unknown key": ((S + 'colour = "red"\n').replace("[[obstacles]]", "")
                    .replace('type = "sphere"', "").replace("center = [5.0, 2.0, -5.0]", "")
                    .replace("radius = 1.0", "").encode(), "colour: unknown field"),
    "unknown obstacle key": ((S + 'colour = "red"\n').encode(),
                             "obstacles[0].colour: unknown field"),
    "unknown obstacle type": (S.replace('"sphere"', '"pyramid"').encode(),
                              "obstacles[0].type: unknown obstacle type 'pyramid'"),
    "missing key": (_sub(S, r"^goal = .*$", "").encode(), "goal: missing"),
    "obstacles not a list": (S.split("[[obstacles]]")[0].replace(
        "clearance = 0.0", 'obstacles = "many"\nclearance = 0.0').encode(), "obstacles"),
    "too many obstacles": ((S.split("[[obstacles]]")[0] + "obstacles = [" + ", ".join(
        ['{type = "sphere", center = [5.0, 4.0, -9.0], radius = 0.1}'] * 10_001) + "]\n"
                            ).encode(), "obstacles: at most 10000 obstacles, got 10001"),
    "absurd file size": ((S + "#" * 2_100_000 + "\n").encode(), "bytes"),
    "deep nesting": (f"name = {_deep(100)}\n".encode(), "nested more than"),
    "newline in a key": (S.replace('name = "probe"', 'name = "probe"\n"bad\\nkey" = 1'
                                   ).encode(), "bad\\nkey: unknown field"),
    "truncated": (S[: S.index("-5.0]") + 2].encode(), "malformed TOML"),  # inside an array
    "empty file": (b"", "missing"),
    "utf-16": (S.encode("utf-16"), "UTF-16 text"),
    "latin-1": (S.replace("probe", "sond\u00e9").encode("latin-1"), "not UTF-8"),
    "nul byte": (S.replace("probe", "pro\x00be").encode(), "NUL byte"),
    "binary garbage": (_garbage(), "not UTF-8"),
}

SCENE_COMMANDS = {
    "scene check": ["scene", "check", "{file}"],
    "scene show": ["scene", "show", "{file}"],
    "plan": ["plan", "{file}", "--iterations", "2", "--population", "4", "--out", "{out}"],
    "track": ["track", "{file}", "--iterations", "2", "--controller", "pid", "--out", "{out}"],
}

V = vehicle_toml()
VEHICLE_CASES: dict[str, tuple[bytes, str]] = {
    "wrong type": (_sub(V, r"^mass = .*$", 'mass = "heavy"').encode(), "mass: must be a number"),
    "nan": (_sub(V, r"^mass = .*$", "mass = nan").encode(), "mass: must be finite"),
    "infinity": (_sub(V, r"^volume = .*$", "volume = inf").encode(), "volume"),
    "negative size": (_sub(V, r"^mass = .*$", "mass = -2.36").encode(), "mass: must be > 0"),
    "short vector": (_sub(V, r"^added_mass = .*$", "added_mass = [1.0, 2.0]").encode(),
                     "added_mass"),
    "nan in vector": (_sub(V, r"^linear_damping = .*$",
                           "linear_damping = [5.67, nan, 7.35, 0.0155, 0.0183, 0.0126]"
                           ).encode(), "linear_damping[1]"),
    "asymmetric inertia": (V.replace("[0.0121, 0.0, 0.0],", "[0.0121, 0.5, 0.0],").encode(),
                           "inertia: must be symmetric"),
    "empty thrusters": (V.split("[[thrusters]]")[0] + "thrusters = []\n").encode(),
    "duplicated thruster": (V.replace('name = "XL"', 'name = "XR"').encode(),
                            "duplicated thruster name"),
    "unknown key": (_sub(V, r"^mass = .*$", "mass = 2.36\ncolour = 'yellow'").encode(),
                    "colour: unknown field"),
    "duplicated key": (_sub(V, r"^mass = .*$", "mass = 2.36\nmass = 3.0").encode(),
                       "malformed TOML"),
    "missing key": (_sub(V, r"^mass = .*$", "").encode(), "mass: missing"),
    "truncated": (V[: V.index("0.0160") + 3].encode(), "malformed TOML"),  # inside an array
    "utf-16": (V.encode("utf-16"), "UTF-16 text"),
    "binary garbage": (_garbage(seed=11), "not UTF-8"),
    "deep nesting": (_sub(V, r"^mass = .*$", f"mass = {_deep(80)}").encode(), "nested more"),
}
VEHICLE_CASES["empty thrusters"] = (VEHICLE_CASES["empty thrusters"], "thrusters")  # type: ignore

VEHICLE_COMMANDS = {
    "vehicle show": ["vehicle", "show", "--vehicle", "{file}"],
    "vehicle simulate": ["vehicle", "simulate", "--vehicle", "{file}", "--duration", "0.1",
                         "--out", "{out}"],
}

P = json.dumps(path_document())
PATH_CASES: dict[str, tuple[bytes, str]] = {
    "not an object": (b"[1, 2, 3]", ("format", "must be a JSON object")),
    "wrong format": (json.dumps(path_document(format="uuvkit.track-v9")).encode(), "format"),
    "knots wrong type": (json.dumps(path_document(knots="abc")).encode(), "knots"),
    "one knot": (json.dumps(path_document(knots=[[0.0, 0.0, -5.0]])).encode(), "knots"),
    "nan literal": (P.replace("5.0, -1.0, -5.0", "5.0, NaN, -5.0", 1).encode(), "NaN"),
    "infinity literal": (P.replace("5.0, -1.0, -5.0", "5.0, Infinity, -5.0", 1).encode(),
                         "Infinity"),
    "overflow to infinity": (P.replace("5.0, -1.0, -5.0", "5.0, 1e999, -5.0", 1).encode(),
                             "out of the floating-point range"),
    # (track used to blame the 'knots' field for a wrong scene)
    "bad scene": (json.dumps(path_document(scene={**SCENE, "start": [0, 0]})).encode(),
                  "scene.start: must "),
    "duplicated key": (P.replace('"seed": 0', '"seed": 0, "seed": 1').encode(),
                       "duplicated key 'seed'"),
    "deep nesting": (P.replace('"seed": 0', '"seed": ' + _deep(200)).encode(),
                     "nested more than"),
    "lone surrogate": (P.replace('"ica"', '"\\ud800"').encode(), "surrogate"),
    "truncated": (P[: len(P) // 2].encode(), "malformed JSON"),
    "empty file": (b"", "malformed JSON"),
    "utf-16": (P.encode("utf-16"), "UTF-16 text"),
    "binary garbage": (_garbage(seed=5), "not UTF-8"),
    # written sparse by the test (MAX_RESULT_BYTES + 1: larger than anything uuvkit writes)
    "absurd file size": (b"", "bytes"),
}

PATH_COMMANDS = {
    "track": ["track", "{file}", "--controller", "pid", "--out", "{out}"],
    "view": ["view", "{file}", "--out", "{out}/view.html"],
    "export": ["export", "{file}", "--format", "csv", "--origin", "54.3,10.1", "--out", "{out}"],
}
#: the knots are what track follows; view draws the samples and ignores them
PATH_PAIRS = [(case, command) for case in PATH_CASES for command in PATH_COMMANDS
              if command in ("track", "export") or case not in ("knots wrong type", "one knot")]

PARAMS_CASES: dict[str, tuple[bytes, str]] = {
    "not params": (json.dumps({"format": "uuvkit.path"}).encode(), "format"),
    "other controller": (json.dumps({"format": "uuvkit.controller-params", "controller": "it2",
                                     "params": {}}).encode(), "controller"),
    "params wrong type": (json.dumps({"format": "uuvkit.controller-params", "controller": "pid",
                                      "params": "fast"}).encode(), "params"),
    "nan literal": (b'{"format": "uuvkit.controller-params", "controller": "pid", '
                    b'"params": {"kp": NaN}}', "NaN"),
    "truncated": (b'{"format": "uuvkit.controller-params", "contr', "malformed JSON"),
    "binary garbage": (_garbage(seed=3), "not UTF-8"),
}

OPTION_CASES: dict[str, tuple[list[str], str]] = {
    "plan zero iterations": (["plan", "env1", "--iterations", "0"], "--iterations: must be >= 1"),
    "plan negative population": (["plan", "env1", "--population", "-5"], "--population"),
    "plan absurd population": (["plan", "env1", "--population", "100000000"],
                               "countries: must be <= 100000"),
    "plan absurd samples": (["plan", "env1", "--samples", "100000000"],
                            "samples: must be <= 10000"),
    "plan absurd control points": (["plan", "env1", "--control-points", "100000"],
                                   "--control-points: must be <= 100"),
    "plan one sample": (["plan", "env1", "--samples", "1"], "samples"),
    "plan negative seed": (["plan", "env1", "--seed", "-1", "--iterations", "1"], "seed"),
    "plan too few evaluations": (["plan", "env1", "--evaluations", "3"], "evaluations"),
    "plan unknown algorithm": (["plan", "env1", "--algorithm", "sa"], "--algorithm"),
    "plan not an integer": (["plan", "env1", "--iterations", "many"], "--iterations"),
    "plan unknown scene": (["plan", "env9"], "unknown scene 'env9'"),
    "plan robust nan clearance": (["plan", "env1", "--mode", "robust", "--clearance", "nan"],
                                  "clearance: must be finite, got nan"),
    "plan robust negative clearance": (["plan", "env1", "--mode", "robust", "--clearance",
                                        "-1"], "clearance"),
    "plan unknown mode": (["plan", "env1", "--mode", "fast"], "--mode"),
    "plan missing scene": (["plan"], "Missing argument 'SCENE'"),
    "plan unknown option": (["plan", "env1", "--colour", "red"], "--colour"),
    "simulate nan duration": (["vehicle", "simulate", "--duration", "nan"], "duration"),
    "simulate negative duration": (["vehicle", "simulate", "--duration", "-1"], "duration"),
    "simulate infinite duration": (["vehicle", "simulate", "--duration", "inf"], "duration"),
    "simulate absurd duration": (["vehicle", "simulate", "--duration", "1e9", "--dt", "1e-6"],
                                 "duration: duration / dt"),
    "simulate zero dt": (["vehicle", "simulate", "--dt", "0"], "dt"),
    "simulate nan thrust": (["vehicle", "simulate", "--surge", "nan"], "thrusts"),
    "simulate diverging thrust": (["vehicle", "simulate", "--surge", "1e300", "--duration", "1"],
                                  "diverged"),
    "simulate unknown vehicle": (["vehicle", "simulate", "--vehicle", "speedboat"],
                                 "--vehicle: unknown vehicle"),
    "tune zero evaluations": (["tune", "--evaluations", "0"], "--evaluations"),
    "tune unknown controller": (["tune", "--controller", "pid,mpc"], "'mpc'"),
    "track nan speed": (["track", "{path}", "--speed", "nan", "--controller", "pid"], "speed"),
    "track negative speed": (["track", "{path}", "--speed", "-0.2", "--controller", "pid"],
                             "speed"),
    "track params with two controllers": (["track", "{path}", "--params", "{path}",
                                           "--controller", "pid,t1"], "--params"),
    "track missing file": (["track", "nothing.json"], "nothing.json: file not found"),
    "table6 zero runs": (["experiment", "table6", "--runs", "0"], "--runs"),
    "table6 zero workers": (["experiment", "table6", "--workers", "0"], "--workers"),
    "table6 bad scheduler": (["experiment", "table6", "--scheduler", "nowhere"], "--scheduler"),
    "table4 zero evaluations": (["experiment", "table4", "--evaluations", "0"],
                                "--evaluations"),
    "table7 zero workers": (["experiment", "table7", "--workers", "0"], "--workers"),
    "table7 negative iterations": (["experiment", "table7", "--iterations", "-3"],
                                   "--iterations"),
    "reproduce zero runs": (["reproduce", "--runs", "0"], "--runs"),
    "reproduce zero workers": (["reproduce", "--workers", "0"], "--workers"),
    "view missing file": (["view", "nothing.json"], "file or folder not found"),
    "check-mission missing file": (["check-mission", "nothing.plan", "--scene", "env3",
                                    "--origin", "54,10"], "nothing.plan: file not found"),
    "check-mission bad origin": (["check-mission", "{path}", "--scene", "env3", "--origin",
                                  "54"], "--origin: must be LATITUDE,LONGITUDE"),
    "check-mission unknown scene": (["check-mission", "{path}", "--scene", "env9"],
                                    "unknown scene 'env9'"),
    "export unknown format": (["export", "{path}", "--format", "kml"], "--format"),
    "fly missing file": (["fly", "nothing.plan", "--scene", "env3", "--origin", "54,10"],
                         "nothing.plan: file not found"),
    "fly bad origin": (["fly", "{path}", "--scene", "env3", "--origin", "54"],
                       "--origin: must be LATITUDE,LONGITUDE"),
    "fly unknown controller": (["fly", "{path}", "--scene", "env3", "--controller", "lqr"],
                               "--controller"),
    "survey self-intersecting area": (["survey", "ridge-crossing", "--area",
                                       "0,0 10,10 10,0 0,10", "--altitude", "10", "--fov",
                                       "70"], "--area: not a valid polygon: Self-intersection"),
    "survey area outside the bounds": (["survey", "ridge-crossing", "--area",
                                        "0,0 500,0 500,10", "--altitude", "10", "--fov", "70"],
                                       "--area: outside the scene's bounds"),
    "survey fov 180": (["survey", "ridge-crossing", "--area", "0,0 10,0 10,10", "--altitude",
                        "10", "--fov", "180"], "--fov: must be in (0, 180) degrees"),
    "survey altitude below the clearance": (["survey", "ridge-crossing", "--area",
                                             "0,0 10,0 10,10", "--altitude", "0.8", "--fov",
                                             "70"], "--altitude: 0.8 m is not above the "
                                                    "clearance 1 m"),
    "survey no seabed": (["survey", "env1", "--area", "0,0 1,0 1,1", "--altitude", "1",
                          "--fov", "70"], "scene: has no [terrain] seabed"),
    "survey bad vertex": (["survey", "ridge-crossing", "--area", "0,0 1;0 1,1", "--altitude",
                           "10", "--fov", "70"], "--area: vertex '1;0' is not x,y"),
    "view empty folder": (["view", "{empty}"], "no path.json or track.json"),
    "scenes extra argument": (["scenes", "extra"], "unexpected extra argument"),
    "scene check unknown preset": (["scene", "check", "env9"], "unknown scene 'env9'"),
    "scene check a folder": (["scene", "check", "{empty}/x.toml"], "is a folder"),
    "unknown command": (["swim"], "No such command 'swim'"),
}


def assert_refused(run, expect: str | tuple[str, ...], source: str | None = None) -> str:
    """Exit 2, exactly one line on stderr, naming ``source`` and containing ``expect`` (or
    one of them)."""
    assert run.code == 2, (run.code, run.err)
    lines = run.err_lines
    assert len(lines) == 1, lines
    line = lines[0]
    assert line.startswith("uuvkit"), line
    assert "internal error" not in line and "Traceback" not in line, line
    options = (expect,) if isinstance(expect, str) else expect
    assert any(text in line for text in options), (expect, line)
    if source is not None:
        assert source in line, (source, line)
    return line


def _refuse_file(tmp_path, monkeypatch, capsys, data: bytes, name: str, argv: list[str],
                 expect: str, size: int | None = None) -> str:
    monkeypatch.chdir(tmp_path)
    file = tmp_path / name
    file.write_bytes(data)
    if size is not None:
        os.truncate(file, size)  # sparse: no disk, no memory
    before = tree(tmp_path)
    args = [a.format(file=file, out=tmp_path / "out") for a in argv]
    line = assert_refused(run_cli(capsys, *args), expect, source=str(file))
    assert tree(tmp_path) == before  # no output, no folder, input untouched
    assert not (tmp_path / "out").exists()
    return line


#: (case, command) pairs: every case on every command, but the 0.5 s-to-parse file on two
SCENE_PAIRS = [(case, command) for case in SCENE_CASES for command in SCENE_COMMANDS
               if case != "too many obstacles" or command in ("scene check", "plan")]


@pytest.mark.parametrize(("case", "command"), SCENE_PAIRS)
def test_malformed_scene_is_refused_by_every_scene_command(case, command, tmp_path,
                                                           monkeypatch, capsys):
    data, expect = SCENE_CASES[case]
    _refuse_file(tmp_path, monkeypatch, capsys, data, "scene.toml", SCENE_COMMANDS[command],
                 expect)


@pytest.mark.parametrize("command", VEHICLE_COMMANDS)
@pytest.mark.parametrize("case", VEHICLE_CASES)
def test_malformed_vehicle_is_refused(case, command, tmp_path, monkeypatch, capsys):
    data, expect = VEHICLE_CASES[case]
    _refuse_file(tmp_path, monkeypatch, capsys, data, "boat.toml", VEHICLE_COMMANDS[command],
                 expect)


@pytest.mark.parametrize(("case", "command"), PATH_PAIRS)
def test_malformed_path_json_is_refused(case, command, tmp_path, monkeypatch, capsys):
    from uuvkit.io import MAX_RESULT_BYTES

    data, expect = PATH_CASES[case]
    size = MAX_RESULT_BYTES + 1 if case == "absurd file size" else None
    _refuse_file(tmp_path, monkeypatch, capsys, data, "path.json", PATH_COMMANDS[command],
                 expect, size=size)


@pytest.mark.parametrize("case", PARAMS_CASES)
def test_malformed_params_json_is_refused(case, tmp_path, monkeypatch, capsys):
    data, expect = PARAMS_CASES[case]
    path = tmp_path / "path.json"
    path.write_text(json.dumps(path_document()))
    _refuse_file(tmp_path, monkeypatch, capsys, data, "params.json",
                 ["track", str(path), "--params", "{file}", "--controller", "pid",
                  "--out", "{out}"], expect)


@pytest.mark.parametrize("case", OPTION_CASES)
def test_bad_option_is_refused_before_any_work(case, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "path.json").write_text(json.dumps(path_document()))
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / "x.toml").mkdir()
    before = tree(tmp_path)
    argv, expect = OPTION_CASES[case]
    args = [a.format(path=tmp_path / "path.json", empty=tmp_path / "empty") for a in argv]
    has_out = argv[0] in ("plan", "track", "tune", "vehicle", "experiment", "reproduce")
    if has_out and "--out" not in args:
        args += ["--out", str(tmp_path / "out")]
    assert_refused(run_cli(capsys, *args), expect)
    assert tree(tmp_path) == before and not (tmp_path / "out").exists()
    assert not (tmp_path / "results").exists()


def test_every_scene_case_has_its_own_message(tmp_path, monkeypatch, capsys):
    """No two malformed scenes are refused with the same words: each message says what is
    wrong with that file, not a generic 'invalid scene'."""
    seen: dict[str, str] = {}
    for case, (data, expect) in SCENE_CASES.items():
        if case in ("too many obstacles", "overflow to infinity"):  # 1e400 is read as inf
            continue
        line = _refuse_file(tmp_path, monkeypatch, capsys, data, "scene.toml",
                            SCENE_COMMANDS["scene check"], expect)
        problem = line.split("scene.toml: ", 1)[1]
        if case in ("truncated", "duplicated key"):  # syntax errors say where they are
            assert re.search(r"\(at (line \d+, column \d+|end of document)\)", problem), problem
        assert problem not in seen, (case, seen.get(problem), problem)
        seen[problem] = case


def test_every_command_is_in_the_corpus():
    """Adding a command without malformed-input cases fails here."""
    from uuvkit.cli.main import COMMANDS

    covered = {argv[0] for argv, _ in OPTION_CASES.values()}
    covered |= {argv[0] for argv in [*SCENE_COMMANDS.values(), *VEHICLE_COMMANDS.values(),
                                     *PATH_COMMANDS.values()]}
    assert set(COMMANDS) <= covered, set(COMMANDS) - covered
