"""The page of a flown mission (``flight.json`` of ``uuvkit fly``): the verdict first, the
flown track beside the waypoints in the scene, the legs (index, length, commanded and flown
ground speed, held) and the track's smallest clearance, marked where it happened."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from uuvkit.report.numbers import quantity
from uuvkit.report.pages.common import add_details, add_scene_views, scalar

if TYPE_CHECKING:
    from uuvkit.report.document import Report
    from uuvkit.report.result_view import ResultView


def verdict(data: dict[str, Any]) -> tuple[str, str]:
    """``(state, sentence)`` from the flight's success and message."""
    ok = bool(data.get("success"))
    return ("safe" if ok else "unsafe",
            ("SUCCESS: " if ok else "FAILED: ") + str(data.get("message", "")))


def leg_rows(data: dict[str, Any]) -> list[dict[str, Any]]:
    """One row per leg: index, length (m), commanded and flown ground speed (m/s), held."""
    return [{"leg": leg.get("leg"), "length_m": leg.get("length_m"),
             "commanded_ground_speed_m_s": leg.get("commanded_ground_speed_m_s"),
             "flown_ground_speed_m_s": leg.get("flown_ground_speed_m_s"),
             "held": leg.get("held")} for leg in data.get("legs") or []]


def closest_point(view: ResultView) -> Any:
    """Where the flown track came closest to the solids (None without a scene field)."""
    track = view.trajectories.get("flown track")
    if track is None:
        return None
    from uuvkit.scene import scene_from_mapping

    field = scene_from_mapping(view.scene).field()
    distance = np.asarray(field(track), dtype=float)
    return track[int(np.argmin(distance))][None]


def add_page(report: Report, view: ResultView) -> None:
    """Verdict banner, scene views with the closest approach, summary, legs, details."""
    data = view.data
    report.banner = verdict(data)
    arrival, planned = scalar(data, "arrival_time_s"), scalar(data, "planned_time_s")
    line = (f"Arrived after {quantity(arrival, 's')}" if arrival is not None
            else "Did not arrive")
    if planned is not None:
        line += f" (planned {quantity(planned, 's')})"
    report.summary.append(line + ".")
    rms, worst = scalar(data, "cross_track_rms_m"), scalar(data, "cross_track_max_m")
    if rms is not None and worst is not None:
        report.summary.append(f"Cross-track error RMS {quantity(rms, 'm')}, largest "
                              f"{quantity(worst, 'm')}.")
    closest = scalar(data, "min_clearance_m")
    if closest is not None:
        report.summary.append(f"Smallest clearance of the flown track {quantity(closest, 'm')} "
                              "beyond the required clearance (negative: inside).")
    where = closest_point(view)
    if where is not None:
        view.highlights["closest approach of the track"] = where
    add_scene_views(report, view)
    report.add_table("Legs", leg_rows(data))
    add_details(report, view)
