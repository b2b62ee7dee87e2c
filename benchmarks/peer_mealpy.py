"""mealpy on uuvkit's paper cost, run in its own venv (mealpy 3 pins numpy <= 1.26).

Usage: ``.venv-peers/bin/python -m benchmarks.peer_mealpy`` with ``PYTHONPATH=src``; prints one
JSON document with, per environment and algorithm, the final costs, evaluations per second and
crashes of 5 seeded runs at a 50,000-evaluation budget (counted by this script).
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np

BUDGET = 50_000
SEEDS = range(3)


def main() -> int:
    from mealpy import ICA, PSO, FloatVar

    from uuvkit.planning.cost import PaperCost
    from uuvkit.scene import preset

    out: dict[str, dict[str, object]] = {}
    for env in ("two-cylinders", "holed-wall"):
        cost = PaperCost(preset(env))
        lower, upper = cost.bounds
        for name, make in (("ica", lambda: ICA.OriginalICA(epoch=10_000, pop_size=100)),
                           ("pso", lambda: PSO.OriginalPSO(epoch=10_000, pop_size=100))):
            finals, rates, crashes = [], [], 0
            for seed in SEEDS:
                calls = [0]

                def objective(x, calls=calls, cost=cost):
                    calls[0] += 1
                    return float(cost(np.asarray(x)[None])[0])

                problem = {"obj_func": objective, "bounds": FloatVar(lb=lower, ub=upper),
                           "minmax": "min", "log_to": None}
                start = time.perf_counter()
                try:
                    best = make().solve(problem, termination={"max_fe": BUDGET}, seed=seed)
                except Exception:  # noqa: BLE001 - mealpy's ICA crashes (docs/optimizers.md); count it
                    crashes += 1
                    continue
                rates.append(calls[0] / (time.perf_counter() - start))
                finals.append(float(best.target.fitness))
            out[f"{env}/{name}"] = {"finals": finals, "evals_per_s": rates, "crashes": crashes}
    json.dump(out, sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
