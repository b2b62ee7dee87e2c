"""Survey missions (issue 24): certified terrain-following coverage of an area of seabed.

``uuvkit.survey(scene, area, altitude=, fov=, ...)`` -> :class:`SurveyResult`; the definition
of the coverage measured and the choices made are in docs/survey.md.
"""

from __future__ import annotations

from uuvkit._lazy import lazy_exports

#: Public name -> module that defines it (loaded on first access).
_EXPORTS = {
    "survey": "uuvkit.planning.survey.plan",
    "SurveyResult": "uuvkit.planning.survey.result",
    "CoverageMap": "uuvkit.planning.survey.coverage",
    "coverage_map": "uuvkit.planning.survey.coverage",
    "Gap": "uuvkit.planning.survey.profile",
    "read_area": "uuvkit.planning.survey.area",
    "line_spacing": "uuvkit.planning.survey.lines",
    "swath_width": "uuvkit.planning.survey.lines",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports("uuvkit.planning.survey", _EXPORTS, globals())
