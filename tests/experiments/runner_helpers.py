"""Shared pieces of the experiment-runner tests: one sweep definition and its stable table."""

from __future__ import annotations

import os
import sys
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from uuvkit.experiments.records import records_table

PYTHON = str(Path(sys.executable))
DASK = str(Path(sys.executable).with_name("dask"))


def sweep_params(runs: int, *, delay: float = 0.0, fail: Sequence[int] = ()) -> list[dict]:
    """A sweep of ``runs`` distinct parameter sets for the self-test run function."""
    return [
        {"n": 20 + k % 7, "k": k, "delay": delay, "fail_indices": [0] if k in fail else []}
        for k in range(runs)
    ]


def stable_table(records: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The records' table without timing and provenance columns, sorted by key."""
    return sorted(records_table(records, volatile=False, lists=True), key=lambda r: r["key"])


def sweep_script(out_dir: Path, runs: int, delay: float, workers: int) -> str:
    """Python source of a process that runs the sweep and exits 130 on Ctrl-C."""
    return textwrap.dedent(f"""
        import sys
        from uuvkit.experiments import run_experiment, ExperimentInterrupted
        from uuvkit.experiments._selftest import random_sum
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        from runner_helpers import sweep_params
        try:
            run_experiment("sweep", random_sum, sweep_params({runs}, delay={delay}),
                           out_dir={str(out_dir)!r}, workers={workers}, progress=False)
        except ExperimentInterrupted as exc:
            print(exc, file=sys.stderr)
            sys.exit(130)
    """)


def clean_env() -> dict[str, str]:
    """The environment for child processes, without a stray PYTHONPATH."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.setdefault("NUMBA_CACHE_DIR", "/work/main/.cache/numba")
    return env
