"""Planning side by side on the paper's three environments (issue 7): length, success, time.

Usage: ``python -m benchmarks.bench_planning [--runs N] [--paper-runs P] [--ompl-runs M]
[--ompl-seconds S] [--envs env1 env2 env3] [--out DIR]``
(``make bench-planning``, which then runs :mod:`benchmarks.bench_planning_seabed`: the seabed
examples against OMPL in uuvkit's own distance field). Also a section of ``benchmarks.run``
(``run()``, default runs).

Methods, all on the same scenes, one core (set ``OPENBLAS_NUM_THREADS=1``):

- paper mode (eq. 63-67) with ICA, PSO, ABC, and the CMA-ES and DE baselines, 50 000
  evaluations each (the paper's budget, docs/robust.md), ``--paper-runs`` seeds (default 5);
- robust mode (``uuvkit.plan(mode="robust")``, default settings, ICA in its global stage),
  ``--runs`` seeds (default 25: the issue's statistic);
- OMPL 2.0.1 InformedRRT* and BIT* (optional ``ompl`` extra): a 3-D real-vector state space over
  the search box, a validity checker from the scene's signed distance (d > 0), path-length
  objective, 5 s each, length of the simplified path. Each OMPL run is its own process, since
  OMPL's seed can be set once per process only. Without ``ompl`` the rows say "peer missing".

Success is **certified** collision-free: splines by :func:`uuvkit.planning.certify.certify_curve`,
OMPL's polylines segment by segment with the same Lipschitz argument
(:func:`certify_polyline`). Times are CPU seconds of the planning call (``time.process_time``),
robust to other load on a shared machine; wall times are in the JSON too.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.harness import Row
from uuvkit.optimize import Budget

#: Shortest path of each environment (docs/robust.md) and the issue's target (1.01 x, rounded).
SHORTEST = {"env1": 9.50, "env2": 10.02, "env3": 11.17}
TARGET = {"env1": 9.60, "env2": 10.12, "env3": 11.28}
PAPER_ALGORITHMS = ("ica", "pso", "abc", "cmaes", "de")
PAPER_EVALUATIONS = 50_000
OMPL_PLANNERS = ("InformedRRTstar", "BITstar")
OMPL_SECONDS = 5.0
#: Pip extra the bench needs for the OMPL rows.
OMPL_EXTRA = "ompl==2.0.1"


def certify_polyline(points: np.ndarray, distance: Callable[[np.ndarray], np.ndarray],
                     *, max_splits: int = 40) -> bool:
    """Prove a polyline ``(m, 3)`` keeps ``distance > 0`` (1-Lipschitz), or refute it.

    A segment of length L between ends at distances d_a, d_b > 0 is clear when
    d_a + d_b > L (the two balls cover it); otherwise it is halved, up to ``max_splits`` times.
    Undecided (a touch) counts as not clear.
    """
    a, b = points[:-1], points[1:]
    da, db = distance(a), distance(b)
    for _ in range(max_splits + 1):
        if np.any(da <= 0) or np.any(db <= 0):
            return False
        open_ = da + db <= np.linalg.norm(b - a, axis=1)
        if not np.any(open_):
            return True
        a, b, da, db = a[open_], b[open_], da[open_], db[open_]
        mid = 0.5 * (a + b)
        dm = distance(mid)
        a, b = np.concatenate([a, mid]), np.concatenate([mid, b])
        da, db = np.concatenate([da, dm]), np.concatenate([dm, db])
    return False


def _summary(lengths: list[float], certified: list[bool], times: list[float], env: str
             ) -> dict[str, float]:
    """Figures over runs; an unsolved run has length NaN and counts as a failure."""
    lengths_ = np.asarray(lengths, dtype=float)
    ok = np.asarray(certified, dtype=bool)
    solved = lengths_[np.isfinite(lengths_)]
    within = ok & np.isfinite(lengths_) & (np.nan_to_num(lengths_, nan=np.inf) <= TARGET[env])
    return {
        "median_length": float(np.median(solved)) if solved.size else float("nan"),
        "best_length": float(np.min(solved)) if solved.size else float("nan"),
        "success": 100.0 * float(np.mean(ok)) if ok.size else 0.0,
        "within_target": 100.0 * float(np.mean(within)) if ok.size else 0.0,
        "median_time": float(np.median(times)) if times else float("nan"),
        "max_time": float(np.max(times)) if times else float("nan"),
        "runs": float(len(lengths)),
    }


def run_uuvkit(env: str, method: str, runs: int) -> dict[str, Any]:
    """``runs`` seeded runs of paper mode with ``method`` or of robust mode (``"robust"``)."""
    from uuvkit.planning import plan
    from uuvkit.scene import preset

    scene = preset(env)
    lengths, certified, times, walls = [], [], [], []
    for seed in range(runs):
        cpu, wall = time.process_time(), time.perf_counter()
        if method == "robust":
            result = plan(scene, mode="robust", seed=seed)
        else:
            result = plan(scene, algorithm=method, seed=seed,
                          budget=Budget.evaluations(PAPER_EVALUATIONS))
        times.append(time.process_time() - cpu)
        walls.append(time.perf_counter() - wall)
        lengths.append(result.length)
        certified.append(result.collision_free)
    return {**_summary(lengths, certified, times, env), "lengths": lengths,
            "certified": certified, "cpu_times": times, "wall_times": walls}


def ompl_available() -> bool:
    """True when OMPL's Python bindings import."""
    try:
        import ompl.geometric  # noqa: F401
    except ImportError:
        return False
    return True


