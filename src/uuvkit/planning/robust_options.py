"""Robust mode's settings (:class:`RobustOptions`), its candidates and the smoothness report.

The steps that use them are in :mod:`uuvkit.planning.pipeline`; :mod:`uuvkit.planning.robust`
is the mode's front (``plan_robust`` and these names).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError
from uuvkit.planning.records import Smoothness
from uuvkit.planning.seeding import RoadmapOptions
from uuvkit.planning.time_search import TimeSearchOptions

#: Cruise speed V_d of the paper (section 5), m/s: the turn rate reported is V_d x curvature.
CRUISE_SPEED = 0.2
#: Chords on which each candidate's travel time is measured.
TIMING_SAMPLES = 4000
#: Curve parameters per knot interval at which the curvature is evaluated for the report.
CURVATURE_SAMPLES_PER_KNOT = 400


@dataclass(frozen=True, kw_only=True)
class RobustOptions:
    """Settings of robust mode (every value is uuvkit's choice; the paper has no such mode).

    Attributes
    ----------
    internal_margin
        Extra clearance (m) the polish keeps above the requested one, so that its optimum, which
        touches the constraints, certifies. 1 cm costs about 0.01-0.02 m of length in env 2-3.
    bending
        Weight (m) of the elastic energy ``int kappa^2 ds`` the polish adds to the length. The
        shortest spline imitates the corners of the shortest polyline with near-cusps (measured
        in env 3 with 7 control points: curvature up to 10^5 1/m); 0.01 m keeps the curvature
        near 1/m there for a few millimetres of length.
    uniformity
        Weight of the parameter-speed uniformity term of the polish (see
        :func:`uuvkit.planning.polish.polish`): without it a 5-point spline can start at almost
        zero speed, with a curvature of 10^4 1/m over the first millimetre (measured on a
        tilted holed disk). 0.003 costs under 1 mm of length on the presets.
    trust_radius
        Control points move at most this far per axis in a polish, m (None: anywhere in the box).
    max_curvature
        Optional hard curvature limit of the polish, 1/m (None: none; 1.0 means a turn radius
        of at least 1 m, 0.2 rad/s at V_d). A candidate that cannot certify with it is polished
        once more without it.
    global_evaluations
        Evaluation budget of the global optimiser when the caller gives none (``max_evaluations``
        of :func:`uuvkit.plan`): enough for a rough curve, small next to the 1 s target.
    extra_control_points
        Also try ``control_points + k`` for each k here (the issue: "try 5, then 7").
    constraint_samples_per_knot
        Clearance constraints per knot interval in the polish.
    polish_iterations
        SLSQP iterations per polish round.
    tighten
        Times a candidate that fails the certificate is polished again, margin doubled.
    roadmap
        Resolution of the topology roadmap.
    time_search
        The time objective's lattice search for the fastest corridors
        (:mod:`uuvkit.planning.time_search`).
    """

    internal_margin: float = 0.01
    bending: float = 0.01
    uniformity: float = 0.003
    trust_radius: float | None = 2.0
    max_curvature: float | None = None
    global_evaluations: int = 3000
    extra_control_points: tuple[int, ...] = (2,)
    constraint_samples_per_knot: int = 40
    polish_iterations: int = 40
    tighten: int = 3
    roadmap: RoadmapOptions = field(default_factory=RoadmapOptions)
    time_search: TimeSearchOptions = field(default_factory=TimeSearchOptions)

    def __post_init__(self) -> None:
        margin = self.internal_margin
        if not (isinstance(margin, int | float) and math.isfinite(margin) and margin > 0):
            raise ParameterError(f"must be a finite number > 0, got {margin!r}",
                                 field="internal_margin")
        for name in ("bending", "uniformity"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ParameterError(f"must be a finite number >= 0, got {value!r}", field=name)
        trust = self.trust_radius
        if trust is not None and not (isinstance(trust, int | float) and math.isfinite(trust)
                                      and trust > 0):
            raise ParameterError(f"must be None or a finite number > 0, got {trust!r}",
                                 field="trust_radius")
        bend = self.max_curvature
        if bend is not None and not (isinstance(bend, int | float) and math.isfinite(bend)
                                     and bend > 0):
            raise ParameterError(f"must be None or a finite number > 0, got {bend!r}",
                                 field="max_curvature")
        for name in ("global_evaluations", "constraint_samples_per_knot", "polish_iterations"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ParameterError(f"must be an integer >= 1, got {value!r}", field=name)
        if isinstance(self.tighten, bool) or not isinstance(self.tighten, int) or self.tighten < 0:
            raise ParameterError(f"must be an integer >= 0, got {self.tighten!r}", field="tighten")
        extra = tuple(self.extra_control_points)
        if any(isinstance(k, bool) or not isinstance(k, int) or k < 1 for k in extra):
            raise ParameterError(f"must be integers >= 1, got {extra!r}",
                                 field="extra_control_points")
        object.__setattr__(self, "extra_control_points", extra)


@dataclass(frozen=True)
class Candidate:
    """One polished, checked curve of robust mode.

    ``travel_time`` is its travel time (s; inf when infeasible or without a speed) and
    ``objective`` what its polish minimised (``length`` or ``time``).
    """

    source: str
    knots: FloatArray
    length: float
    certified: bool
    lower_bound: float
    margin: float
    max_curvature: float | None
    polish_iterations: int
    travel_time: float = math.inf
    objective: str = "length"


def smoothness(knots: FloatArray, speed: float = CRUISE_SPEED) -> Smoothness:
    """Maximum curvature (1/m) of the spline through ``knots`` and the turn rate at ``speed``.

    The curvature ``|f' x f''| / |f'|^3`` is sampled at :data:`CURVATURE_SAMPLES_PER_KNOT`
    parameters per knot interval (knots included, where f''' jumps but f'' is continuous);
    a vehicle moving at ``speed`` along the curve turns at ``speed x curvature`` rad/s.

    Returns
    -------
    Smoothness
        The peak curvature, where it is, the smallest turn radius and the turn rate.
    """
    from uuvkit.planning.spline import SplinePath

    path = SplinePath(knots)
    k = np.linspace(0.0, 1.0, CURVATURE_SAMPLES_PER_KNOT * (knots.shape[0] - 1) + 1)
    curvature = path.curvature(k)
    worst = int(np.argmax(curvature))
    peak = float(curvature[worst])
    return Smoothness(max_curvature=peak, max_curvature_parameter=float(k[worst]),
                      min_turn_radius=1.0 / peak if peak > 0 else None,
                      turn_speed_m_s=float(speed), max_turn_rate=float(speed) * peak)
