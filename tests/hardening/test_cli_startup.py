"""What keeps ``uuvkit plan`` and ``uuvkit track`` fast to start (docs/benchmarks.md, the cli
rows): the collector settings of a command, and the modules a command does not import."""

from __future__ import annotations

import gc
import tomllib
from pathlib import Path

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
