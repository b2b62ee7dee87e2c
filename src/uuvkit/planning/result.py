"""A planned path (the fields of ``path.json``) and the whole-curve check every plan gets.

:class:`PlanResult` is what :func:`uuvkit.plan` returns in either mode, with its own
``to_json``/``from_json``; :func:`check_path` samples a curve densely and certifies it against the
scene's :class:`~uuvkit.scene.field.DistanceField` (a path checked at 100 samples can cut an
obstacle between them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.planning.spline import SplinePath
from uuvkit.scene import Scene, scene_from_mapping, scene_to_mapping

#: Largest spacing between the dense samples written with a path, m (at most 5 cm).
DENSE_SPACING = 0.02
#: Most dense samples written with a path: a path longer than 5 km is sampled coarser. Its
#: path.json is then at most about 27 MB (106 bytes a sample at worst, indented), which every
#: command reads back (``uuvkit.io.MAX_RESULT_BYTES``), and planning stays under 500 MB (a
#: million samples took 950 MB and 20 s of writing).
MAX_DENSE_SAMPLES = 250_000
#: Bytes a dense sample takes in path.json at worst: three 24-character floats on lines of
#: their own, indented by 6, and the brackets (``[\n``, ``],\n``, indented by 4).
SAMPLE_JSON_BYTES = 3 * (6 + 24 + 2) + (4 + 2) + (4 + 3)


@dataclass(frozen=True)
class PlanResult:
    """A planned path and how it was found (the fields of ``path.json``).

    Attributes
    ----------
    scene
        The scene, as its mapping (TOML schema).
    algorithm, seed, mode
        How it was planned.
    iterations, nfev
        Iterations run and objective evaluations used.
    cost
        Best cost of the objective (paper mode: eq. 67).
    length
        Arc length of the curve, m (from the dense samples).
    collision_free
        True when the whole curve is proven clear of every obstacle and inside the bounds.
    min_clearance
        Smallest signed distance along the dense path, m (negative: inside an obstacle).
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
    extra
        Mode-specific figures (robust mode: curvature, turn rate, ...).
    status, message
        The optimiser's (:class:`uuvkit.optimize.OptimizeResult`); ``success`` is derived.
    empires_history
        ICA: number of empires after each decade (the optimiser's), else None.
    objective
        ``"length"`` or ``"time"`` (issue 16): what the path minimises.
    speed_through_water_m_s
        V, the vehicle's speed through the water the travel figures assume, m/s (None: no
        speed was given).
    travel_time_s
        Travel time of the path at that speed in the scene's current, s (None: no speed, or the
        current beats the vehicle somewhere on the path).
    energy_J
        Drag energy of that travel, J (:func:`uuvkit.planning.travel.energy`).
    shortest_path_travel_time_s
        Travel time of the shortest path (the length objective's) in the same field, s, for
        comparison (None when not planned or infeasible).

    ``fun``, ``nit`` and ``x`` are the optimiser result's names for ``cost``, ``iterations``
    and the flattened ``control_points``.
    """

    scene: dict[str, Any]
    algorithm: str
    seed: int
    mode: str
    iterations: int
    nfev: int
    cost: float
    length: float
    collision_free: bool
    min_clearance: float
    control_points: FloatArray
    knots: FloatArray
    samples: FloatArray
    history: FloatArray
    wall_time_s: float
    extra: dict[str, Any] = field(default_factory=dict)
    status: int = 0
    message: str = ""
    empires_history: NDArray[np.int64] | None = None
    objective: str = "length"
    speed_through_water_m_s: float | None = None
    travel_time_s: float | None = None
    energy_J: float | None = None  # noqa: N815 - the unit's symbol
    shortest_path_travel_time_s: float | None = None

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
    def success(self) -> bool:
        """False when a callback stopped the optimiser (as ``OptimizeResult.success``)."""
        from uuvkit.optimize import STATUS_CALLBACK

        return self.status != STATUS_CALLBACK

    def to_json(self) -> dict[str, Any]:
        """The ``path.json`` document."""
        return {
            "format": "uuvkit.path",
            "version": 1,
            "scene": self.scene,
            "algorithm": self.algorithm,
            "mode": self.mode,
            "seed": self.seed,
            "iterations": self.iterations,
            "nfev": self.nfev,
            "cost": self.cost,
            "length": self.length,
            "collision_free": self.collision_free,
            "min_clearance": self.min_clearance,
            "control_points": self.control_points.tolist(),
            "knots": self.knots.tolist(),
            "samples": self.samples.tolist(),
            "history": self.history.tolist(),
            "wall_time_s": self.wall_time_s,
            "objective": self.objective,
            "speed_through_water_m_s": self.speed_through_water_m_s,
            "travel_time_s": self.travel_time_s,
            "energy_J": self.energy_J,
            "shortest_path_travel_time_s": self.shortest_path_travel_time_s,
            **self.extra,
        }

    @classmethod
    def from_json(cls, data: Any, *, source: str | None = None) -> PlanResult:
        """Read a ``path.json`` document back (inverse of :meth:`to_json`).

        Only ``format``, ``scene`` and ``knots`` are required, so a trimmed or hand-written
        path can be tracked: missing figures read as NaN (``cost``, ``length``,
        ``min_clearance``, ``wall_time_s``), 0 (``seed``, ``iterations``, ``nfev``), False
        (``collision_free``: not proven), ``knots[1:-1]`` (``control_points``) and empty arrays
        (``samples``, ``history``). Keys of no field go to ``extra``.

        Raises
        ------
        InvalidInputError
            Naming ``source`` (the file, if given) and the field: not a ``uuvkit.path``
            document, a missing or invalid scene (``scene.<field>``), or malformed knots.
        """
        from uuvkit.errors import InvalidInputError, UuvkitError

        def bad(problem: str, name: str) -> InvalidInputError:
            return InvalidInputError(problem, source=source, field=name)

        if not isinstance(data, dict) or data.get("format") != "uuvkit.path":
            raise bad("not a uuvkit path.json (format must be 'uuvkit.path')", "format")
        validation.format_version(data, 1, source)
        if "scene" not in data:
            raise bad("missing", "scene")
        try:
            scene = scene_from_mapping(data["scene"])
        except UuvkitError as exc:
            if source is not None:
                exc.with_source(source)
            raise exc.with_prefix("scene") from None

        def points(name: str, minimum: int) -> FloatArray | None:
            if name not in data and minimum:
                raise bad("missing", name)
            if data.get(name) is None and not minimum:
                return None
            try:
                array = np.asarray(data[name], dtype=float)
            except (TypeError, ValueError) as exc:
                raise bad(f"malformed: {exc}", name) from None
            if array.size == 0 and minimum == 0:
                return np.zeros((0, 3))
            if array.ndim != 2 or array.shape[1] != 3 or array.shape[0] < minimum or not np.all(
                    np.isfinite(array)):
                least = "at least two " if minimum == 2 else ""
                raise bad(f"must be a list of {least}finite [x, y, z]", name)
            return array

        knots = points("knots", 2)
        assert knots is not None
        control = points("control_points", 0)
        samples = points("samples", 0)

        def number(name: str, default: float) -> float:
            value = data.get(name)
            if value is None:
                return default
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise bad(f"must be a number, got {value!r}", name)
            return float(value)

        def integer(name: str) -> int:
            value = data.get(name, 0)
            if isinstance(value, bool) or not isinstance(value, int):
                raise bad(f"must be an integer, got {value!r}", name)
            return value

        def text(name: str, default: str) -> str:
            value = data.get(name, default)
            if not isinstance(value, str):
                raise bad(f"must be a string, got {value!r}", name)
            return value

        history = data.get("history") or []
        try:
            history_array = np.asarray([np.nan if v is None else v for v in history],
                                       dtype=float)
        except (TypeError, ValueError) as exc:
            raise bad(f"must be a list of numbers ({exc})", "history") from None
        def optional(name: str) -> float | None:
            return None if data.get(name) is None else number(name, math.nan)

        objective = text("objective", "length")
        if objective not in ("length", "time"):
            raise bad(f"must be 'length' or 'time', got {objective!r}", "objective")
        collision_free = data.get("collision_free", False)
        if not isinstance(collision_free, bool):
            raise bad(f"must be true or false, got {collision_free!r}", "collision_free")
        known = {f.name for f in fields(cls)} | {"format", "version"}
        return cls(
            scene=scene_to_mapping(scene),
            algorithm=text("algorithm", ""),
            seed=integer("seed"),
            mode=text("mode", "paper"),
            iterations=integer("iterations"),
            nfev=integer("nfev"),
            cost=number("cost", math.nan),
            length=number("length", math.nan),
            collision_free=collision_free,
            min_clearance=number("min_clearance", math.nan),
            control_points=knots[1:-1] if control is None else control,
            knots=knots,
            samples=np.zeros((0, 3)) if samples is None else samples,
            history=history_array,
            wall_time_s=number("wall_time_s", math.nan),
            extra={k: v for k, v in data.items() if k not in known},
            objective=objective,
            speed_through_water_m_s=optional("speed_through_water_m_s"),
            travel_time_s=optional("travel_time_s"),
            energy_J=optional("energy_J"),
            shortest_path_travel_time_s=optional("shortest_path_travel_time_s"),
        )

    def path(self) -> SplinePath:
        """The curve as a :class:`uuvkit.planning.spline.SplinePath`."""
        return SplinePath(self.knots)


def check_path(scene: Scene, knots: FloatArray, *, margin: float = 0.0) -> dict[str, Any]:
    """Dense samples, length, smallest clearance and a certified collision check of a curve.

    The clearance is the scene's :meth:`~uuvkit.scene.Scene.field` (obstacles and bounds).
    """
    from uuvkit.planning.certify import certify_curve

    path = SplinePath(knots)
    samples = path.resample(max(DENSE_SPACING, float(path.length) / MAX_DENSE_SAMPLES))
    field_ = scene.field()
    distances = field_(samples)
    certificate = certify_curve(knots, field_, margin=margin)
    return {
        "samples": samples,
        "length": float(path.length),
        "min_clearance": float(min(np.min(distances), certificate.min_sampled)),
        "collision_free": bool(certificate.clear),
    }
