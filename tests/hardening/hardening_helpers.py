"""Shared inputs and the in-process CLI runner of the hardening tests."""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from uuvkit.cli.main import main

#: A small valid scene (one sphere off the straight line), as TOML text.
SCENE_TOML = """\
name = "probe"
start = [0.0, 0.0, -5.0]
goal = [10.0, 0.0, -5.0]
clearance = 0.0
bounds = { min = [-1.0, -5.0, -10.0], max = [11.0, 5.0, 0.0] }

[[obstacles]]
type = "sphere"
center = [5.0, 2.0, -5.0]
radius = 1.0
"""

SCENE = {
    "name": "probe",
    "start": [0.0, 0.0, -5.0],
    "goal": [10.0, 0.0, -5.0],
    "bounds": {"min": [-1.0, -5.0, -10.0], "max": [11.0, 5.0, 0.0]},
    "obstacles": [{"type": "sphere", "center": [5.0, 2.0, -5.0], "radius": 1.0}],
}


def vehicle_toml() -> str:
    """The shipped mUUV-WJ-1 parameters (a valid vehicle file)."""
    return resources.files("uuvkit").joinpath("data", "mUUV-WJ-1.toml").read_text("utf-8")


def path_document(**changes: Any) -> dict[str, Any]:
    """A valid ``path.json`` document (what ``uuvkit plan`` writes, trimmed)."""
    doc: dict[str, Any] = {
        "format": "uuvkit.path", "version": 1, "scene": SCENE, "algorithm": "ica", "seed": 0,
        "knots": [[0.0, 0.0, -5.0], [5.0, -1.0, -5.0], [10.0, 0.0, -5.0]],
        "samples": [[0.0, 0.0, -5.0], [5.0, -1.0, -5.0], [10.0, 0.0, -5.0]],
    }
    doc.update(changes)
    return doc


@dataclass
class CliRun:
    code: int
    out: str
    err: str

    @property
    def err_lines(self) -> list[str]:
        return self.err.splitlines()


def run_cli(capsys: Any, *argv: str) -> CliRun:
    """``uuvkit argv`` in-process: exit code and captured stdout / stderr."""
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return CliRun(code, captured.out, captured.err)


def tree(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (relative name -> bytes)."""
    return {str(p.relative_to(folder)): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def write_json(path: Path, obj: Any) -> Path:
    path.write_text(json.dumps(obj), encoding="utf-8")
    return path
