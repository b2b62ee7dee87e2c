"""The page of a mission check (``findings.json`` of ``uuvkit check-mission``): the verdict
first, the mission in its scene with every leg's closest approach marked at the scene's scale,
and a table of legs (index, length, smallest clearance, where, safe)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from uuvkit.report.numbers import quantity
from uuvkit.report.pages.common import (
    add_details,
    add_scene_views,
    field_of,
    scalar_of,
    where_text,
)

if TYPE_CHECKING:
    from uuvkit.report.document import Report
    from uuvkit.report.result_view import ResultView


def verdict(legs: list[dict[str, Any]], clearance: float) -> tuple[str, str]:
    """``(state, sentence)``: safe when every leg is proven to keep the clearance."""
    unsafe = [leg["leg"] for leg in legs if not leg.get("safe")]
    if not unsafe:
        return "safe", (f"SAFE: all {len(legs)} legs are certified to keep "
                        f"{quantity(clearance, 'm')} from every obstacle, the seabed and the "
                        "bounds.")
    return "unsafe", (f"UNSAFE: {len(unsafe)} of {len(legs)} legs cannot be certified at "
                      f"{quantity(clearance, 'm')} clearance (leg {', '.join(map(str, unsafe))}).")


def leg_rows(legs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per leg: index, length (m), smallest clearance (m), where (x, y, z m), safe."""
    rows = []
    for leg in legs:
        a, b = np.asarray(leg["from"], dtype=float), np.asarray(leg["to"], dtype=float)
        where = where_text(leg["where"])
        rows.append({"leg": leg["leg"], "length_m": float(np.linalg.norm(b - a)),
                     "smallest_clearance_m": field_of(leg, "measured_min_margin_m"),
                     "where (x, y, z m)": where,
                     "safe": bool(leg["safe"])})
    return rows


def add_page(report: Report, view: ResultView) -> None:
    """Verdict banner, scene views with the closest approaches, legs table, details."""
    data = view.data
    legs = list(data.get("legs") or [])
    clearance = scalar_of(data, "extra_clearance_m") or 0.0
    report.banner = verdict(legs, clearance)
    for leg in legs:
        if not leg.get("safe"):
            view.paths[f"UNSAFE leg {leg['leg']}"] = np.vstack([leg["from"], leg["to"]])
    if legs:
        closest = min(legs, key=lambda leg: field_of(leg, "measured_min_margin_m"))
        nearest = field_of(closest, "measured_min_margin_m")
        report.summary.append(
            f"{len(legs)} legs, {quantity(sum(r['length_m'] for r in leg_rows(legs)), 'm')} in "
            f"all; the closest approach is {quantity(nearest, 'm')} on leg "
            f"{closest['leg']}, at ({where_text(closest['where'])}) m.")
        view.highlights["closest approach of each leg"] = np.array([leg["where"]
                                                                    for leg in legs])
    add_scene_views(report, view)
    report.add_table("Legs", leg_rows(legs), caption=(
        "Smallest clearance: the least distance to the obstacles, seabed and bounds sampled "
        "every 1 cm along the leg; safe: proven (certified) to keep the clearance."))
    report.lead_tables.append("Legs")
    add_details(report, view)
