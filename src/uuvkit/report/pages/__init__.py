"""Review pages, one per kind of result: each opens on its picture, then says in words and
units what the result is, then gives the details (``docs/report.md``).

A kind is one small module here with ``add_page(report, view)``, found through
:func:`page_modules` (result kind -> module). ``uuvkit view`` reads a result file into a
:class:`~uuvkit.report.results.ResultView` whose ``kind`` picks the module; adding a kind
(``fly``, ``survey``) is its reader's ``format`` in :data:`uuvkit.report.results.FORMATS` and
one module here.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from uuvkit.report.document import Report
    from uuvkit.report.result_view import ResultView

def page_modules() -> dict[str, Any]:
    """Result kind -> the module that draws its page (``add_page(report, view)``); the page
    modules import nothing heavy at their top, so importing them all is cheap."""
    from uuvkit.report.pages import fly, mission, plan, track

    return {"path": plan, "track": track, "mission": mission, "fly": fly}


def page_module(kind: str) -> Any:
    """The module drawing pages of ``kind`` (the generic one for a kind without its own)."""
    from uuvkit.report.pages import common

    return page_modules().get(kind, common)


def build_review(views: list[ResultView], title: str | None = None) -> Report:
    """A review :class:`~uuvkit.report.document.Report` of one or more results: per scene the
    pictures first (the first sized to the window), the summary in words, the details."""
    from uuvkit.report.document import Report

    names = ", ".join(v.name for v in views)
    report = Report(title or f"uuvkit view: {names}", layout="review",
                    introduction="Read from " + ", ".join(s for v in views for s in v.sources))
    for view in views:
        page_module(view.kind).add_page(report, view)
    return report
