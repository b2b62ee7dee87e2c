"""``uuvkit export`` (a planned path as a mission with certified legs) and ``uuvkit
check-mission`` (a mission made elsewhere, leg by leg against a scene)."""

from __future__ import annotations

from pathlib import Path

import click

from uuvkit.cli.options import force_option
from uuvkit.errors import InvalidInputError
from uuvkit.export.registry import format_names


def parse_origin(text: str | None) -> tuple[float, float] | None:
    """``"LAT,LON"`` (degrees) -> (latitude, longitude); a one-line error otherwise."""
    if text is None:
        return None
    parts = text.split(",")
    try:
        lat, lon = (float(p) for p in parts)
    except ValueError:
        raise InvalidInputError(f"must be LATITUDE,LONGITUDE in degrees, got {text!r}",
                                field="--origin") from None
    if not -90.0 <= lat <= 90.0:
        raise InvalidInputError(f"latitude must be in [-90, 90] degrees, got {lat:g}",
                                field="--origin")
    if not -180.0 <= lon <= 360.0:
        raise InvalidInputError(f"longitude must be in [-180, 360] degrees, got {lon:g}",
                                field="--origin")
    return lat, lon


@click.command("export")
@click.argument("path_json", type=click.Path(dir_okay=False, path_type=Path),
                metavar="PATH_JSON")
@click.option("--format", "fmt", required=True, metavar="FORMAT",
              help=f"One of {', '.join(format_names())} (uuvkit.export.registry).")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path),
              default=Path("results/export"), show_default=True)
@click.option("--origin", default=None, metavar="LAT,LON",
              help="Latitude and longitude of the local origin, degrees [default: the scene's "
                   "[origin]].")
@click.option("--clearance", type=float, default=None,
              help="Clearance beyond the scene's every leg is certified at, m [default: the "
                   "path's].")
@click.option("--tolerance", type=float, default=0.5, show_default=True,
              help="Largest distance of a leg from the planned spline, m.")
@click.option("--speed", type=float, default=None,
              help="Speed through the water, m/s [default: the plan's, or its vehicle's].")
@click.option("--altitude-frame", type=click.Choice(["relative", "terrain"]),
              default="relative", show_default=True,
              help="relative: altitude = z (negative = depth); terrain: above the seabed.")
@click.option("--ros-distro", type=click.Choice(["humble", "jazzy"]), default="jazzy",
              show_default=True,
              help="rosbag2: the ROS 2 distribution whose bag version to write (5 or 8).")
@click.option("--max-items", type=int, default=700, show_default=True,
              help="Most mission items a QGC plan or WPL may hold (ArduSub stores about 700).")
@force_option()
def export(path_json: Path, fmt: str, out: Path, origin: str | None, clearance: float | None,
           tolerance: float, speed: float | None, altitude_frame: str, ros_distro: str,
           max_items: int, force: bool) -> None:
    """Write the path of PATH_JSON as a mission whose straight legs are certified clear,
    each with the ground speed the plan assumed on it."""
    from uuvkit.export.mission import plan_mission
    from uuvkit.io import MAX_RESULT_BYTES, check_output_dir, prepare_output_dir, read_json
    from uuvkit.planning.result import PlanResult

    if fmt not in format_names():  # one line naming the known ones
        raise InvalidInputError(f"unknown format {fmt!r}: one of {', '.join(format_names())}",
                                field="--format")
    latlon = parse_origin(origin)
    check_output_dir(out, "export", force=force)
    plan = PlanResult.from_json(read_json(path_json, max_bytes=MAX_RESULT_BYTES),
                                source=str(path_json))
    found = plan_mission(plan, fmt, origin=latlon, clearance=clearance, tolerance=tolerance,
                         speed=speed, altitude_frame=altitude_frame,  # type: ignore[arg-type]
                         ros_distro=ros_distro, max_items=max_items)
    prepare_output_dir(out, "export", force)  # only once everything is known to work
    done = found.write(out)
    click.echo(done.summary())
    if done.mission.triggers:
        click.echo(f"camera: {len(done.mission.triggers) // 2} survey lines triggered "
                   f"(MAV_CMD_DO_SET_CAM_TRIGG_DIST)")
    click.echo(f"written: {done.path}")


