"""The page of a flown mission (``flight.json`` of ``uuvkit fly``): the verdict first, the
flown track beside the waypoints in the scene with each leg's closest approach marked, and a
table of legs (index, length, smallest clearance, where, safe, commanded and flown ground
speed, held)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from uuvkit.report.numbers import quantity
from uuvkit.report.pages.common import (
    add_details,
    add_scene_views,
    scalar,
    scalar_of,
    where_text,
)

if TYPE_CHECKING:
    from uuvkit.report.document import Report
    from uuvkit.report.result_view import ResultView


def verdict(data: dict[str, Any], scene_clearance: float,
            rows: list[dict[str, Any]]) -> tuple[str, str]:
    """``(state, sentence)``: arrived, and whether the flown track kept the required
    clearance (the scene's plus the flight's), with the margin and the legs that did not."""
    ok = bool(data.get("success"))
    arrival, planned = scalar(data, "arrival_time_s"), scalar(data, "planned_time_s")
    text = "SUCCESS: " if ok else "FAILED: "
    if data.get("arrived") and arrival is not None:
        text += f"arrived after {quantity(arrival, 's')}" + (
            f" (planned {quantity(planned, 's')})" if planned is not None else "")
    else:
        text += "did not arrive"
    required = scene_clearance + (scalar_of(data, "extra_clearance_m") or 0.0)
    bound = scalar_of(data, "proven_min_margin_m")
    smallest = scalar_of(data, "measured_min_margin_m")
    margin = bound if bound is not None else smallest
    if margin is None:
        return ("safe" if ok else "unsafe"), text + "."
    kind = str(data.get("clearance_kind") or "sampled")
    kept = margin >= 0.0
    text += (f"; the flown track {'keeps' if kept else 'does NOT keep'} "
             f"{quantity(required, 'm')} from every solid ({kind} margin "
             f"{quantity(margin, 'm')})")
    unsafe = [str(r["leg"]) for r in rows if r.get("safe") is False]
    if unsafe:
        text += f", not on leg {', '.join(unsafe)}"
    return ("safe" if ok else "unsafe"), text + "."


def track_clearance(view: ResultView) -> Any:
    """The flown track's distance beyond the required clearance at each sample (m; the
    scene's clearance plus the flight's ``extra_clearance_m``, as ``uuvkit fly`` measures it), or
    None without a track."""
    track = view.trajectories.get("flown track")
    if track is None:
        return None
    from uuvkit.scene import scene_from_mapping

    scene = scene_from_mapping(view.scene)
    extra = scalar_of(view.data, "extra_clearance_m") or 0.0
    field = scene.field(clearance=extra)  # 0: the scene's own field
    return np.asarray(field(track), dtype=float)


def leg_indices(data: dict[str, Any], samples: int) -> Any:
    """``(samples,)`` the leg of each recorded track sample (``track.leg``), or None when the
    file has none or they do not match the track (an older or edited file: the legs table
    then shows no clearances rather than wrong ones)."""
    track = data.get("track")
    legs = track.get("leg") if isinstance(track, dict) else None
    if not isinstance(legs, list) or len(legs) != samples or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in legs):
        return None
    return np.asarray(legs, dtype=float)


def closest_samples(distance: Any, legs_of: Any) -> dict[float, int]:
    """Leg -> the index of the track sample where the track came closest on that leg (the
    legs it flew; none without leg indices)."""
    if distance is None or legs_of is None:
        return {}
    return {float(leg): int(on[np.argmin(distance[on])]) for leg in np.unique(legs_of)
            if (on := np.flatnonzero(legs_of == leg)).size}


def leg_rows(data: dict[str, Any], track: Any, distance: Any,
             closest: dict[float, int]) -> list[dict[str, Any]]:
    """One row per leg: index, length (m), the flown track's smallest clearance on it (m,
    beyond the required one; ``closest`` from :func:`closest_samples`), where, safe (clearance
    kept), commanded and flown ground speed (m/s), held."""
    rows = []
    for leg in data.get("legs") or []:
        if not isinstance(leg, dict):
            continue
        row: dict[str, Any] = {"leg": leg.get("leg"), "length_m": leg.get("length_m")}
        index = leg.get("leg")  # an edited file's may be anything: only a number names a leg
        k = (closest.get(float(index))
             if isinstance(index, int | float) and not isinstance(index, bool) else None)
        if k is not None:
            row |= {"smallest_clearance_m": float(distance[k]),
                    "where (x, y, z m)": where_text(track[k]),
                    "safe": bool(distance[k] >= 0.0)}
        else:
            row |= {"smallest_clearance_m": None, "where (x, y, z m)": None, "safe": None}
        rows.append(row | {"commanded_ground_speed_m_s": leg.get("commanded_ground_speed_m_s"),
                           "flown_ground_speed_m_s": leg.get("flown_ground_speed_m_s"),
                           "held": leg.get("held")})
    return rows


def add_page(report: Report, view: ResultView) -> None:
    """Verdict banner, scene view with each leg's closest approach, summary, legs table,
    chart, details."""
    data = view.data
    track, distance = view.trajectories.get("flown track"), track_clearance(view)
    closest_on = closest_samples(distance, None if distance is None
                                 else leg_indices(data, len(distance)))
    rows = leg_rows(data, track, distance, closest_on)
    report.banner = verdict(data, float(view.scene.get("clearance") or 0.0), rows)
    rms, worst = scalar(data, "cross_track_rms_m"), scalar(data, "cross_track_max_m")
    if rms is not None and worst is not None:
        report.summary.append(f"Cross-track error RMS {quantity(rms, 'm')}, largest "
                              f"{quantity(worst, 'm')}.")
    closest = scalar_of(data, "measured_min_margin_m")
    if closest is not None:
        report.summary.append(f"Smallest clearance of the flown track {quantity(closest, 'm')} "
                              "beyond the required clearance (negative: inside).")
    if closest_on:  # where the track came closest on each leg it flew
        view.highlights["closest approach on each leg"] = np.asarray(
            track)[list(closest_on.values())].reshape(-1, 3)
    add_scene_views(report, view)
    report.add_table("Legs", rows, caption=(
        "Smallest clearance: the flown track's least distance beyond the required clearance "
        "on the leg, at the samples flight.json records (negative: inside it); safe: the "
        "clearance was kept; held: the commanded ground speed was."))
    report.lead_tables.append("Legs")
    add_details(report, view)
