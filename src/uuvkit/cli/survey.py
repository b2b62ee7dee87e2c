"""``uuvkit survey``: certified terrain-following coverage of an area (issue 24)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from uuvkit.cli.options import force_option, out_option, seed_option


@click.command("survey")
@click.argument("scene_ref", metavar="SCENE")
@click.option("--area", required=True,
              help='GeoJSON file (Polygon/MultiPolygon, lon/lat) or local vertices '
                   '"x,y x,y ..." (m).')
@click.option("--altitude", type=float, required=True, help="A, m above the seabed.")
@click.option("--fov", type=float, required=True,
              help="Full across-track angle of the camera or swath, degrees.")
@click.option("--overlap", type=float, default=0.2, show_default=True,
              help="Side overlap of neighbouring swaths.")
@click.option("--altitude-tolerance", type=float, default=None,
              help="T, m: altitudes in [A - T, A + T] count [default: A / 4].")
@click.option("--depth", type=float, default=None,
              help="Fly at this constant depth, m (the baseline) instead of following the "
                   "seabed.")
@click.option("--speed", type=float, default=None,
              help="Speed through the water, m/s [default: the vehicle's cruise speed].")
@click.option("--vehicle", "vehicle_ref", default="mUUV-WJ-1", show_default=True,
              help="Preset name or vehicle TOML (its heave authority limits the climb).")
@click.option("--clearance", type=float, default=0.0, show_default=True,
              help="Margin around every obstacle and the seabed, m, on top of the scene's.")
@click.option("--angle", type=float, default=None,
              help="Sweep angle, degrees from east [default: the fastest measured].")
@click.option("--origin", default=None, metavar="LAT,LON",
              help="Local origin for a lon/lat area [default: the scene's [origin]].")
@seed_option()
@out_option("results/survey")
@force_option()
def survey(scene_ref: str, area: str, altitude: float, fov: float, overlap: float,
           altitude_tolerance: float | None, depth: float | None, speed: float | None,
           vehicle_ref: str, clearance: float, angle: float | None, origin: str | None,
           seed: int, out: Path, force: bool) -> None:
    """Plan a certified lawnmower survey of AREA in SCENE; write path.json (mode survey),
    survey.json and coverage.png into --out."""
    from uuvkit.cli.export import parse_origin
    from uuvkit.errors import UuvkitError
    from uuvkit.io import atomic_write_json, check_output_dir, prepare_output_dir
    from uuvkit.planning.survey import survey as plan_survey
    from uuvkit.report.survey import coverage_figure

    latlon = parse_origin(origin)
    check_output_dir(out, "survey", force=force)
    try:
        result = plan_survey(scene_ref, area, altitude=altitude, fov=fov, overlap=overlap,
                             altitude_tolerance=altitude_tolerance, depth=depth, speed=speed,
                             vehicle=vehicle_ref, clearance=clearance, seed=seed, angle=angle,
                             origin=latlon)
    except UuvkitError as exc:
        if exc.field == "area" and exc.source is None:
            exc.field = "--area"
            exc.args = (exc.message,)
        raise
    prepare_output_dir(out, "survey", force)
    atomic_write_json(out / "path.json", result.path.to_json())
    atomic_write_json(out / "survey.json", result.to_json())
    figure = coverage_figure(result, out / "coverage.png")
    click.echo(_summary(result))
    click.echo(f"written: {out / 'path.json'}, {out / 'survey.json'}, {figure}")


def _summary(result: Any) -> str:
    from uuvkit.cli.plan import certification_line

    band = f"{result.altitude:g} +- {result.altitude_tolerance:g} m"
    how = f"constant depth {result.depth:g} m" if result.depth is not None else \
        f"terrain following at {result.altitude:g} m"
    return (f"survey ({how}): coverage {result.coverage:.2%} of {result.surveyable_area_m2:.1f} "
            f"m^2 surveyable (altitude band {band}, fov {result.fov_deg:g} deg); "
            f"{result.lines} lines {result.spacing_m:.3f} m apart at {result.angle_deg:g} deg "
            f"in {result.cells} cells; length {result.length:.1f} m, travel time "
            f"{result.travel_time_s:.1f} s at {result.speed_m_s:g} m/s; "
            f"{len(result.gaps)} gap(s); "
            f"{certification_line(result.certification, 'every obstacle and the seabed')}; "
            f"{result.wall_time_s:.1f} s")
