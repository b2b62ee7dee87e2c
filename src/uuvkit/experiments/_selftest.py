"""Self-test run functions for the experiment runner (used by its tests and benchmarks).

They live inside the package, not in ``tests/``, so that Dask workers on other processes or
machines can import them by name. They know nothing of planning or control.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any


def random_sum(params: dict[str, Any], seed: int, index: int) -> dict[str, Any]:
    """Sum of ``params["n"]`` standard normal draws from ``default_rng(seed)``.

    Optional parameters: ``delay`` (s) to sleep before returning, and ``fail_indices`` (a list
    of run indices that raise ``ValueError`` instead, to exercise failure records).

    Returns
    -------
    dict
        ``sum`` and ``first`` (the first draw) of the draws, ``n``, and the ``index``.
    """
    import numpy as np

    if index in params.get("fail_indices", []):
        raise ValueError(f"self-test failure requested for run {index}")
    draws = np.random.default_rng(seed).standard_normal(int(params["n"]))
    if params.get("delay"):
        time.sleep(float(params["delay"]))
    return {"sum": float(draws.sum()), "first": float(draws[0]), "n": int(draws.size),
            "index": index}


def trivial(params: dict[str, Any], seed: int, index: int) -> dict[str, Any]:
    """A run that does nothing: what remains of its wall time is the runner's own overhead."""
    return {"seed": seed}


def overhead_per_run(out_dir: str | Path, *, runs: int = 500, workers: int = 1) -> float:
    """Runner overhead per run (s): wall time of ``runs`` trivial runs over ``runs``.

    Timed from the call of :func:`run_experiment` to its return, so folder checks, seeding,
    record writing and (with ``workers > 1``) the process pool are all counted.
    """
    from uuvkit.experiments.runner import run_experiment

    params = [{"i": i} for i in range(runs)]
    start = time.perf_counter()
    run_experiment("overhead", trivial, params, out_dir=out_dir, workers=workers,
                   progress=False)
    return (time.perf_counter() - start) / runs
