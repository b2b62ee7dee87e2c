"""Survey missions (issue 24): the Done-when rows.

* harbour: a 150 m x 80 m area around the pilings and the hull at 2 m altitude, 70-degree
  camera: coverage >= 99 % of the surveyable area, certified, planned in <= 20 s; beside it the
  constant-depth boustrophedon with the same lines (``depth=``), same coverage definition.
* ridge-crossing at 10 m: coverage >= 99 % where the constant-depth baseline is lower.
* an exported survey flown by ``uuvkit.fly``: the flown track's coverage within 1 point of the
  plan's (the ridge, a 80 m x 50 m area: the harbour's 27 000 s of flight would dominate the
  section), and the harbour's QGC mission within the 700 items ArduSub stores.

The baseline depth is the usual safe practice: the shallowest depth that keeps the altitude A
over the highest seabed of the area (capped 0.5 m below the surface), so the baseline never
flies closer than A to the seabed.
"""

from __future__ import annotations

import time

import numpy as np

from benchmarks.harness import Row

HARBOUR_AREA = "-75,15 75,15 75,95 -75,95"
RIDGE_AREA = "-90,-50 90,-50 90,50 -90,50"
FLY_AREA = "-40,-25 40,-25 40,25 -40,25"
ORIGIN = (54.0, 10.0)  # the ridge scene has no [origin]; any tie to the Earth will do


def _baseline_depth(result, altitude: float) -> float:
    """The shallowest depth keeping ``altitude`` over the highest seabed under the lines."""
    from uuvkit.planning.survey.profile import SURFACE_MARGIN
    from uuvkit.planning.survey.seabed import terrain_height

    scene = result.path.scene
    x0, y0, x1, y1 = result.region.bounds
    gx, gy = np.meshgrid(np.linspace(x0, x1, 200), np.linspace(y0, y1, 200))
    top = float(np.max(terrain_height(scene)(gx.ravel(), gy.ravel())))
    return max(SURFACE_MARGIN, -(top + altitude))


def _pair(name: str, area: str, altitude: float) -> list[Row]:
    import uuvkit

    scene = uuvkit.scene.resolve_scene(name)
    tick = time.perf_counter()
    plan = uuvkit.survey(scene, area, altitude=altitude, fov=70.0)
    wall = time.perf_counter() - tick
    base = uuvkit.survey(scene, area, altitude=altitude, fov=70.0, angle=plan.angle_deg,
                         depth=_baseline_depth(plan, altitude))
    label = f"{name} {altitude:g} m, 70 deg"
    # units name the area: the harness folds rows of equal value and unit into one
    rows = [
        Row("survey", f"{label}: coverage, certified (terrain following vs constant depth "
                      f"{base.depth:.2f} m, same lines)", 100.0 * plan.coverage,
            f"% of {plan.surveyable_area_m2:.0f} m^2", peer="constant depth",
            peer_value=100.0 * base.coverage, target=">= 99 %, certified",
            met=plan.coverage >= 0.99 and plan.coverage > base.coverage and plan.certified,
            note=plan.message),
        Row("survey", f"{label}: planning time ({plan.lines} lines, {plan.cells} cells, "
                      f"{plan.length:.0f} m, {len(plan.angle_times_s)} angles)", wall, "s",
            target="<= 20 s", met=wall <= 20.0, higher_is_better=False),
    ]
    return rows


def _flown() -> list[Row]:
    import uuvkit
    from uuvkit.export.mission import plan_mission

    scene = uuvkit.scene.resolve_scene("ridge-crossing")
    plan = uuvkit.survey(scene, FLY_AREA, altitude=10.0, fov=70.0)
    mission = plan_mission(plan.path, "qgc-plan", origin=ORIGIN)
    flight = uuvkit.fly(mission, scene=scene)
    flown = plan.coverage_of(flight.run.states[:, :3]).coverage
    gap = abs(flown - plan.coverage) * 100.0
    return [Row("survey", f"ridge 10 m, exported and flown (it2, {mission.waypoints.count} "
                          f"waypoints): flown coverage vs the plan's {100 * plan.coverage:.2f} %",
                100.0 * flown, "% flown", target="within 1 point",
                met=gap <= 1.0 and flight.success,
                note=f"{gap:.2f} points; {flight.message}")]


def _items() -> list[Row]:
    import uuvkit
    from uuvkit.export.formats import item_count
    from uuvkit.export.mission import plan_mission

    plan = uuvkit.survey("harbour", HARBOUR_AREA, altitude=2.0, fov=70.0)
    mission = plan_mission(plan.path, "qgc-plan")
    items = item_count(mission.mission)
    return [Row("survey", f"harbour 2 m: QGC mission items ({len(mission.mission.triggers)} "
                          "camera items)", float(items), "", target="<= 700",
                met=items <= 700, higher_is_better=False)]


def run() -> list[Row]:
    """The section's rows (module docstring)."""
    return [*_pair("harbour", HARBOUR_AREA, 2.0), *_pair("ridge-crossing", RIDGE_AREA, 10.0),
            *_flown(), *_items()]
