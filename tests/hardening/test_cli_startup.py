"""What keeps ``uuvkit plan`` and ``uuvkit track`` fast to start (docs/benchmarks.md, the cli
rows): the collector settings of a command, and the modules a command does not import."""

from __future__ import annotations

import gc
import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from uuvkit.cli import main as cli_main

ROOT = Path(__file__).resolve().parents[2]


def test_a_command_runs_with_a_high_young_threshold_and_main_restores_it(monkeypatch):
    before = gc.get_threshold()
    assert cli_main.main(["scenes"]) == 0
    assert cli_main.main(["plan", "no-such-scene"]) == 2  # an error path restores them too
    assert gc.get_threshold() == before
    assert gc.get_freeze_count() == 0
    during = []
    monkeypatch.setattr(cli_main, "_main", lambda argv: during.append(gc.get_threshold()) or 0)
    assert cli_main.main([]) == 0
    assert during == [(max(before[0], cli_main.GC_YOUNG_THRESHOLD), *before[1:])]
    assert gc.get_threshold() == before


def test_the_console_script_runs_main_and_freezes_what_is_left(monkeypatch):
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts["uuvkit"] == "uuvkit.cli.main:run"
    seen = {}

    def fake_main():
        seen["threshold"] = gc.get_threshold()
        return 7

    monkeypatch.setattr(cli_main, "main", fake_main)
    try:
        assert cli_main.run() == 7
        assert gc.get_freeze_count() > 0
    finally:
        gc.unfreeze()


#: What a fresh ``uuvkit plan`` / ``uuvkit track`` process may not import: scipy.optimize and
#: scipy.interpolate (0.3-0.6 s; numba itself brings only scipy.linalg), the figure libraries
#: (figures are opt-in) and the kernels of the other command.
NOT_IMPORTED = {
    "plan": ("scipy.optimize", "scipy.interpolate", "matplotlib", "plotly",
             "uuvkit.simulation.kernels", "uuvkit.control.kernels", "uuvkit.vehicle.kernels",
             "uuvkit.planning.graded_kernels"),
    "track": ("scipy.optimize", "scipy.interpolate", "matplotlib", "plotly",
              "uuvkit.scene.kernels", "uuvkit.optimize._ica_kernels",
              "uuvkit.planning.graded_kernels"),
}
PROBE = (
    "import json, sys\n"
    "from uuvkit.cli.main import main\n"
    "code = main(sys.argv[1:])\n"
    "print(json.dumps({'code': code, 'modules': sorted(sys.modules)}))\n"
)


def _command_modules(args: list[str], cwd: Path) -> set[str]:
    env = {**os.environ, "MPLBACKEND": "Agg", "NUMBA_CACHE_DIR": os.environ.get(
        "NUMBA_CACHE_DIR", str(ROOT / ".cache" / "numba"))}
    done = subprocess.run([sys.executable, "-c", PROBE, *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600, check=True)
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["code"] == 0, done.stderr
    return set(report["modules"])


@pytest.mark.slow
def test_plan_and_track_import_only_what_they_use(tmp_path):
    plan = _command_modules(["plan", "two-cylinders", "--iterations", "3", "--out", "plan"],
                            tmp_path)
    track = _command_modules(["track", "plan/path.json", "--controller", "it2", "--out",
                              "track"], tmp_path)
    export = _command_modules(["export", "plan/path.json", "--format", "qgc-plan", "--origin",
                               "43.0,5.0", "--out", "export"], tmp_path)
    from uuvkit import jit

    # the probe saw the kernels: the paper cost's, and the simulation's under numba's JIT
    assert "uuvkit.planning.cost_kernels" in plan
    assert "numba" in track and "scipy.linalg" in track
    # with make venv's ahead-of-time build a preset plan imports no numba (docs/kernels.md)
    assert ("numba" in plan) == (jit.served() is None)
    # and an export, whose waypoint search is compiled too, neither
    assert "uuvkit.export.reach_kernels" in export
    assert ("numba" in export) == (jit.served() is None)
    for name, modules in (("plan", plan), ("track", track)):
        unwanted = sorted(m for m in modules for prefix in NOT_IMPORTED[name]
                          if m == prefix or m.startswith(prefix + "."))
        assert unwanted == [], f"uuvkit {name} imported {unwanted}"
