"""`uuvkit plan`: a collision-free spline path through a scene."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from uuvkit.cli.options import (
    figures_option,
    force_option,
    out_option,
    positive_int,
    seed_option,
    vehicle_option,
)
from uuvkit.optimize import ALGORITHMS


@click.command("plan")
@click.argument("scene_ref", metavar="SCENE")
@click.option("--algorithm", type=click.Choice(list(ALGORITHMS)),
              default="ica", show_default=True)
@click.option("--iterations", type=int, default=1000, show_default=True)
@click.option("--evaluations", type=int, default=None,
              help="Budget in objective evaluations instead of (or as well as) iterations.")
@click.option("--population", type=int, default=None,
              help="Countries / particles / bees (default 100).")
@click.option("--control-points", type=int, default=5, show_default=True)
@click.option("--samples", type=int, default=100, show_default=True,
              help="nop: samples of the paper's cost.")
@click.option("--mode", type=click.Choice(["paper", "robust"]), default="paper",
              show_default=True, help="The paper's cost, or uuvkit's certified robust planner.")
@click.option("--clearance", type=float, default=0.0, show_default=True,
              help="Safety margin around obstacles, m (robust mode).")
@click.option("--tuned", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Use the tuned settings of --algorithm from this file (the tuned.json of "
                   "`uuvkit experiment optimizers`; graded cost's in robust mode).")
@click.option("--objective", type=click.Choice(["length", "time"]), default="length",
              show_default=True,
              help="Shortest path, or fastest through the scene's current at --speed (robust "
                   "mode).")
@click.option("--speed", type=float, default=None,
              help="Speed through the water, m/s: needed by --objective time; with length the "
                   "path's travel time is reported.")
@click.option("--start-time", default="0",
              help="Start in a time-varying current: seconds since the field's first time, or "
                   "an ISO 8601 date and time.")
@vehicle_option()
@seed_option()
@out_option("results/plan")
@figures_option()
@force_option()
def plan(scene_ref: str, algorithm: str, iterations: int, evaluations: int | None,
         population: int | None, control_points: int, samples: int, mode: str,
         clearance: float, tuned: Path | None, objective: str, speed: float | None,
         start_time: str, vehicle_ref: str, seed: int, out: Path, figures: bool,
         force: bool) -> None:
    """Plan a spline path through SCENE (a preset name or a TOML file)."""
    import numpy as np

    from uuvkit.cli.progress import iteration_progress
    from uuvkit.io import (
        atomic_write_json,
        atomic_write_text,
        check_output_dir,
        csv_text,
        prepare_output_dir,
    )
    from uuvkit.optimize import Budget
    from uuvkit.planning import plan as run_plan
    from uuvkit.scene import resolve_scene, scene_to_mapping

    for name, value in (("--iterations", iterations), ("--evaluations", evaluations),
                        ("--population", population), ("--control-points", control_points),
                        ("--samples", samples)):
        positive_int(name, value)
    begin: float | str = start_time
    try:
        begin = float(start_time)
    except ValueError:
        pass  # a date: converted with the field's first time
    options = None
    if tuned is not None:
        from uuvkit.experiments.optimizer_study import load_tuned

        options = load_tuned(tuned, algorithm, "graded" if mode == "robust" else "paper")
        if population is not None:
            options = options.with_population(population)
    scene = resolve_scene(scene_ref)
    check_output_dir(out, "plan", force=force)
    with iteration_progress(f"{algorithm} on {scene.name}", iterations) as advance:
        result = run_plan(scene, algorithm=algorithm,
                          budget=Budget(max_iterations=iterations, max_evaluations=evaluations),
                          population=population,
                          control_points=control_points, samples=samples, seed=seed,
                          mode=mode, clearance=clearance,  # type: ignore[arg-type]
                          options=options, callback=advance,
                          objective=objective,  # type: ignore[arg-type]
                          speed=speed, start_time=begin, vehicle=vehicle_ref)
    prepare_output_dir(out, "plan", force)
    atomic_write_json(out / "path.json", result.to_json())
    atomic_write_text(out / "path.csv", csv_text(("x", "y", "z"), result.samples.tolist()))
    written = [out / "path.json", out / "path.csv"]
    if figures:
        from uuvkit.report.figures import path_figure

        written.append(path_figure(scene_to_mapping(result.scene),
                                   {f"{algorithm} path": result.samples}, out / "path.png",
                                   title=f"{scene.name}: {algorithm}, length "
                                         f"{result.length:.3f} m"))
    click.echo(f"{scene.name}: {algorithm} seed {seed}: cost {result.cost:.6g}, length "
               f"{result.length:.4f} m, {certification_line(result.certification)}, "
               f"{result.nfev} evaluations, {result.wall_time_s:.2f} s")
    if result.speed_through_water_m_s is not None:
        click.echo(travel_line(result))
    click.echo(f"control points: {np.round(result.control_points, 3).tolist()}")
    click.echo(f"written: {', '.join(map(str, written))}")


def certification_line(cert: Any, obstacles: str = "every obstacle") -> str:
    """The verdict with the three clearances named apart: the certified distance (the scene's
    clearance + the extra ``--clearance``) from ``obstacles``, the proven and the measured
    margin beyond the scene's clearance (:class:`uuvkit.planning.records.Certification`; the
    plan's and the survey's line)."""
    verdict = "collision-free (certified)" if cert.certified else "NOT collision-free"
    verdict += (f" at {cert.certified_distance_m:g} m from {obstacles} (scene clearance "
                f"{cert.scene_clearance_m:g} m + extra clearance (--clearance) "
                f"{cert.extra_clearance_m:g} m)")
    beyond = (f" beyond the scene clearance {cert.scene_clearance_m:g} m"
              if cert.scene_clearance_m > 0.0 else "")
    if cert.proven_min_margin_m is not None:
        verdict += f"; proven margin >= {cert.proven_min_margin_m:.4f} m"
    return f"{verdict}; measured margin {cert.measured_min_margin_m:.4f} m{beyond}"


def travel_line(result: Any) -> str:
    """One line of travel figures: time, energy and the shortest path's time for comparison."""
    speed = result.speed_through_water_m_s
    if result.travel_time_s is None:
        return f"at {speed:g} m/s through the water the current beats the vehicle on this path"
    line = (f"at {speed:g} m/s through the water: travel time {result.travel_time_s:.2f} s, "
            f"energy {result.energy_J:.4g} J ({result.vehicle.name} drag)")
    shortest = result.shortest_path_travel_time_s
    if result.objective == "time" and shortest is not None:
        line += (f"; the shortest path takes {shortest:.2f} s "
                 f"({100.0 * (1.0 - result.travel_time_s / shortest):.1f} % saved)")
    elif result.objective == "time":
        line += "; the shortest path is infeasible in this current"
    if "no current" in result.message:
        line += "; the scene has no current: travel time = length / V"
    return line
