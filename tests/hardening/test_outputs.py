"""Outputs: every file goes through uuvkit.io, --out refuses other results unless --force, and
a crash leaves complete files only; input files are never executed."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest
from hardening_helpers import SCENE_TOML, path_document, run_cli, tree, write_json

import uuvkit
from uuvkit.io import OUTPUT_MARKER

SOURCE = Path(uuvkit.__file__).parent


def _calls(tree_: ast.AST):
    for node in ast.walk(tree_):
        if isinstance(node, ast.Call):
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            yield node, name


def _mode(call: ast.Call) -> str:
    if len(call.args) >= 2 and isinstance(call.args[1], ast.Constant):
        return str(call.args[1].value)
    for kw in call.keywords:
        if kw.arg == "mode" and isinstance(kw.value, ast.Constant):
            return str(kw.value.value)
    return "r"


def test_no_module_writes_a_file_except_through_uuvkit_io():
    """Parse every module: no open() for writing, write_text/write_bytes, to_csv, np.save*,
    json.dump to a file, or savefig / save (np.save, PIL) to anything but an in-memory buffer,
    outside uuvkit.io."""
    offenders = []
    for path in sorted(SOURCE.rglob("*.py")):
        if path.name == "io.py" and path.parent == SOURCE:
            continue
        module = ast.parse(path.read_text(encoding="utf-8"))
        for call, name in _calls(module):
            where = f"{path.relative_to(SOURCE)}:{call.lineno} {name}"
            if name == "open" and isinstance(call.func, ast.Name) and any(
                    c in _mode(call) for c in "wax+"):
                offenders.append(where)
            elif name in ("write_text", "write_bytes", "to_csv", "savetxt", "savez", "dump",
                          "tofile"):
                offenders.append(where)
            elif name in ("savefig", "save"):  # to an in-memory buffer only
                target = call.args[0] if call.args else None
                if not (isinstance(target, ast.Name) and "buf" in target.id):
                    offenders.append(where)
    assert offenders == []


def test_inputs_are_data_no_pickle_eval_or_user_imports():
    banned_modules = {"pickle", "marshal", "shelve", "dill", "cloudpickle", "yaml"}
    lazy_loaders = {"__init__.py", "_lazy.py",  # lazy exports from fixed tables
                    "cli/main.py",
                    "registry.py",  # kinds' "module:attribute" specs written in the code
                    "jit.py",  # the one ahead-of-time extension module, named in the code
                    "cli/aot.py"}  # the package's own kernel modules, found in its folder
    found = []
    for path in sorted(SOURCE.rglob("*.py")):
        rel = str(path.relative_to(SOURCE))
        module = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(module):
            if isinstance(node, ast.Import | ast.ImportFrom):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else [
                    node.module or ""]
                found += [f"{rel}: import {n}" for n in names if n.split(".")[0] in
                          banned_modules]
        for call, name in _calls(module):
            if isinstance(call.func, ast.Name) and name in ("eval", "exec", "__import__",
                                                              "compile"):
                found.append(f"{rel}:{call.lineno} {name}()")
            if name == "import_module" and rel not in lazy_loaders:
                found.append(f"{rel}:{call.lineno} import_module()")
    assert found == []


# ------------------------------------------------------------------ --out guard in the CLI


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "scene.toml").write_text(SCENE_TOML)
    write_json(tmp_path / "path.json", path_document())
    return tmp_path


def _commands(work: Path, out: Path) -> dict[str, list[str]]:
    return {
        "plan": ["plan", str(work / "scene.toml"), "--iterations", "2", "--population", "6",
                 "--control-points", "2", "--out", str(out)],
        "vehicle": ["vehicle", "simulate", "--duration", "0.2", "--out", str(out)],
        "track": ["track", str(work / "path.json"), "--controller", "pid", "--out", str(out)],
        "tune": ["tune", "--controller", "pid", "--evaluations", "2", "--out", str(out)],
        "view": ["view", str(work / "path.json"), "--out", str(out / "page.html")],
    }


@pytest.mark.parametrize("kind", ["plan", "vehicle", "track", "tune", "view"])
def test_out_holding_another_kind_or_foreign_files_is_refused(kind, work, capsys):
    other = work / "other"
    other.mkdir()
    other_kind = "track" if kind != "track" else "plan"
    (other / OUTPUT_MARKER).write_text(json.dumps(
        {"format": "uuvkit.output", "version": 1, "kind": other_kind}))
    (other / "result.json").write_text("{}")
    foreign = work / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("\\begin{document}")
    for out, expect in ((other, f"holds uuvkit {other_kind} results, not {kind} results"),
                        (foreign, "holds other files (thesis.tex) that uuvkit did not write")):
        before = tree(work)
        run = run_cli(capsys, *_commands(work, out)[kind])
        assert run.code == 2, run
        assert run.err_lines == [f"uuvkit: {out}: {expect}; use another --out folder, or "
                                 f"--force to write {kind} results into it anyway"]
        assert tree(work) == before


def test_force_writes_and_rerunning_into_its_own_folder_is_fine(work, capsys):
    out = work / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    commands = _commands(work, out)
    assert run_cli(capsys, *commands["vehicle"]).code == 2
    assert run_cli(capsys, *commands["vehicle"], "--force").code == 0
    assert json.loads((out / OUTPUT_MARKER).read_text())["kind"] == "vehicle"
    assert (out / "notes.txt").read_text() == "mine"  # --force writes; it deletes nothing
    first = json.loads((out / "open_loop.json").read_text())
    assert run_cli(capsys, *commands["vehicle"]).code == 0  # its own folder: no --force needed
    assert json.loads((out / "open_loop.json").read_text()) == first
    assert run_cli(capsys, *commands["plan"]).code == 2  # a vehicle folder is not a plan one
    assert run_cli(capsys, *commands["plan"], "--force").code == 0
    doc = json.loads((out / "path.json").read_text())
    assert doc["format"] == "uuvkit.path" and doc["knots"][0] == [0.0, 0.0, -5.0]


def test_experiment_runner_refuses_a_plan_folder(work, capsys):
    out = work / "out"
    assert run_cli(capsys, *_commands(work, out)["plan"]).code == 0
    before = tree(work)
    run = run_cli(capsys, "experiment", "table4", "--evaluations", "1", "--workers", "1",
                  "--out", str(out))
    assert run.code == 2 and run.err_lines == [
        f"uuvkit: {out}: holds uuvkit plan results, not experiment results; use another "
        "--out folder, or --force to write experiment results into it anyway"]
    after = tree(work)
    assert after.pop("out/.lock") == b""  # the runner's (empty) lock file, nothing else
    assert after == before


# ------------------------------------------------------------------ bugs and crashes


def test_a_bug_is_one_line_with_the_debug_hint_and_leaves_complete_files(work, capsys,
                                                                          monkeypatch):
    """A crash after some files were written: exit 1, the bug said as one, the finished files
    complete and no temporary left; --debug adds the traceback."""
    import uuvkit.report.figures as figures

    def broken(*args, **kwargs):
        raise RuntimeError("figure backend exploded")

    monkeypatch.setattr(figures, "path_figure", broken)
    out = work / "out"
    run = run_cli(capsys, *_commands(work, out)["plan"], "--figures")
    assert run.code == 70
    assert run.err_lines == ["uuvkit: internal error (RuntimeError: figure backend exploded). "
                             "This is a bug in uuvkit; rerun with --debug for the traceback "
                             "and report it."]
    names = sorted(p.name for p in out.iterdir())
    assert names == [OUTPUT_MARKER, "path.csv", "path.json"]  # no .tmp, no path.png
    doc = json.loads((out / "path.json").read_text())
    rows = (out / "path.csv").read_text().splitlines()
    assert rows[0] == "x,y,z" and len(rows) - 1 == len(doc["samples"])
    run = run_cli(capsys, "--debug", *_commands(work, out)["plan"], "--figures")
    assert run.code == 70 and "Traceback (most recent call last)" in run.err
    assert run.err_lines[-1].startswith("uuvkit: internal error (RuntimeError")


def test_user_errors_with_debug_show_the_traceback_then_the_line(work, capsys):
    run = run_cli(capsys, "--debug", "scene", "check", "nothing.toml")
    assert run.code == 2 and "Traceback" in run.err
    assert run.err_lines[-1] == "uuvkit: nothing.toml: file not found"


def test_a_diverging_controller_leaves_no_output(work, capsys, monkeypatch):
    """track runs every controller before it writes: the third diverging leaves nothing."""
    import uuvkit.simulation.tracking as tracking
    from uuvkit.errors import SimulationDiverged

    real = tracking.track_path
    calls = []

    def third_diverges(knots, params, **kwargs):
        calls.append(params)
        if len(calls) == 3:
            raise SimulationDiverged("the closed loop diverged at t = 1 s", field="simulation")
        return real(knots, params, **kwargs)

    monkeypatch.setattr(tracking, "track_path", third_diverges)
    out = work / "out"
    before = tree(work)
    run = run_cli(capsys, "track", str(work / "path.json"), "--out", str(out))
    assert run.code == 2 and run.err_lines == [
        "uuvkit: simulation: the closed loop diverged at t = 1 s"]
    assert len(calls) == 3 and tree(work) == before and not out.exists()


@pytest.mark.parametrize(("kind", "data", "figures"), [
    ("plan", ["path.csv", "path.json"], ["path.png"]),
    ("track", ["track.json", "trajectory.csv"], ["path3d.png", "signals.png", "thrusts.png"]),
])
def test_no_figures_writes_the_same_data_and_no_figure(kind, data, figures, work, capsys):
    with_figures, without = work / "with", work / "without"
    assert run_cli(capsys, *_commands(work, with_figures)[kind], "--figures").code == 0
    run = run_cli(capsys, *_commands(work, without)[kind])  # figures are opt-in
    assert run.code == 0, run.err
    assert sorted(p.name for p in with_figures.iterdir()) == sorted(
        [OUTPUT_MARKER, *data, *figures])
    assert sorted(p.name for p in without.iterdir()) == sorted([OUTPUT_MARKER, *data])
    assert ".png" not in run.out.splitlines()[-1]
    if kind == "track":  # the numbers do not depend on drawing (wall times aside)
        same = [json.loads((folder / "track.json").read_text())["J"]
                for folder in (with_figures, without)]
        assert same[0] == same[1]
