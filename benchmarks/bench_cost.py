"""Batched paper path cost (eq. 63-67) vs the naive per-candidate scipy spline (issue 3 sec. 6)."""

from __future__ import annotations

import numpy as np

from benchmarks.harness import Row, best_time


def run() -> list[Row]:
    from uuvkit.planning import PaperCost
    from uuvkit.scene import preset

    rows = []
    rng = np.random.default_rng(0)
    for env in ("two-cylinders", "holed-wall"):
        cost = PaperCost(preset(env), n_control_points=5, samples=100)
        lower, upper = cost.bounds
        pop = 10_000
        X = rng.uniform(lower, upper, size=(pop, lower.size))
        cost(X[:100])  # compile
        batched = pop / best_time(lambda X=X, cost=cost: cost(X), repeat=7)
        few = X[:200]
        naive = few.shape[0] / best_time(lambda few=few, cost=cost: cost.reference(few),
                                         repeat=3)
        rows.append(Row("planning-cost", f"paper cost, nop=100, pop {pop}, {env}", batched,
                        "paths/s", peer="naive scipy CubicSpline per candidate",
                        peer_value=naive, target=">= 1,000,000 paths/s",
                        met=batched >= 1e6))
        small = X[:100]
        per_100 = 100 / best_time(lambda small=small, cost=cost: cost(small), repeat=20,
                                  number=20)
        rows.append(Row("planning-cost", f"paper cost, pop 100 (one ICA iteration), {env}",
                        per_100, "paths/s", peer="naive scipy CubicSpline per candidate",
                        peer_value=naive))
    return rows