def ompl_once(env: str, planner: str, seed: int, seconds: float) -> dict[str, Any]:
    """One OMPL run in this process (:func:`benchmarks.ompl_field.solve_once` with OMPL's own
    discrete motion checks and a wall-clock budget): the simplified path's length, certificate
    and CPU time."""
    from benchmarks.ompl_field import solve_once
    from uuvkit.planning.graded import PlanningField
    from uuvkit.scene import preset

    scene = preset(env)
    field = PlanningField(scene, 0.0)
    record = solve_once(scene, field, planner, seed, seconds, certified_motions=False,
                        cpu_clock=False)
    if not record["solved"]:
        return {**record, "certified": False}
    points = np.asarray(record.pop("points"))
    dense = np.vstack([np.linspace(a, b, max(2, int(np.linalg.norm(b - a) / 1e-3) + 1))
                       for a, b in zip(points[:-1], points[1:], strict=True)])
    return {**record, "certified": certify_polyline(points, field),
            "min_distance_1mm": float(np.min(field(dense)))}


def run_ompl(env: str, planner: str, runs: int, seconds: float) -> dict[str, Any]:
    """``runs`` OMPL runs, each in a fresh process (one seed per process)."""
    from benchmarks.ompl_field import run_worker

    records = [run_worker("benchmarks.bench_planning", env, planner, seed, seconds)
               for seed in range(runs)]
    summary = _summary([r["length"] for r in records], [r["certified"] for r in records],
                       [r["cpu_time"] for r in records], env)
    return {**summary, "records": records}


def _rows(env: str, label: str, figures: dict[str, Any], peer: str = "",
          peer_figures: dict[str, Any] | None = None, *, robust: bool = False,
          note: str = "") -> list[Row]:
    section = f"planning {env}"
    pv = {key: value for key, value in (peer_figures or {}).items()
          if isinstance(value, float) and np.isfinite(value)}  # an unsolved peer shows blank
    return [
        Row(section, f"{label}: median length", figures["median_length"], "m", peer,
            pv.get("median_length"), target=f"<= {TARGET[env]:.2f} m" if robust else "",
            met=(figures["median_length"] <= TARGET[env]) if robust else None,
            higher_is_better=False, note=note),
        Row(section, f"{label}: runs certified and <= {TARGET[env]:.2f} m",
            figures["within_target"], "%", peer, pv.get("within_target"),
            target=">= 95 %" if robust else "", met=(figures["within_target"] >= 95.0)
            if robust else None, note=note),
        Row(section, f"{label}: runs certified collision-free", figures["success"], "%", peer,
            pv.get("success"), note=note),
        Row(section, f"{label}: CPU time per run (max {figures['max_time']:.2f} s)",
            figures["median_time"], "s", peer, pv.get("median_time"),
            target="<= 1 s each" if robust else "",
            met=(figures["max_time"] <= 1.0) if robust else None, higher_is_better=False,
            note=note),
    ]


