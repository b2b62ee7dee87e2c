"""Robust mode against OMPL on the shipped seabed examples (issue 15: "within 3 % of OMPL").

Usage: ``python -m benchmarks.bench_planning_seabed [--scenes harbour ridge-crossing]
[--planners RRTstar InformedRRTstar BITstar] [--ompl-seeds N] [--ompl-seconds S]
[--robust-seeds R] [--out DIR]`` (run by ``make bench-planning`` after the primitive scenes).

Both sides plan in the same field: :class:`uuvkit.planning.graded.PlanningField` of the example
(seabed and meshes, the scene's clearance subtracted, the bounds), the field the robust planner
certifies with, and the same start, goal and clearance.

- uuvkit: ``uuvkit.plan(scene, mode="robust", seed=s)`` (what ``uuvkit plan NAME --mode
  robust`` runs), ``--robust-seeds`` seeds (seed 0 is the CLI's default and the one compared);
- OMPL 2.0.1 (``ompl`` extra): asymptotically optimal planners (RRT*, Informed RRT*, BIT*;
  ABIT* and AIT* are not in the 2.0.1 Python bindings), path-length objective, each seed in its
  own process, a budget of ``--ompl-seconds`` CPU seconds per run, then
  ``PathSimplifier.simplifyMax`` (shortcutting, vertex reduction, B-spline smoothing, all under
  the same validity checks). States and motions are checked in the field by its declared
  guarantee (:mod:`benchmarks.ompl_field`): a motion is valid when the sampled distances minus
  the Lipschitz bound over each gap stay > 0, so OMPL's paths are proven clear, not sampled.

Every path is certified by uuvkit's certifier: the spline by
:func:`uuvkit.planning.certify.certify_curve` (inside ``plan``), OMPL's polylines leg by leg
(:func:`uuvkit.export.waypoints.certify_leg`). The ratio row is uuvkit's length (seed 0) over
the shortest certified OMPL path of all planners and seeds; the target is <= 1.03.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.harness import Row

EXAMPLES = ("harbour", "ridge-crossing")
OMPL_PLANNERS = ("RRTstar", "InformedRRTstar", "BITstar")
#: CPU seconds per OMPL run and seeds per planner.
OMPL_SECONDS = 20.0
OMPL_SEEDS = 5
ROBUST_SEEDS = 3
#: uuvkit's length may exceed the best OMPL length by at most this factor (the issue's 3 %).
WITHIN = 1.03
OMPL_EXTRA = "ompl==2.0.1"


def ompl_worker(name: str, planner: str, seed: int, seconds: float) -> dict[str, Any]:
    """One OMPL run on example ``name`` in this process, certified by uuvkit."""
    from benchmarks.ompl_field import certify_polyline_legs, solve_once
    from uuvkit.planning.graded import PlanningField
    from uuvkit.scene import resolve_scene

    scene = resolve_scene(name)
    field = PlanningField(scene, 0.0)
    record = solve_once(scene, field, planner, seed, seconds)
    if record["solved"]:
        clear, bound = certify_polyline_legs(np.asarray(record["points"]), field)
        record["certified"], record["lower_bound"] = clear, (bound if clear else None)
    else:
        record["certified"], record["lower_bound"] = False, None
    return record


def run_ompl(name: str, planner: str, seeds: int, seconds: float) -> list[dict[str, Any]]:
    """``seeds`` runs, each in a fresh process (OMPL's RNG is seeded once per process)."""
    from benchmarks.ompl_field import run_worker

    records = []
    for seed in range(seeds):
        records.append(run_worker("benchmarks.bench_planning_seabed", name, planner, seed,
                                  seconds))
        print(f"   {name} {planner} seed {seed}: {records[-1]['length']:.4f} m, certified "
              f"{records[-1]['certified']}", flush=True)
    return records


def run_robust(name: str, seeds: int) -> list[dict[str, Any]]:
    """Robust mode with seeds 0 .. seeds - 1: length, certificate, CPU time."""
    from uuvkit.planning import plan
    from uuvkit.scene import resolve_scene

    scene = resolve_scene(name)
    records = []
    for seed in range(seeds):
        cpu, wall = time.process_time(), time.perf_counter()
        result = plan(scene, mode="robust", seed=seed)
        records.append({
            "seed": seed, "length": float(result.length),
            "certified": bool(result.collision_free),
            "clearance": float(scene.clearance),
            "lower_bound": result.certification.proven_min_margin_m,
            "winner": result.robust.winner if result.robust else None,
            "control_points": result.robust.control_points_used if result.robust else 0,
            "cpu_time": time.process_time() - cpu, "wall_time": time.perf_counter() - wall,
            "knots": np.asarray(result.knots).tolist()})
        print(f"   {name} robust seed {seed}: {result.length:.4f} m, certified "
              f"{result.collision_free}", flush=True)
    return records


def best_certified(records: list[dict[str, Any]]) -> float:
    """Shortest certified length of ``records`` (NaN when none certified)."""
    lengths = [r["length"] for r in records if r["certified"]]
    return float(min(lengths)) if lengths else float("nan")


def summary(name: str, robust: list[dict[str, Any]], ompl: dict[str, list[dict[str, Any]]]
            ) -> dict[str, Any]:
    """The figures the rows and docs show for one scene.

    ``straight`` is |goal - start|, a lower bound of every path's length, so
    ``uuvkit_length / straight`` bounds the ratio to any planner, however long it runs.
    """
    from uuvkit.scene import resolve_scene

    scene = resolve_scene(name)
    straight = float(np.linalg.norm(np.subtract(scene.goal, scene.start)))
    uuvkit_length = robust[0]["length"]
    per_planner = {planner: {
        "best_certified_length": best_certified(records),
        "median_length": float(np.median([r["length"] for r in records if r["solved"]]))
        if any(r["solved"] for r in records) else float("nan"),
        "certified": sum(bool(r["certified"]) for r in records), "runs": len(records),
        "median_cpu_time": float(np.median([r["cpu_time"] for r in records]))}
        for planner, records in ompl.items()}
    best = min((p["best_certified_length"] for p in per_planner.values()
                if np.isfinite(p["best_certified_length"])), default=float("nan"))
    later = [r["cpu_time"] for r in robust[1:]] or [robust[0]["cpu_time"]]
    return {"scene": name, "clearance": float(scene.clearance), "straight": straight,
            "uuvkit_length": uuvkit_length, "uuvkit_certified": robust[0]["certified"],
            "uuvkit_lower_bound": robust[0]["lower_bound"],
            "uuvkit_lengths": [r["length"] for r in robust],
            "uuvkit_all_certified": all(r["certified"] for r in robust),
            "uuvkit_first_cpu_time": robust[0]["cpu_time"],
            "uuvkit_cpu_time": float(np.median(later)), "ompl": per_planner,
            "best_ompl_length": best,
            "ratio": uuvkit_length / best if np.isfinite(best) else float("nan"),
            "ratio_bound": uuvkit_length / straight}


def rows_for(figures: dict[str, Any], seconds: float, seeds: int) -> list[Row]:
    """Rows of one scene's summary (lengths in the JSON at full precision; the markdown table
    of :func:`figures_table` shows them to 0.1 mm)."""
    section = f"planning {figures['scene']}"
    best = figures["best_ompl_length"]
    excess = 100.0 * (figures["ratio"] - 1.0)
    peer = f"best OMPL ({seeds} seeds x {seconds:g} CPU s, simplified)"
    rows = [
        Row(section, "robust seed 0: length, certified at the scene's clearance"
            if figures["uuvkit_certified"] else "robust seed 0: length, NOT certified",
            figures["uuvkit_length"], "m", peer, best if np.isfinite(best) else None,
            higher_is_better=False),
        Row(section, "robust: length over the best OMPL length, minus 1", excess, "%",
            target=f"<= {100 * (WITHIN - 1):.0f} %, certified",
            met=bool(figures["uuvkit_certified"] and figures["ratio"] <= WITHIN)
            if np.isfinite(figures["ratio"]) else None, higher_is_better=False),
        Row(section, "robust: length over the straight line start-goal, minus 1 (bounds the "
            "above for any planner and budget)", 100.0 * (figures["ratio_bound"] - 1.0), "%",
            higher_is_better=False),
        Row(section, f"robust: longest of seeds 0-{len(figures['uuvkit_lengths']) - 1}",
            max(figures["uuvkit_lengths"]), "m",
            note="all certified" if figures["uuvkit_all_certified"] else "NOT all certified",
            higher_is_better=False),
        Row(section, "robust: CPU time per run (median; the process's first run "
            f"{figures['uuvkit_first_cpu_time']:.1f} s with the kernels' load)",
            figures["uuvkit_cpu_time"], "s", higher_is_better=False),
    ]
    for planner, p in figures["ompl"].items():
        rows.append(Row(section, f"OMPL {planner}: best certified length "
                        f"({p['certified']} of {p['runs']} certified)",
                        p["best_certified_length"], "m",
                        note=f"median {p['median_length']:.4f} m, "
                             f"{p['median_cpu_time']:.1f} CPU s per run",
                        higher_is_better=False))
    return rows


def figures_table(details: dict[str, Any], seconds: float, seeds: int) -> str:
    """Markdown: per scene, uuvkit's length and each planner's best and median, to 0.1 mm."""
    planners = list(next(iter(details.values()))["ompl"]) if details else []
    head = ["scene", "clearance", "uuvkit robust (seed 0)", *[f"OMPL {p} best / median"
                                                            for p in planners],
            "best OMPL", "uuvkit / best OMPL", "uuvkit / line"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, f in details.items():
        cells = [name, f"{f['clearance']:g} m",
                 f"{f['uuvkit_length']:.4f} m" + (" certified" if f["uuvkit_certified"]
                                                   else " NOT certified")]
        cells += [f"{p['best_certified_length']:.4f} / {p['median_length']:.4f} m "
                  f"({p['certified']}/{p['runs']} certified)" for p in f["ompl"].values()]
        cells += [f"{f['best_ompl_length']:.4f} m", f"{f['ratio']:.6f}",
                  f"{f['ratio_bound']:.6f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return (f"OMPL: {seeds} seeds per planner, {seconds:g} CPU s per run, "
            "PathSimplifier.simplifyMax.\n\n" + "\n".join(lines))


def run(scenes: tuple[str, ...] = EXAMPLES, planners: tuple[str, ...] = OMPL_PLANNERS,
        ompl_seeds: int = OMPL_SEEDS, ompl_seconds: float = OMPL_SECONDS,
        robust_seeds: int = ROBUST_SEEDS, details: dict[str, Any] | None = None) -> list[Row]:
    """Measure robust mode and OMPL on every scene; the rows of the table."""
    from benchmarks.bench_planning import ompl_available

    have_ompl = ompl_available()
    rows: list[Row] = []
    for name in scenes:
        robust = run_robust(name, robust_seeds)
        ompl = {planner: run_ompl(name, planner, ompl_seeds, ompl_seconds)
                for planner in planners} if have_ompl else {}
        figures = summary(name, robust, ompl)
        rows += rows_for(figures, ompl_seconds, ompl_seeds)
        if not have_ompl:
            rows.append(Row(f"planning {name}", "OMPL", float("nan"), "", peer="peer missing",
                            note=f"pip install {OMPL_EXTRA}"))
        if details is not None:
            details[name] = {**figures, "robust_records": robust, "ompl_records": ompl}
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenes", nargs="*", default=list(EXAMPLES), choices=list(EXAMPLES))
    parser.add_argument("--planners", nargs="*", default=list(OMPL_PLANNERS))
    parser.add_argument("--ompl-seeds", type=int, default=OMPL_SEEDS)
    parser.add_argument("--ompl-seconds", type=float, default=OMPL_SECONDS,
                        help="CPU seconds per OMPL run")
    parser.add_argument("--robust-seeds", type=int, default=ROBUST_SEEDS)
    parser.add_argument("--out", default="results/bench-planning")
    parser.add_argument("--ompl-worker", nargs=4, metavar=("SCENE", "PLANNER", "SEED", "SECONDS"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.ompl_worker:
        name, planner, seed, seconds = args.ompl_worker
        from benchmarks.ompl_field import answer_worker

        answer_worker(ompl_worker(name, planner, int(seed), float(seconds)))
    from benchmarks.bench_planning import ompl_available
    from benchmarks.run import _format
    from uuvkit.io import atomic_write_json, atomic_write_text

    details: dict[str, Any] = {}
    start = time.perf_counter()
    rows = run(tuple(args.scenes), tuple(args.planners), args.ompl_seeds, args.ompl_seconds,
               args.robust_seeds, details)
    table = _format(rows)
    settings = {"ompl_seeds": args.ompl_seeds, "ompl_cpu_seconds": args.ompl_seconds,
                "planners": list(args.planners), "robust_seeds": args.robust_seeds,
                "simplification": "PathSimplifier.simplifyMax",
                "motion_validity": "sampled distances minus the Lipschitz bound per gap > 0",
                "within": WITHIN, "ompl": ompl_available(),
                "threads": {k: os.environ.get(k) for k in ("OPENBLAS_NUM_THREADS",
                                                           "NUMBA_NUM_THREADS")}}
    out = Path(args.out)
    atomic_write_json(out / "bench-planning-seabed.json",
                      {"rows": [r.as_dict() for r in rows], "settings": settings,
                       "details": details, "elapsed_s": time.perf_counter() - start})
    figures = {name: {k: v for k, v in d.items() if not k.endswith("_records")}
               for name, d in details.items()}
    atomic_write_text(out / "bench-planning-seabed.md",
                      f"# uuvkit robust mode against OMPL on the seabed examples\n\n"
                      f"{figures_table(figures, args.ompl_seconds, args.ompl_seeds)}\n\n"
                      f"settings: {json.dumps(settings)}\n\n{table}\n")
    print(table)
    print(f"\nwritten: {out / 'bench-planning-seabed.json'}, {out / 'bench-planning-seabed.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
