"""What every review page has: the 3-D view sized to the window, the 2-D chart, the details
table with units. A kind's page module calls these and adds its own summary and plots."""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

from uuvkit.report.numbers import format_number, unit_of

if TYPE_CHECKING:
    from uuvkit.report.document import Report
    from uuvkit.report.result_view import ResultView

def add_scene_views(report: Report, view: ResultView, *,
                    values: dict[str, tuple[str, Any]] | None = None) -> None:
    """The 3-D view (sized to the window) and the top-down chart of a result's scene."""
    from uuvkit.report.chart import chart_figure
    from uuvkit.report.view3d import scene_figure

    figure = scene_figure(view.scene, view.paths, view.trajectories, view.points,
                          title=f"{view.name}: 3-D view", highlights=view.highlights)
    report.add_view(figure, f"{view.name}: 3-D view", fill=True,
                    caption=str(view.scene.get("description", "")))
    lines = {**view.paths, **view.trajectories}
    report.add_view(chart_figure(view.scene, lines, values=values, highlights=view.highlights),
                    f"{view.name}: chart")


def add_details(report: Report, view: ResultView, name: str | None = None) -> None:
    """The result's scalar fields, with their units, as the page's details table."""
    rows = [{"field": k, "value": v, "unit": unit_of(k)} for k, v in view.summary]
    if rows:
        title = name or "Details"
        if any(t.name == title for t in report.tables):
            title = f"{title} ({len(report.tables) + 1})"
        report.add_table(title, rows, caption="From " + ", ".join(view.sources) + ".")


def scalar(data: dict[str, Any], key: str) -> float | None:
    """``data[key]`` as a float, None when absent or not a number."""
    value = data.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value)


#: Fields of flight.json and findings.json version 2 -> their version-1 names (the three
#: clearances were named apart in version 2; a page still reads the older files).
VERSION_1_NAMES = {"extra_clearance_m": "clearance_m",
                   "measured_min_margin_m": "min_clearance_m",
                   "proven_min_margin_m": "clearance_bound_m"}


def field_of(data: dict[str, Any], key: str) -> Any:
    """``data[key]``, or the field's version-1 name (:data:`VERSION_1_NAMES`) in an older
    file; None when neither is there."""
    if key in data:
        return data[key]
    return data.get(VERSION_1_NAMES.get(key, key))


def scalar_of(data: dict[str, Any], key: str) -> float | None:
    """:func:`scalar` of :func:`field_of`: a version-2 field or its version-1 name."""
    return scalar({key: field_of(data, key)}, key)


def where_text(point: Any) -> str:
    """A position ``(x, y, z)`` in m as text, rounded as lengths are (to the centimetre)."""
    return ", ".join(format_number(float(v), "m") for v in point)


def slug_name(text: str) -> str:
    """A short, safe label."""
    return re.sub(r"\s+", " ", text).strip()


def add_page(report: Report, view: ResultView) -> None:
    """The generic page: scene views and details (for a kind without its own module)."""
    add_scene_views(report, view)
    add_details(report, view)

