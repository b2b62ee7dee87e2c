"""The ahead-of-time kernels (uuvkit.jit, uuvkit.cli.aot; docs/kernels.md).

* the argument check accepts exactly what numba's own ``typeof`` types as the compiled
  signature (the oracle: numba), so a value the compiled code would misread goes to the JIT;
* a manifest is served only while sources, numpy and numba are the ones it was built from;
* a Kernel calls its compiled entry for matching arguments and numba's JIT otherwise, and JIT
  code naming a Kernel compiles against the same function;
* the build ``make venv`` made is served, its kernels give the JIT's numbers bit for bit, and the
  presets' plans in a fresh process import no numba at all.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numba
import numpy as np
import pytest

from uuvkit import jit
from uuvkit.cli import aot

AOT_OFF = os.environ.get(jit.ENVIRONMENT_SWITCH) == "0"


def _values() -> list[object]:
    """Arguments of every kind a kernel may be given, matching or not."""
    rng = np.random.default_rng(0)
    base = rng.random((4, 3))
    readonly = base.copy()
    readonly.flags.writeable = False
    return [
        1.5, np.float64(1.5), np.float32(1.5), 2, np.int64(2), np.int32(2), True, np.bool_(True),
        2**70, "text", None, rng, np.random.RandomState(0),
        base, np.asfortranarray(base), base[:, ::2], base[0], base.astype(np.float32),
        base.astype(">f8"), readonly, np.zeros((2, 2, 2)), np.zeros(3, dtype=np.int64),
        np.zeros(3, dtype=np.int32), np.zeros(3, dtype=np.bool_), [1.0, 2.0],
    ]


def _typeof(value: object) -> object:
    try:
        return numba.typeof(value)
    except Exception:  # numba's errors for a value it cannot type (">f8", a string...)
        return None


def _numba_takes(numba_type: object, value: object) -> bool:
    """numba's typeof of ``value`` is ``numba_type``, or (an "A"-layout array, which reads any
    strides) the same array type in another layout."""
    found = _typeof(value)
    if found == numba_type:
        return True
    return (isinstance(numba_type, numba.types.Array) and numba_type.layout == "A"
            and isinstance(found, numba.types.Array) and found.copy(layout="A") == numba_type)


def test_argument_check_is_numbas_typeof() -> None:
    """For every numba type the build exports, ``accepts`` is True exactly where numba types the
    value as that type (a signature the compiled code was built for)."""
    values = _values()
    numba_types = {t for t in map(_typeof, values) if t is not None}
    exported = {t: aot.arg_spec(t) for t in numba_types}
    exported = {t: s for t, s in exported.items() if s is not None}
    # what the build must cover: plain C and A arrays, the three scalars, Generators
    assert {str(s.kind) for s in exported.values()} == {"array", "float64", "int64", "bool",
                                                         "generator"}
    assert len(exported) >= 12, exported
    for numba_type, spec in exported.items():
        for value in values:
            assert spec.accepts(value) == _numba_takes(numba_type, value), (numba_type, value)
    # the ones the build refuses to check are left to the JIT
    assert aot.arg_spec(numba.typeof((1.0, 2.0))) is None
    assert aot.arg_spec(numba.typeof(np.float32(1.0))) is None
    assert aot.arg_spec(numba.typeof(np.zeros(2, dtype=np.complex128))) is None


def test_argument_spec_round_trips_the_manifest() -> None:
    spec = aot.arg_spec(numba.typeof(np.zeros((2, 3))[:, ::2]))
    assert spec is not None and not spec.contiguous and spec.ndim == 2
    assert jit.ArgSpec.from_json(json.loads(json.dumps(spec.to_json()))) == spec


def _fake_build(tmp_path: Path) -> tuple[Path, Path, str]:
    """A package with one source, a pure-Python stand-in for the extension module, and a
    manifest made from them as the build makes it."""
    root = tmp_path / "pkg"
    root.mkdir()
    (root / "kernels.py").write_text("X = 1\n")
    extension = tmp_path / "fake_extension.py"
    extension.write_text("def k__0(a, b):\n    return ('aot', a, b)\n")
    spec = jit.ArgSpec(kind="float64").to_json()
    manifest = {"format": jit.MANIFEST_FORMAT, "digest": jit.source_digest(root),
                "numpy": np.__version__, "requires": [str(root)],
                "module": extension.name,
                "module_sha256": hashlib.sha256(extension.read_bytes()).hexdigest(),
                "exports": {"pkg.kernels.k": [{"symbol": "k__0", "args": [spec, spec]}]}}
    path = tmp_path / "manifest.json"
    path.write_text(json.dumps(manifest))
    return path, root, "fake_extension"


def test_a_build_is_served_only_from_its_own_sources(tmp_path: Path) -> None:
    path, root, module = _fake_build(tmp_path)
    served = jit.load_served(path, root, module)
    assert served is not None
    ((entry, specs),) = served.compiled("pkg.kernels.k")
    assert entry(1.0, 2.0) == ("aot", 1.0, 2.0) and len(specs) == 2
    assert served.compiled("pkg.kernels.other") == ()

    (root / "kernels.py").write_text("X = 2\n")  # an edit: the build is stale
    assert jit.load_served(path, root, module) is None
    (root / "kernels.py").write_text("X = 1\n")
    (root / "new.py").write_text("")  # a new module counts too
    assert jit.load_served(path, root, module) is None
    (root / "new.py").unlink()
    assert jit.load_served(path, root, module) is not None

    manifest = json.loads(path.read_text())
    for key, value in (("numpy", "0.0"), ("requires", [str(tmp_path / "gone")]),
                       ("format", 0)):
        path.write_text(json.dumps({**manifest, key: value}))
        assert jit.load_served(path, root, module) is None, key
    for broken in ({"pkg.kernels.k": [{"symbol": "gone", "args": []}]},  # not in the module
                   {"pkg.kernels.k": [{"symbol": "k__0"}]}, {"pkg.kernels.k": 3}, []):
        path.write_text(json.dumps({**manifest, "exports": broken}))
        assert jit.load_served(path, root, module) is None, broken
    path.write_text(json.dumps(manifest))
    extension = tmp_path / "fake_extension.py"
    built = extension.read_bytes()
    extension.write_bytes(built[:10])  # truncated (a truncated .so would crash the loader)
    assert jit.load_served(path, root, module) is None
    extension.write_bytes(built.replace(b"'aot'", b"'odd'"))  # another module of that name
    assert jit.load_served(path, root, module) is None
    extension.unlink()
    assert jit.load_served(path, root, module) is None
    extension.write_bytes(built)
    assert jit.load_served(path, root, module) is not None
    path.write_text("{not json")
    assert jit.load_served(path, root, module) is None
    assert jit.load_served(tmp_path / "missing.json", root, module) is None


def test_files_over_their_size_limits_are_not_read(tmp_path: Path, monkeypatch) -> None:
    """A manifest or module far larger than a build writes is refused by its size, before any
    read (valid content padded past the limit: only the size can refuse it)."""
    path, root, module = _fake_build(tmp_path)
    manifest = path.read_text()
    assert jit.load_served(path, root, module) is not None
    path.write_text(manifest + " " * jit.MAX_MANIFEST_BYTES)
    assert jit.load_served(path, root, module) is None
    path.write_text(manifest)
    size = (tmp_path / "fake_extension.py").stat().st_size
    monkeypatch.setattr(jit, "MAX_MODULE_BYTES", size - 1)
    assert jit.load_served(path, root, module) is None
    monkeypatch.setattr(jit, "MAX_MODULE_BYTES", size)
    assert jit.load_served(path, root, module) is not None


def _toy(x, y):  # type: ignore[no-untyped-def]
    return x * y + 1.0


def test_kernel_serves_matching_arguments_ahead_of_time_and_others_by_the_jit() -> None:
    calls = []

    def entry(x, y):  # type: ignore[no-untyped-def]
        calls.append((x, y))
        return -1.0  # not _toy's value: shows which one ran

    spec = jit.ArgSpec(kind="float64")
    kernel = jit.Kernel(_toy, {"cache": False}, [(entry, (spec, spec))])
    assert kernel(2.0, 3.0) == -1.0 and calls == [(2.0, 3.0)]
    before = len(jit.JIT_SERVED)
    assert kernel(2, 3.0) == 7.0  # an int is int64 to numba: not the float64 signature
    assert kernel(np.float32(2.0), 3.0) == 7.0
    assert kernel(2.0, y=3.0) == 7.0  # keywords: the JIT
    assert len(calls) == 1
    assert jit.JIT_SERVED[before:] == [jit.qualified_name(_toy)]  # one dispatcher, made once
    assert kernel.__name__ == "_toy" and kernel.py_func is _toy


def test_jit_code_calls_a_kernel_as_numba_calls_its_function() -> None:
    """A JIT kernel naming a Kernel (as an unbuilt module's kernels name a built one) compiles
    against numba's dispatcher of the same function, inlined where it asks to be."""
    spec = jit.ArgSpec(kind="float64")
    toy = jit.Kernel(_toy, {"cache": False}, [(lambda x, y: -1.0, (spec, spec))])
    inlined = jit.Kernel(_toy, {"cache": False, "inline": "always"}, [])

    def caller(x):  # type: ignore[no-untyped-def]
        return toy(x, 2.0) + inlined(x, 3.0)

    compiled = numba.njit(caller)
    assert compiled(4.0) == _toy(4.0, 2.0) + _toy(4.0, 3.0)
    assert inlined.targetoptions["inline"] == "always"


def test_the_build_lists_the_modules_that_mark_kernels() -> None:
    modules = aot._kernel_modules()
    assert "uuvkit.scene.kernels" in modules and "uuvkit.optimize._ica_kernels" in modules
    for name in modules:
        path = jit.PACKAGE_DIR.joinpath(*name.split(".")[1:]).with_suffix(".py")
        assert "ahead_of_time=True" in path.read_text()


needs_build = pytest.mark.skipif(AOT_OFF, reason="UUVKIT_AOT=0: the JIT serves every kernel")


@needs_build
def test_make_venvs_build_is_served() -> None:
    served = jit.served()
    assert served is not None, "no current ahead-of-time build: run make venv"
    manifest = json.loads(jit.MANIFEST.read_text())
    # every kernel a preset plan or an export calls from Python: the workload covered each
    # marked kernel
    assert set(manifest["exports"]) == {
        "uuvkit.scene.kernels.field_rows", "uuvkit.planning.graded_kernels.length_and_penetration",
        "uuvkit.optimize._ica_kernels.draw_kernel", "uuvkit.optimize._ica_kernels.step_kernel",
        "uuvkit.planning.cost_kernels.paper_parts",
        "uuvkit.planning.spline_kernels.not_a_knot_moments",
        "uuvkit.export.reach_kernels.tolerance_reach"}


@contextlib.contextmanager
def _jit_calls(kernel: jit.Kernel) -> Iterator[list[tuple[object, ...]]]:
    """The calls a Kernel hands to numba's JIT while the block runs (its dispatcher wrapped)."""
    dispatcher, calls = kernel.dispatcher, []

    def counted(*args: object) -> object:
        calls.append(args)
        return dispatcher(*args)

    kernel._dispatcher = counted
    try:
        yield calls
    finally:
        kernel._dispatcher = dispatcher


@needs_build
def test_compiled_kernels_give_the_jits_numbers() -> None:
    from uuvkit.optimize import _ica_kernels
    from uuvkit.scene import kernels, preset

    field = preset("holed-wall").packed()
    points = np.random.default_rng(3).uniform(-12, 12, (5000, 3))
    arguments = (points, field.codes, field.params, 0.25, field.lower, field.upper, True)
    assert isinstance(kernels.field_rows, jit.Kernel)
    with _jit_calls(kernels.field_rows) as calls_to_the_jit:
        compiled = kernels.field_rows(*arguments)
    assert calls_to_the_jit == []  # the compiled entry ran
    assert np.array_equal(compiled, kernels.field_rows.dispatcher(*arguments))

    # a float32 array, which the compiled entry would read as float64 memory, goes to the JIT
    narrow = points.astype(np.float32)
    assert np.array_equal(kernels.field_rows(narrow, *arguments[1:]),
                          kernels.field_rows.dispatcher(narrow, *arguments[1:]))

    first, second = np.random.default_rng(7), np.random.default_rng(7)
    aot_draws = _ica_kernels.draw_kernel(first, 3, 40, 8, 15)
    jit_draws = _ica_kernels.draw_kernel.dispatcher(second, 3, 40, 8, 15)
    assert all(np.array_equal(a, b) for a, b in zip(aot_draws, jit_draws, strict=True))
    assert first.random() == second.random()  # the stream's state after them too


@needs_build
def test_the_export_kernels_give_the_jits_numbers() -> None:
    """The spline's banded moments and the waypoint search, compiled, against their JIT on the
    arguments export passes (a 600-knot curve; every start sample of its waypoint search)."""
    from uuvkit.export.reach_kernels import tolerance_reach
    from uuvkit.planning.spline import SplinePath
    from uuvkit.planning.spline_kernels import not_a_knot_moments

    rng = np.random.default_rng(5)
    knots = np.cumsum(rng.normal(0.0, 1.0, (600, 3)), axis=0)
    knots.setflags(write=False)  # as SplinePath passes them
    assert isinstance(not_a_knot_moments, jit.Kernel)
    assert np.array_equal(not_a_knot_moments(knots), not_a_knot_moments.dispatcher(knots))
    samples = SplinePath(knots).resample(0.5)
    normals = rng.normal(0.0, 1.0, samples.shape)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    pushes = np.array([0.0, 0.125, 0.25, 0.375, 0.5])
    last = samples.shape[0] - 1
    calls = [(samples, normals, samples[i], i, last, last, 0.5, pushes)
             for i in range(0, last, 97)]
    expected = [tolerance_reach.dispatcher(*arguments) for arguments in calls]
    with _jit_calls(tolerance_reach) as calls_to_the_jit:
        assert [tolerance_reach(*arguments) for arguments in calls] == expected
    assert calls_to_the_jit == []  # every call ran the compiled entry


PLANS = """
import json, sys
import uuvkit
from uuvkit import jit
out = {}
for scene in ("two-cylinders", "holed-wall"):
    for mode in ("paper", "robust"):
        result = uuvkit.plan(scene, mode=mode)
        out[f"{scene} {mode}"] = [result.control_points.tolist(), result.cost, result.success]
print(json.dumps({"plans": out, "numba": "numba" in sys.modules, "jit": jit.JIT_SERVED,
                  "served": jit.served() is not None}))
"""


def _plans(environment: dict[str, str]) -> dict:  # type: ignore[type-arg]
    run = subprocess.run([sys.executable, "-c", PLANS], capture_output=True, text=True,
                         env={**os.environ, **environment}, timeout=300, check=True)
    return json.loads(run.stdout.splitlines()[-1])


@needs_build
def test_preset_plans_import_no_numba_and_match_the_jit_bit_for_bit() -> None:
    served = _plans({})
    assert served["served"] and served["jit"] == [] and served["numba"] is False
    unserved = _plans({jit.ENVIRONMENT_SWITCH: "0"})
    assert not unserved["served"] and unserved["numba"] is True
    assert served["plans"] == unserved["plans"]  # floats through JSON: exact


def test_the_build_command_refuses_an_unknown_argument_in_one_line(capsys) -> None:
    assert aot.main(["--bogus"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "'--bogus'" in err[0] and "usage" in err[0]


def test_clean_removes_the_build_and_nothing_else(tmp_path: Path) -> None:
    for name in ("_aot_kernels.json", "_aot_kernels.cpython-311-x86_64-linux-gnu.so",
                 "_aot_kernels_notes.txt", "kernels.py"):
        (tmp_path / name).write_text("x")
    aot.clean(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["_aot_kernels_notes.txt", "kernels.py"]
