"""A planned path (the fields of ``path.json``) and the whole-curve check every plan gets.

:class:`PlanResult` is what :func:`uuvkit.plan` returns in either mode, with its own
``to_json``/``from_json``; :func:`check_path` samples a curve densely and certifies it against the
scene's :class:`~uuvkit.scene.field.DistanceField` (a path checked at 100 samples can cut an
obstacle between them).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uuvkit.arrays import FloatArray
from uuvkit.planning.records import Certification, Mode, PlannedVehicle, RobustReport, Travel
from uuvkit.planning.spline import DENSE_SPACING, SplinePath
from uuvkit.planning.survey.records import SurveyReport
from uuvkit.scene import Scene, scene_to_mapping

#: Most dense samples written with a path: a path longer than 5 km is sampled coarser. Its
#: path.json is then at most about 27 MB (106 bytes a sample at worst, indented), which every
#: command reads back (``uuvkit.io.MAX_RESULT_BYTES``), and planning stays under 500 MB (a
#: million samples took 950 MB and 20 s of writing).
MAX_DENSE_SAMPLES = 250_000
#: Bytes a dense sample takes in path.json at worst: three 24-character floats on lines of
#: their own, indented by 6, and the brackets (``[\n``, ``],\n``, indented by 4).
SAMPLE_JSON_BYTES = 3 * (6 + 24 + 2) + (4 + 2) + (4 + 3)
#: The ``path.json`` layout written (1: figures at the top level and an untyped ``extra``).
PATH_VERSION = 2
__all__ = ["DENSE_SPACING", "MAX_DENSE_SAMPLES", "PATH_VERSION", "CheckedPath", "PlanResult",
           "check_path"]


@dataclass(frozen=True, kw_only=True, repr=False)
class PlanResult:
    """A planned path and how it was found (``path.json``: :meth:`to_json`, :meth:`from_json`).

    Attributes
    ----------
    scene
        The scene planned in (the live :class:`uuvkit.scene.Scene`; its mapping is written).
    algorithm, seed, mode
        How it was planned (``mode`` a :class:`~uuvkit.planning.records.Mode`).
    objective
        What the path minimises: ``"length"`` or ``"time"`` (issue 16).
    iterations, nfev
        Iterations run and objective evaluations used.
    cost
        Best cost of the objective (paper mode: eq. 67; the time objective: the travel time, s).
    length
        Arc length of the curve, m (from the dense samples).
    certification
        What the whole-curve check proved (:class:`~uuvkit.planning.records.Certification`:
        the scene's clearance, the extra clearance, the proven and the measured margin).
    control_points
        (n, 3) optimised control points, m.
    knots
        (n + 2, 3) start, control points, goal: the points the spline passes through.
    samples
        (m, 3) dense path, spacing at most ``DENSE_SPACING``.
    history
        Best cost after each iteration.
    wall_time_s
        Planning time, s.
    status, message
        The optimiser's (:class:`uuvkit.optimize.OptimizeResult`), the message extended with
        what the planner found (no current, a path not proven clear).
    empires_history
        ICA: number of empires after each decade (the optimiser's), else None.
    travel
        With a speed through the water: the travel figures
        (:class:`~uuvkit.planning.records.Travel`), else None.
    vehicle
        Whose plan it is and the speed through the water it is for
        (:class:`~uuvkit.planning.records.PlannedVehicle`; None only in files that predate it).
    robust
        Robust mode's report (:class:`~uuvkit.planning.records.RobustReport`), else None.
    survey
        A survey's lines and figures (:class:`~uuvkit.planning.survey.records.SurveyReport`),
        else None.

    ``fun``, ``nit`` and ``x`` are the optimiser result's names for ``cost``, ``iterations``
    and the flattened ``control_points``; ``collision_free`` is ``certification.certified``.
    """

    scene: Scene
    algorithm: str
    seed: int
    mode: Mode
    iterations: int
    nfev: int
    cost: float
    length: float
    certification: Certification
    control_points: FloatArray
    knots: FloatArray
    samples: FloatArray
    history: FloatArray
    wall_time_s: float
    status: int = 0
    message: str = ""
    empires_history: NDArray[np.int64] | None = None
    objective: str = "length"
    travel: Travel | None = None
    vehicle: PlannedVehicle | None = None
    robust: RobustReport | None = None
    survey: SurveyReport | None = None

    def __repr__(self) -> str:
        verdict = "certified" if self.collision_free else "NOT certified"
        return (f"PlanResult(scene={self.scene.name!r}, mode={str(self.mode)!r}, "
                f"algorithm={self.algorithm!r}, objective={self.objective!r}, "
                f"cost={self.cost:.6g}, length={self.length:.4f} m, {verdict}, "
                f"success={self.success})")

    @property
    def fun(self) -> float:
        """``cost``, under :class:`uuvkit.optimize.OptimizeResult`'s name."""
        return self.cost

    @property
    def nit(self) -> int:
        """``iterations``, under :class:`uuvkit.optimize.OptimizeResult`'s name."""
        return self.iterations

    @property
    def x(self) -> FloatArray:
        """The control points flattened point-major, ``(3 n,)`` (the optimiser's ``x``)."""
        return np.asarray(self.control_points, dtype=np.float64).reshape(-1)

    @property
    def collision_free(self) -> bool:
        """True when the whole curve is proven clear (``certification.certified``)."""
        return self.certification.certified

    @property
    def success(self) -> bool:
        """True when the path is proven collision-free and no callback stopped the optimiser
        (``message`` says which failed)."""
        from uuvkit.optimize import STATUS_CALLBACK

        return self.collision_free and self.status != STATUS_CALLBACK

    @property
    def speed_through_water_m_s(self) -> float | None:
        """V of the travel figures, m/s (None: planned without a speed)."""
        return None if self.travel is None else self.travel.speed_through_water_m_s

    @property
    def travel_time_s(self) -> float | None:
        """The path's travel time at V in the scene's current, s (None: no speed, or the
        current beats the vehicle somewhere on the path)."""
        return None if self.travel is None else self.travel.travel_time_s

    @property
    def energy_J(self) -> float | None:  # noqa: N802 - the unit's symbol
        """Drag energy of that travel, J (None: no speed, or infeasible)."""
        return None if self.travel is None else self.travel.energy_J

    @property
    def shortest_path_travel_time_s(self) -> float | None:
        """Travel time of the shortest path in the same field, s (None: not planned)."""
        return None if self.travel is None else self.travel.shortest_path_travel_time_s

    def to_json(self) -> dict[str, Any]:
        """The ``path.json`` document (version 2, docs/robust.md: every key typed)."""
        from uuvkit.planning.records import record_to_json

        def optional(record: Any) -> dict[str, Any] | None:
            return None if record is None else record_to_json(record)

        return {
            "format": "uuvkit.path",
            "version": PATH_VERSION,
            "scene": scene_to_mapping(self.scene),
            "algorithm": self.algorithm,
            "mode": str(self.mode),
            "objective": self.objective,
            "seed": self.seed,
            "iterations": self.iterations,
            "nfev": self.nfev,
            "status": self.status,
            "message": self.message,
            "cost": self.cost,
            "length": self.length,
            "certification": self.certification.to_json(),
            "control_points": self.control_points.tolist(),
            "knots": self.knots.tolist(),
            "samples": self.samples.tolist(),
            "history": self.history.tolist(),
            "empires_history": (None if self.empires_history is None
                                else np.asarray(self.empires_history).tolist()),
            "wall_time_s": self.wall_time_s,
            "travel": optional(self.travel),
            "vehicle": optional(self.vehicle),
            "robust": optional(self.robust),
            "survey": optional(self.survey),
        }

    @classmethod
    def from_json(cls, data: Any, *, source: str | None = None) -> PlanResult:
        """Read a ``path.json`` document back (inverse of :meth:`to_json`).

        Version 2 (this one) refuses a key of no field; version 1 (before the typed records:
        figures at the top level) is read into the records and its other keys are ignored.
        Only ``format``, ``scene`` and ``knots`` are required, so a trimmed or hand-written
        path can be tracked: missing figures read as NaN (``cost``, ``length``, the measured
        margin, ``wall_time_s``), 0 (``seed``, ``iterations``, ``nfev``), not certified,
        ``knots[1:-1]`` (``control_points``) and empty arrays (``samples``, ``history``).

        Raises
        ------
        InvalidInputError
            Naming ``source`` (the file, if given) and the field: not a ``uuvkit.path``
            document, a missing or invalid scene (``scene.<field>``), malformed knots, a
            mistyped or unknown field.
        """
        from uuvkit.planning.path_json import read_plan

        return read_plan(cls, data, source)

    def path(self) -> SplinePath:
        """The curve as a :class:`uuvkit.planning.spline.SplinePath` (made once: a survey
        path's 10^5 knots take a banded solve and a table of arc lengths)."""
        return self._path

    @cached_property
    def _path(self) -> SplinePath:
        return SplinePath(self.knots)


@dataclass(frozen=True, kw_only=True)
class CheckedPath:
    """A curve checked over its whole length (:func:`check_path`).

    ``samples`` ``(m, 3)`` m (spacing at most ``DENSE_SPACING``), ``length`` m, and the
    ``certification`` (its ``extra_clearance_m`` the margin that was checked).
    """

    samples: FloatArray
    length: float
    certification: Certification

    @property
    def collision_free(self) -> bool:
        """True when the whole curve is proven clear."""
        return self.certification.certified


def check_path(scene: Scene, knots: FloatArray, *, margin: float = 0.0) -> CheckedPath:
    """Dense samples, length, the smallest margin and a certified collision check of a curve.

    The margin is the scene's :meth:`~uuvkit.scene.Scene.field` (obstacles grown by the scene's
    clearance, and the bounds); the curve is certified to keep ``margin`` (m) beyond it.
    """
    from uuvkit.planning.certify import certify_curve

    path = SplinePath(knots)
    samples = path.resample(max(DENSE_SPACING, float(path.length) / MAX_DENSE_SAMPLES))
    field_ = scene.field()
    distances = field_(samples)
    certificate = certify_curve(path, field_, margin=margin)
    return CheckedPath(samples=samples, length=float(path.length), certification=Certification(
        certified=bool(certificate.clear), scene_clearance_m=float(scene.clearance),
        extra_clearance_m=float(margin),
        proven_min_margin_m=float(certificate.lower_bound) if certificate.clear else None,
        measured_min_margin_m=float(min(np.min(distances), certificate.min_sampled))))
