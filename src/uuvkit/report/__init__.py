"""Reports and interactive 3-D views.

- :class:`Report` (:mod:`uuvkit.report.document`, its content in :mod:`uuvkit.report.content`):
  tables (ours beside the paper's), claims with verdicts, choices, figures, 3-D views and
  provenance, written as one self-contained HTML page (:mod:`uuvkit.report.html`) and as Markdown
  (:mod:`uuvkit.report.markdown`).
- :func:`scene_figure` (:mod:`uuvkit.report.view3d`): a plotly figure of a scene mapping with
  paths and trajectories.
- :func:`read_results` / :func:`view_report` (:mod:`uuvkit.report.results`): what
  ``uuvkit view`` draws from ``path.json`` / ``track.json`` / result folders.

Importing this package is cheap: its names, plotly and matplotlib load when used.
"""

from __future__ import annotations

from uuvkit._lazy import lazy_exports

#: Public name -> module that defines it (loaded on first access, so that a command drawing
#: one figure does not import the report, table and 3-D view modules).
_EXPORTS = {
    "Choice": "uuvkit.report.content",
    "Claim": "uuvkit.report.content",
    "Figure": "uuvkit.report.content",
    "Provenance": "uuvkit.report.content",
    "Report": "uuvkit.report.document",
    "Verdict": "uuvkit.report.content",
    "View": "uuvkit.report.content",
    "environment_info": "uuvkit.report.environment",
    "ResultView": "uuvkit.report.results",
    "read_result": "uuvkit.report.results",
    "read_results": "uuvkit.report.results",
    "view_report": "uuvkit.report.results",
    "Table": "uuvkit.report.tables",
    "compare_with_paper": "uuvkit.report.tables",
    "scene_figure": "uuvkit.report.view3d",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports("uuvkit.report", _EXPORTS, globals())
