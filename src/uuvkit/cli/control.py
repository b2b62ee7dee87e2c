"""`uuvkit tune` (Table 4, Fig. 13) and `uuvkit track` (Table 7, Figs. 16-21)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from uuvkit.cli.options import (
    figures_option,
    force_option,
    load_vehicle_model,
    off_channels_note,
    out_option,
    positive_int,
    seed_option,
    vehicle_option,
)
from uuvkit.errors import ParameterError, TooLongError
from uuvkit.scene import scene_to_mapping


def _controllers(value: str) -> list[str]:
    from uuvkit.control.controllers import CONTROLLERS

    known = CONTROLLERS.names()
    names = list(known) if value == "all" else [v.strip() for v in value.split(",")]
    for name in names:
        if name not in CONTROLLERS:
            raise ParameterError(f"unknown controller {name!r}; choose {', '.join(known)} or "
                                 "all", field="--controller")
    return names


@click.command("tune")
@click.option("--controller", default="it2", show_default=True,
              help="pid, t1, it2, a comma list, or all.")
@click.option("--evaluations", type=int, default=1000, show_default=True,
              help="Nelder-Mead budget (function evaluations).")
@click.option("--pid-derivative-weight", "derivative_weight", type=float, default=0.0,
              show_default=True,
              help="PID only: weight c of the reference's rate in the derivative, 0..1 "
                   "(0: on the measurement; 1: on the error). Fixed, not tuned.")
@vehicle_option()
@out_option("results/tune")
@force_option()
def tune(controller: str, evaluations: int, derivative_weight: float, vehicle_ref: str,
         out: Path, force: bool) -> None:
    """Tune controllers with Nelder-Mead on J (eq. 48) from their hand-tuned starts."""
    from dataclasses import replace

    from uuvkit.control import PIDParams
    from uuvkit.io import atomic_write_json, atomic_write_text, prepare_output_dir
    from uuvkit.report.figures import tuning_figure
    from uuvkit.simulation.tuning import TuningSetup, params_document
    from uuvkit.simulation.tuning import tune as run_tuning

    positive_int("--evaluations", evaluations)
    names = _controllers(controller)
    model = load_vehicle_model(vehicle_ref)
    try:
        pid_start = replace(PIDParams.hand_tuned(model), derivative_weight=derivative_weight)
    except ParameterError as error:
        raise ParameterError(error.problem, field="--pid-derivative-weight") from None
    setup = TuningSetup(evaluations=evaluations)
    prepare_output_dir(out, "tune", force)  # each controller's results are kept as it ends
    note = off_channels_note(model)
    if note:
        click.echo(note)
    histories = {}
    for name in names:
        folder = out if len(names) == 1 else out / name
        click.echo(f"tuning {name} on {model.params.name} ({evaluations} evaluations) ...")
        result = run_tuning(name, setup=setup, vehicle=model,
                            start=pid_start if name == "pid" else None)
        atomic_write_json(folder / "params.json", params_document(result, setup))
        rows = "\n".join(f"{i + 1},{j!r}" for i, j in enumerate(result.history))
        atomic_write_text(folder / "tuning.csv", "evaluation,J\n" + rows + "\n")
        tuning_figure({name: result.history}, folder / "tuning.png",
                      title=f"Nelder-Mead tuning of {name}")
        histories[name] = result.history
        click.echo(f"  {name}: initial J = {result.initial_J:.6g}, optimal J = {result.J:.6g} "
                   f"({result.nfev} evaluations, {result.wall_time_s:.1f} s) -> {folder}")
    if len(names) > 1:
        tuning_figure(histories, out / "tuning.png", title="Nelder-Mead tuning (Fig. 13)")


def load_plan(ref: str, *, seed: int, iterations: int) -> tuple[Any, Any]:
    """A scene (planned with ICA first) or a path.json -> (Scene, PlanResult)."""
    from uuvkit.scene import resolve_scene

    path = Path(ref)
    if path.suffix == ".json":
        from uuvkit.io import MAX_RESULT_BYTES, read_json
        from uuvkit.planning.result import PlanResult

        result = PlanResult.from_json(read_json(path, max_bytes=MAX_RESULT_BYTES), source=ref)
        return result.scene, result
    from uuvkit.optimize import Budget
    from uuvkit.planning import plan

    scene = resolve_scene(ref)
    click.echo(f"planning {scene.name} with ICA (seed {seed}, {iterations} iterations) ...")
    return scene, plan(scene, algorithm="ica", budget=Budget(max_iterations=iterations),
                       seed=seed)


def load_path_knots(ref: str, *, seed: int, iterations: int) -> tuple[Any, Any, dict[str, Any]]:
    """A scene (planned with ICA first) or a path.json -> (scene, knots, plan document)."""
    scene, result = load_plan(ref, seed=seed, iterations=iterations)
    return scene, result.knots, result.to_json()


def _planned_vehicle(planned: Any) -> str:
    """The preset a plan was made for (its ``vehicle`` record), else the default vehicle."""
    from uuvkit.vehicle import recorded_preset

    return recorded_preset(None if planned.vehicle is None else planned.vehicle.name)


@click.command("track")
@click.argument("source", metavar="SCENE|path.json")
@click.option("--controller", default="all", show_default=True,
              help="pid, t1, it2, a comma list, or all (figures compare them).")
@click.option("--params", "params_file", type=click.Path(dir_okay=False, path_type=Path),
              help="params.json of a tuned controller (default: the shipped tuned ones).")
@click.option("--iterations", type=int, default=1000, show_default=True,
              help="ICA iterations when SOURCE is a scene.")
@click.option("--speed", type=float, default=None,
              help="V_d, m/s (default: the vehicle's cruise_speed).")
@vehicle_option(default=None)
@seed_option()
@out_option("results/track")
@figures_option()
@force_option()
def track(source: str, controller: str, params_file: Path | None, iterations: int,
          speed: float | None, vehicle_ref: str | None, seed: int, out: Path, figures: bool,
          force: bool) -> None:
    """Track a planned path (or plan one first) in closed loop and write the results.

    Without --vehicle: the vehicle the path was planned for (its path.json records it, when
    it is a preset), else mUUV-WJ-1."""
    import numpy as np

    from uuvkit.io import atomic_write_json, atomic_write_text, check_output_dir, prepare_output_dir
    from uuvkit.simulation.result import TrackResult, trajectory_csv
    from uuvkit.simulation.tracking import track_path
    from uuvkit.simulation.tuning import load_params, shipped_params

    positive_int("--iterations", iterations)
    names = _controllers(controller)
    if params_file is not None and len(names) != 1:
        raise ParameterError("--params needs exactly one --controller", field="--params")
    if speed is not None and not (np.isfinite(speed) and speed > 0):
        raise ParameterError(f"must be > 0 m/s, got {speed}", field="--speed")
    if vehicle_ref is not None:
        load_vehicle_model(vehicle_ref)  # a bad --vehicle fails before any planning
    check_output_dir(out, "track", force=force)
    scene, planned = load_plan(source, seed=seed, iterations=iterations)
    model = load_vehicle_model(vehicle_ref or _planned_vehicle(planned))
    given_speed = speed
    speed = model.params.cruise_speed if speed is None else speed
    # a plan made for a speed through the water is flown at its ground-speed profile (issue 16)
    from uuvkit.guidance.path import planned_ground_speed

    profile = planned_ground_speed(planned) if given_speed is None else None
    if profile is not None and planned.speed_through_water_m_s is not None:
        speed = planned.speed_through_water_m_s
    params_of = {name: load_params(params_file, name, vehicle=model.params.name) if params_file
                 else shipped_params(name, model) for name in names}
    # every controller runs before anything is written: a diverging one leaves no output
    try:
        results = {name: track_path(planned.knots, params_of[name], vehicle=model, speed=speed,
                                    current=scene.current, ground_speed=profile,
                                    start_time=(0.0 if planned.travel is None
                                                else planned.travel.start_time_s))
                   for name in names}
    except TooLongError as error:
        # the reference's length is the path's (the file's knots) over the speed: name both
        raise ParameterError(f"the path is too long to track at {speed:g} m/s: "
                             f"{error.problem} (a higher --speed shortens it)",
                             source=source, field="knots") from None
    tracked = TrackResult.from_runs(
        scene=scene_to_mapping(scene), knots=planned.knots, speed=speed, results=results,
        path_samples=planned.samples if planned.samples.size else None,
        vehicle=model.params.name, channels_off=model.authority.off_axes)
    note = off_channels_note(model)
    pace = (f"at {speed:g} m/s through the water (the plan's ground-speed profile)"
            if profile is not None else f"at {speed:g} m/s")
    click.echo(f"{model.params.name} {pace}" + (f"; {note}" if note else ""))
    if scene.current is not None:
        click.echo(f"in the scene's current: {scene.current.summary()}")
    prepare_output_dir(out, "track", force)
    for name, res in results.items():
        csv_name = "trajectory.csv" if name == names[0] else f"trajectory_{name}.csv"
        atomic_write_text(out / csv_name, trajectory_csv(res))
        run = tracked.runs[name]
        click.echo(f"  {name}: J = {res.J:.5g}, RMS error (after 5 s) = "
                   f"{run['rms_position_error_m'] * 100:.2f} cm, final error = "
                   f"{run['final_position_error_m'] * 100:.2f} cm")
    atomic_write_json(out / "track.json", tracked.to_json())
    written = "track.json, trajectory*.csv"
    if figures:
        from uuvkit.report.figures import path_figure, signals_figure, thrusts_figure

        first = results[names[0]]
        signals_figure(first.t, first.reference.pose(),
                       {n: r.states for n, r in results.items()}, out / "signals.png",
                       title=f"{scene.name}: desired and tracked signals")
        thrusts_figure(first.t, {n: r.thrusts for n, r in results.items()},
                       out / "thrusts.png", title=f"{scene.name}: jet forces")
        samples = (tracked.path_samples if tracked.path_samples is not None
                   else first.reference.position)
        path_figure(scene_to_mapping(scene), {"planned path": np.asarray(samples)},
                    out / "path3d.png",
                    trajectories={n: r.states[:, :3] for n, r in results.items()})
        written += ", signals.png, thrusts.png, path3d.png"
    click.echo(f"written: {out}/{written}")
