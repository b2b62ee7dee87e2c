"""CLI start-up: wall time of whole commands against ``python -c "import numpy, scipy.optimize"``.

Every command runs in a fresh process with the compiled-kernel cache warm (each is run once
before timing) and uuvkit's bytecode compiled (as an installed package has it: an editable
install under ``PYTHONDONTWRITEBYTECODE`` would compile every module in every process); the
baseline is measured in the same run, so the ratios hold on any machine.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

from benchmarks.harness import Row, command_time, compile_uuvkit
from benchmarks.long_path import survey_document

#: Largest wall time of each command, as a multiple of the baseline's (the long export's
#: target, 2 s of CPU, is asserted by tests/hardening/test_issue27_cases.py).
TARGETS = {"plan": 2.0, "track": 2.5}


def _uuvkit() -> list[str]:
    script = Path(sys.executable).with_name("uuvkit")
    return [str(script)] if script.exists() else [sys.executable, "-m", "uuvkit.cli.main"]


def run(repeat: int = 5) -> list[Row]:
    compile_uuvkit()
    env = {**os.environ, "MPLBACKEND": "Agg"}
    baseline_argv = [sys.executable, "-c", "import numpy, scipy.optimize"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        uuvkit = _uuvkit()
        plan = [*uuvkit, "plan", "two-cylinders", "--out", str(work / "plan"), "--force"]
        path_json = work / "plan" / "path.json"
        track = [*uuvkit, "track", str(path_json), "--controller", "it2", "--out",
                 str(work / "track"), "--force"]
        commands = {
            "plan": ("uuvkit plan two-cylinders", plan),
            "plan-no-figures": ("uuvkit plan two-cylinders --no-figures",
                                [*plan, "--no-figures"]),
            "track": ("uuvkit track path.json --controller it2", track),
            "track-no-figures": ("uuvkit track path.json --controller it2 --no-figures",
                                 [*track, "--no-figures"]),
        }
        long_path = work / "long.json"
        long_path.write_text(json.dumps(survey_document(100_000)), encoding="utf-8")
        commands["export-long"] = (
            "uuvkit export of a 100 000-knot survey path.json (qgc-plan)",
            [*uuvkit, "export", str(long_path), "--format", "qgc-plan", "--out",
             str(work / "export"), "--force"])
        for _, argv in commands.values():  # warm the kernel cache (and write path.json)
            command_time(argv, repeat=1, env=env)
        baseline = command_time(baseline_argv, repeat=repeat, env=env)
        for key, (label, argv) in commands.items():
            wall = command_time(argv, repeat=repeat, env=env)
            limit = TARGETS.get(key.split("-")[0])
            target = f"<= {limit:g}x baseline" if key in TARGETS else ""
            rows.append(Row("cli", label, wall, "s", peer="python -c 'import numpy, "
                            "scipy.optimize'", peer_value=baseline, higher_is_better=False,
                            target=target,
                            met=wall <= limit * baseline if key in TARGETS and limit else None,
                            note=f"{wall / baseline:.2f}x the baseline"))
        shutil.rmtree(work, ignore_errors=True)
    return rows