@click.command("check-mission")
@click.argument("mission", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--scene", "scene_ref", required=True, help="Preset name or scene TOML.")
@click.option("--clearance", type=float, default=0.0, show_default=True,
              help="Clearance each leg must keep beyond the scene's, m.")
@click.option("--origin", default=None, metavar="LAT,LON",
              help="Latitude and longitude of the local origin [default: the scene's].")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder for findings.json and view.html (a page marking unsafe legs).")
@force_option()
def check_mission(mission: Path, scene_ref: str, clearance: float, origin: str | None,
                  out: Path | None, force: bool) -> None:
    """Certify each straight leg of MISSION (.plan, .waypoints or GeoJSON) in SCENE; exit 0
    when every leg is safe, 1 when any is not, 2 for bad input."""
    from uuvkit.export.mission import check_mission as run_check
    from uuvkit.scene import resolve_scene

    latlon = parse_origin(origin)
    scene = resolve_scene(scene_ref)
    if out is not None:
        from uuvkit.io import check_output_dir

        check_output_dir(out, "check-mission", force=force)
    from uuvkit.export.mission import certified_distance

    points, legs = run_check(mission, scene, clearance=clearance, origin=latlon)
    for leg in legs:
        verdict = "safe" if leg.safe else "UNSAFE"
        where = ", ".join(f"{v:.3f}" for v in leg.where)
        note = " (leaves the scene's bounds)" if leg.outside else ""
        click.echo(f"{leg.name}: {verdict}{note}, smallest distance beyond the scene's "
                   f"clearance {leg.min_margin:.4f} m at ({where})")
    unsafe = [leg.name for leg in legs if not leg.safe]
    if out is not None:
        _write_findings(out, mission, scene, points, legs, clearance, force)
    click.echo(f"{len(legs) - len(unsafe)} of {len(legs)} legs certified safe at "
               f"{certified_distance(scene, clearance)}"
               + (f"; unsafe: {', '.join(unsafe)}" if unsafe else ""))
    raise click.exceptions.Exit(1 if unsafe else 0)


def _write_findings(out: Path, mission: Path, scene: object, points: object, legs: list,
                    clearance: float, force: bool) -> None:
    import numpy as np

    from uuvkit.io import atomic_write_json, prepare_output_dir
    from uuvkit.report.results import ResultView, view_report
    from uuvkit.scene import scene_to_mapping

    prepare_output_dir(out, "check-mission", force)
    findings = {
        "format": "uuvkit.mission-check", "version": 2, "mission": str(mission),
        "extra_clearance_m": clearance, "scene_clearance_m": scene.clearance,  # type: ignore[attr-defined]
        "certified_distance_m": scene.clearance + clearance,  # type: ignore[attr-defined]
        "safe": all(leg.safe for leg in legs),
        "scene": scene_to_mapping(scene),  # type: ignore[arg-type]
        "waypoints": np.asarray(points).tolist(), "legs": [leg.to_json() for leg in legs]}
    atomic_write_json(out / "findings.json", findings)
    view = ResultView(scene=dict(findings["scene"]), kind="mission", data=findings,
                      paths={"mission": np.asarray(points)}, sources=[str(mission)],
                      summary=[("mission", str(mission)), ("extra_clearance_m", clearance),
                               ("certified_distance_m", findings["certified_distance_m"]),
                               ("safe", bool(findings["safe"]))])
    view_report([view], title=f"uuvkit check-mission: {mission.name}").write_html(
        out / "view.html")
    click.echo(f"written: {out / 'findings.json'}, {out / 'view.html'}")