def run(runs: int = 25, ompl_runs: int = 3, ompl_seconds: float = OMPL_SECONDS,
        envs: tuple[str, ...] = ("env1", "env2", "env3"), paper_runs: int = 5,
        details: dict[str, Any] | None = None) -> list[Row]:
    """Measure every method on every environment; the rows of the table."""
    have_ompl = ompl_available()
    rows: list[Row] = []
    # the first plan in a process pays the imports and numba's cache load: measured apart
    from uuvkit.planning import plan

    cold = time.process_time()
    plan("env1", mode="robust")
    rows.append(Row("planning", "robust: first call in a process (imports, numba cache load)",
                    time.process_time() - cold, "s", higher_is_better=False,
                    note="not counted in the per-run times"))
    for env in envs:
        figures: dict[str, Any] = {}
        for planner in OMPL_PLANNERS:
            if have_ompl:
                figures[planner] = run_ompl(env, planner, ompl_runs, ompl_seconds)
        figures["robust"] = run_uuvkit(env, "robust", runs)
        for algorithm in PAPER_ALGORITHMS:
            try:
                figures[algorithm] = run_uuvkit(env, algorithm, paper_runs)
            except Exception as error:  # cmaes without the cma package
                figures[algorithm] = {"error": str(error)}
        peer_name = (f"OMPL InformedRRT* {ompl_seconds:g} s" if have_ompl
                     else "OMPL (peer missing)")
        note = "" if have_ompl else f"peer missing: pip install {OMPL_EXTRA}"
        rows += _rows(env, "robust", figures["robust"], peer_name,
                      figures.get("InformedRRTstar"), robust=True, note=note)
        for algorithm in PAPER_ALGORITHMS:
            if "error" in figures[algorithm]:
                rows.append(Row(f"planning {env}", f"paper {algorithm}", float("nan"), "",
                                note=figures[algorithm]["error"]))
                continue
            rows += _rows(env, f"paper {algorithm} {PAPER_EVALUATIONS // 1000} k evals",
                          figures[algorithm])
        for planner in OMPL_PLANNERS:
            if planner in figures:
                rows += _rows(env, f"OMPL {planner} {ompl_seconds:g} s", figures[planner])
            else:
                rows.append(Row(f"planning {env}", f"OMPL {planner}", float("nan"), "",
                                peer="peer missing", note=f"pip install {OMPL_EXTRA}"))
        if details is not None:
            details[env] = figures
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=25, help="seeded runs of robust mode")
    parser.add_argument("--paper-runs", type=int, default=5,
                        help="seeded runs of each paper-mode optimiser (CMA-ES takes ~7 s each)")
    parser.add_argument("--ompl-runs", type=int, default=3, help="runs per OMPL planner")
    parser.add_argument("--ompl-seconds", type=float, default=OMPL_SECONDS)
    parser.add_argument("--envs", nargs="*", default=["env1", "env2", "env3"],
                        choices=["env1", "env2", "env3"])
    parser.add_argument("--out", default="results/bench-planning")
    parser.add_argument("--ompl-worker", nargs=4, metavar=("ENV", "PLANNER", "SEED", "SECONDS"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.ompl_worker:
        env, planner, seed, seconds = args.ompl_worker
        from benchmarks.ompl_field import answer_worker

        answer_worker(ompl_once(env, planner, int(seed), float(seconds)))
    from benchmarks.run import _format
    from uuvkit.io import atomic_write_json, atomic_write_text

    details: dict[str, Any] = {}
    start = time.perf_counter()
    rows = run(args.runs, args.ompl_runs, args.ompl_seconds, tuple(args.envs), args.paper_runs,
               details)
    table = _format(rows)
    out = Path(args.out)
    atomic_write_json(out / "bench-planning.json",
                      {"rows": [r.as_dict() for r in rows], "details": details,
                       "runs": args.runs, "paper_runs": args.paper_runs,
                       "ompl_runs": args.ompl_runs,
                       "ompl": ompl_available(), "elapsed_s": time.perf_counter() - start})
    atomic_write_text(out / "bench-planning.md", f"# uuvkit planning benchmark\n\n{table}\n")
    print(table)
    print(f"\nwritten: {out / 'bench-planning.json'}, {out / 'bench-planning.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
