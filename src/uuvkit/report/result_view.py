"""What one review page shows of a result: :class:`ResultView` (its own module so that the
readers, :mod:`uuvkit.report.results`, and the page modules, :mod:`uuvkit.report.pages`, both
use it without importing each other)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from uuvkit.arrays import FloatArray
from uuvkit.report.tables import Cell


@dataclass
class ResultView:
    """What one view shows: a scene and the paths, trajectories and points drawn in it.

    Attributes
    ----------
    scene
        Scene mapping (file schema).
    paths, trajectories, points
        Polylines / point sets by name, each (n, 3), m.
    summary
        ``(field, value)`` pairs of the scalar fields of the results, for a table.
    sources
        The result files read.
    """

    scene: dict[str, Any]
    paths: dict[str, FloatArray] = field(default_factory=dict)
    trajectories: dict[str, FloatArray] = field(default_factory=dict)
    points: dict[str, FloatArray] = field(default_factory=dict)
    summary: list[tuple[str, Cell]] = field(default_factory=list)
    sources: list[str] = field(default_factory=list)
    #: ``"path"``, ``"track"`` or ``"mission"``: which page module draws it
    #: (:data:`uuvkit.report.pages.PAGE_MODULES`)
    kind: str = "path"
    #: The result document as read (for the page's summary in words).
    data: dict[str, Any] = field(default_factory=dict)
    #: Controller -> time series (``track.json`` ``series``, or from the trajectory CSVs).
    series: dict[str, dict[str, Any]] = field(default_factory=dict)
    #: ``(lower, upper)`` per thruster, N, or None.
    thrust_limits: tuple[list[float], list[float]] | None = None
    #: Named points drawn large at the scene's scale (closest approaches), (n, 3) m.
    highlights: dict[str, FloatArray] = field(default_factory=dict)

    @property
    def name(self) -> str:
        """The scene's name."""
        name = self.scene.get("name")
        return name if isinstance(name, str) and name else "scene"
