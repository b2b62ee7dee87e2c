"""``uuvkit fly``: a mission flown by the closed loop with LOS guidance in a scene's current
(the dynamic check; ``check-mission`` is the geometric one)."""

from __future__ import annotations

from pathlib import Path

import click

from uuvkit.cli.export import parse_origin
from uuvkit.cli.options import force_option, vehicle_option


@click.command("fly")
@click.argument("mission", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--scene", "scene_ref", required=True, help="Preset name or scene TOML.")
@vehicle_option(default=None)
@click.option("--controller", type=click.Choice(["pid", "t1", "it2"]), default="it2",
              show_default=True, help="The vehicle's shipped controller of this family.")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path),
              default=Path("results/fly"), show_default=True,
              help="Folder for flight.json.")
@click.option("--origin", default=None, metavar="LAT,LON",
              help="Latitude and longitude of the local origin [default: the scene's].")
@click.option("--clearance", type=float, default=0.0, show_default=True,
              help="Clearance the flown track must keep beyond the scene's, m.")
@click.option("--start-time", type=float, default=None,
              help="Field time of the start in a time-varying current, s [default: the "
                   "mission's departure (a .plan or GeoJSON of ours records it), else the "
                   "--plan's start time, else 0].")
@click.option("--plan", "plan_json", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="The path.json the mission came from: compare the arrival "
                                 "with its travel time (and start at its start time when the "
                                 "mission records none).")
@click.option("--acceptance", type=float, default=None,
              help="Radius of the circle of acceptance, m [default: 2].")
@click.option("--lookahead", type=float, default=None,
              help="LOS lookahead distance, m [default: 2].")
@force_option()
def fly(mission: Path, scene_ref: str, vehicle_ref: str | None, controller: str, out: Path,
        origin: str | None, clearance: float, start_time: float | None,
        plan_json: Path | None, acceptance: float | None, lookahead: float | None,
        force: bool) -> None:
    """Fly MISSION (.plan, .waypoints or GeoJSON) in SCENE: straight legs at each leg's
    ground speed, LOS guidance, the scene's current, thrust limits. Without --vehicle: the
    vehicle preset the mission names, else mUUV-WJ-1. Exit 0 when the vehicle arrives and the
    flown track keeps the clearance, 1 when not, 2 for bad input."""
    from uuvkit.experiments.flight import fly as run_fly
    from uuvkit.export.formats import read_mission
    from uuvkit.guidance.los import DEFAULT_ACCEPTANCE, DEFAULT_LOOKAHEAD
    from uuvkit.io import atomic_write_json, check_output_dir, prepare_output_dir

    latlon = parse_origin(origin)
    _check_numbers(clearance, start_time, acceptance, lookahead)
    foreign = read_mission(mission)
    planned_time, plan_start = None, None
    if plan_json is not None:
        from uuvkit.export.mission import plan_start_time
        from uuvkit.io import read_json
        from uuvkit.planning.result import PlanResult

        plan = PlanResult.from_json(read_json(plan_json), source=str(plan_json))
        planned_time, plan_start = plan.travel_time_s, plan_start_time(plan)
    start_time, origin_of_start = _start_time(start_time, foreign.departure_time, plan_start)
    check_output_dir(out, "fly", force=force)
    from uuvkit.scene import resolve_scene, scene_to_mapping
    from uuvkit.vehicle import recorded_preset, resolve_vehicle

    model = resolve_vehicle(vehicle_ref or recorded_preset(foreign.vehicle))
    world = resolve_scene(scene_ref)  # once: flown in, then written with the flight
    result = run_fly(mission, scene=world, vehicle=model, controller=controller,
                     origin=latlon, clearance=clearance, start_time=start_time,
                     planned_time=planned_time,
                     acceptance=DEFAULT_ACCEPTANCE if acceptance is None else acceptance,
                     lookahead=DEFAULT_LOOKAHEAD if lookahead is None else lookahead)
    prepare_output_dir(out, "fly", force)
    # the scene goes with the flight, so that `uuvkit view flight.json` can draw it
    document = {**result.to_json(), "scene": scene_to_mapping(world)}
    atomic_write_json(out / "flight.json", document)
    from uuvkit.report.results import read_result, view_report

    view_report([read_result(out / "flight.json")],
                title=f"uuvkit fly: {mission.name}").write_html(out / "view.html")
    click.echo(f"{result.vehicle}, {controller}, departing at field time {start_time:g} s "
               f"({origin_of_start}): {result.message}")
    click.echo(f"cross-track error RMS {result.cross_track_rms_m:.3f} m, max "
               f"{result.cross_track_max_m:.3f} m; thrusters saturated "
               f"{100 * result.saturated_fraction:.1f} % of the time")
    slow = result.legs_not_held
    if slow:
        names = ", ".join(f"leg {k} (waypoint {k} -> {k + 1})" for k in slow)
        click.echo(f"commanded ground speed not held on: {names}")
    else:
        click.echo("every leg's commanded ground speed held")
    click.echo(f"written: {out / 'flight.json'}, {out / 'view.html'}")
    raise click.exceptions.Exit(0 if result.success else 1)


def _check_numbers(clearance: float, start_time: float | None, acceptance: float | None,
                   lookahead: float | None) -> None:
    """The numeric options checked before the scene, mission and vehicle are loaded (the
    harbour's meshes took seconds before a --lookahead of 0 was refused)."""
    from uuvkit import validation
    from uuvkit.errors import ParameterError

    validation.real(clearance, "--clearance", ParameterError, low=0.0)
    if start_time is not None:
        validation.real(start_time, "--start-time", ParameterError)
    for name, value in (("--acceptance", acceptance), ("--lookahead", lookahead)):
        if value is not None:
            validation.real(value, name, ParameterError, low=0.0, low_open=True)


def _start_time(given: float | None, mission: float | None, plan: float | None
                ) -> tuple[float, str]:
    """The field time of the start and where it came from: ``--start-time``, else the
    mission's departure, else the ``--plan``'s start, else 0."""
    if given is not None:
        return given, "--start-time"
    if mission is not None:
        if plan is not None and abs(plan - mission) > 1e-6:
            click.echo(f"note: the mission departs at field time {mission:g} s, the plan at "
                       f"{plan:g} s; flying the mission's (--start-time chooses)", err=True)
        return mission, "the mission's departure"
    if plan is not None:
        return plan, "the plan's start"
    return 0.0, "no departure recorded"
