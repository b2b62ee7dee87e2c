"""Nelder-Mead tuning of a controller on the quadratic cost J (section 3.4, eq. 48-58; Table 4).

The paper tunes by hand, then runs Nelder-Mead from that point for 1000 evaluations. We do the
same from each family's documented ``hand_tuned()`` start, in the controllers' free vector
space (where every point satisfies eq. 47), with scipy's textbook Nelder-Mead and the initial
simplex of eq. 49: ``P_i = P_0 + lambda e_i`` with ``lambda = initial_step`` (0.25 in the free
coordinates, i.e. about +28 % on a log-scaled gain). The tolerances are zero so the whole
budget is spent, as in the paper's Fig. 13.

Any vehicle (``vehicle``): the start is the family's ``hand_tuned(vehicle)`` (derived from that
vehicle's mass, inertia and damping), and on an axis without authority (BlueROV2: pitch) the
reference holds the level attitude, since no controller can follow it there
(:func:`reference_for`). ``make tuned-params`` tunes every family on every preset with the
default setup; :func:`shipped_params` reads the result, ``data/tuned/<vehicle>/<family>.json``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.control.controllers import controller_kind
from uuvkit.control.params import ControllerParams
from uuvkit.errors import InvalidInputError, ParameterError
from uuvkit.guidance import TuningReferenceSpec, tuning_reference
from uuvkit.guidance.reference import Reference
from uuvkit.simulation.closed_loop import SimulationOptions, tracking_cost
from uuvkit.simulation.weights import CostWeights

#: J given to a parameter vector whose closed loop diverges (any stable run costs far less).
DIVERGED_COST = 1.0e6


@dataclass(frozen=True, kw_only=True)
class TuningSetup:
    """Everything J depends on: the reference, the weights, the loop, and the search.

    Attributes
    ----------
    reference
        The seeded tuning reference (section 3.4): duration T_s, sample time, signals.
    weights
        P and Q of eq. 48 (None, the default: :func:`vehicle_weights` of the vehicle tuned).
    options
        How each closed loop is run.
    evaluations
        Nelder-Mead budget (function evaluations; the paper's 1000).
    initial_step
        lambda of eq. 49, in the free coordinates of the parameter vector.
    """

    reference: TuningReferenceSpec = field(default_factory=TuningReferenceSpec)
    weights: CostWeights | None = None
    options: SimulationOptions = field(default_factory=SimulationOptions)
    evaluations: int = 1000
    initial_step: float = 0.25

    def __post_init__(self) -> None:
        if not isinstance(self.evaluations, int) or self.evaluations < 1:
            raise ParameterError(f"must be an integer >= 1, got {self.evaluations!r}",
                                 field="evaluations")
        if not np.isfinite(self.initial_step) or self.initial_step <= 0:
            raise ParameterError(f"must be > 0, got {self.initial_step}", field="initial_step")

    def describe(self, weights: CostWeights | None = None) -> dict[str, Any]:
        """The choices, for reports (``weights``: the ones used, when ``self.weights`` is None)."""
        ref = self.reference
        used = self.weights or weights or CostWeights()
        return {
            "duration_s": ref.duration, "sample_time_s": ref.sample_time,
            "sines_per_channel": ref.n_sines, "steps_per_channel": ref.n_steps,
            "position_amplitude_m": ref.position_amplitude,
            "attitude_amplitude_rad": ref.attitude_amplitude,
            "frequency_range_Hz": list(ref.frequency), "reference_seed": ref.seed,
            "P_position": used.position, "P_attitude": used.attitude,
            "Q_thrust": used.thrust, "P_off_axes": list(getattr(used, "off", ())),
            "evaluations": self.evaluations,
            "initial_step": self.initial_step,
            "anti_windup": self.options.anti_windup,
        }


@dataclass(frozen=True)
class TuningResult:
    """A finished tuning run.

    Attributes
    ----------
    controller
        ``pid``, ``t1`` or ``it2``.
    vehicle
        Name of the vehicle tuned on.
    initial, params
        Start and best parameters.
    initial_J, J
        Their costs (eq. 48).
    history
        (nfev,) J of every evaluation, in order (Fig. 13 plots its running minimum).
    nfev
        Evaluations used.
    wall_time_s
        Wall time, s.
    """

    controller: str
    initial: ControllerParams
    params: ControllerParams
    initial_J: float  # noqa: N815 - the paper's name
    J: float  # noqa: N815
    history: FloatArray
    nfev: int
    wall_time_s: float
    vehicle: str = "mUUV-WJ-1"
    weights: CostWeights = field(default_factory=CostWeights)


#: The thrust every vehicle's Q is scaled to, N: mUUV-WJ-1's jet limit (Q = 1e-3 N^-2 there).
REFERENCE_THRUST = 3.0


@dataclass(frozen=True)
class AxisWeights(CostWeights):
    """:class:`CostWeights` with P = 0 on the axes a vehicle has no authority in: J scores only
    what the controllers can change (BlueROV2's passive pitch is no tracking error of theirs).

    Attributes
    ----------
    off
        Indices (0..5: x, y, z, roll, pitch, yaw) whose P entry is 0.
    """

    off: tuple[int, ...] = ()

    def p_diagonal(self) -> NDArray[np.float64]:
        """(6,) diagonal of P, 0 on the ``off`` axes."""
        p = super().p_diagonal()
        p[list(self.off)] = 0.0
        return p


def vehicle_weights(model: Any) -> CostWeights:
    """P and Q of eq. 48 for ``model``: P = I (0 on an axis without authority,
    :class:`AxisWeights`), and Q = 1e-3 (F_ref / F_max)^2 N^-2 with F_max the
    mean largest forward thrust of its thrusters (F_ref = :data:`REFERENCE_THRUST` when they are
    ideal): a thrust at a given fraction of the thrusters' range costs the same on every
    vehicle (mUUV-WJ-1: 3 N jets, Q = 1e-3; a T200, 51.5 N: Q = 3.4e-6)."""
    limits = [t.max_forward_thrust for t in model.params.thrusters
              if np.isfinite(t.max_forward_thrust)]
    f_max = float(np.mean(limits)) if limits else REFERENCE_THRUST
    base = CostWeights()
    thrust = base.thrust * (REFERENCE_THRUST / f_max) ** 2
    off = tuple(i for i, on in enumerate(model.authority.controllable) if not on)
    if off:
        return AxisWeights(position=base.position, attitude=base.attitude, thrust=thrust,
                           off=off)
    return CostWeights(position=base.position, attitude=base.attitude, thrust=thrust)


def reference_for(reference: Reference, model: Any) -> Reference:
    """``reference`` with the channels of ``model``'s axes without authority held still: an off
    roll, pitch or yaw at 0 rad (level), an off surge, sway or heave at the start position."""
    off = [i for i, on in enumerate(model.authority.controllable) if not on]
    if not off:
        return reference
    position, velocity = reference.position.copy(), reference.velocity.copy()
    attitude, rate = reference.attitude.copy(), reference.attitude_rate.copy()
    for axis in off:
        if axis < 3:
            position[:, axis] = position[0, axis]
            velocity[:, axis] = 0.0
        else:
            attitude[:, axis - 3] = 0.0
            rate[:, axis - 3] = 0.0
    return Reference(t=reference.t, position=position, attitude=attitude, velocity=velocity,
                     attitude_rate=rate)


def channel_coordinates(controller: str, channel: int) -> list[int]:
    """Indices of one channel's three gains in the family's free vector: PID ``3 c .. 3 c + 2``
    (log kp, ki, kd); T1 and IT2 ``11 + 3 c ..`` (log input, rate, output gain, after the 11
    rule-base reals). See the ``Vector form`` of each class in :mod:`uuvkit.control.params`;
    the offsets are the registry's (:mod:`uuvkit.control.controllers`)."""
    return controller_kind(controller).channel_coordinates(channel)


def params_type(controller: str) -> Any:
    """The parameter class of a registered controller (``pid``, ``t1``, ``it2``, ...)."""
    return controller_kind(controller).params_type()


def tune(
    controller: str,
    *,
    setup: TuningSetup | None = None,
    vehicle: Any = None,
    start: Any = None,
    model: Any = None,
) -> TuningResult:
    """Tune one controller family with Nelder-Mead on J (eq. 48).

    Parameters
    ----------
    controller
        ``pid``, ``t1`` or ``it2``.
    setup
        Reference, weights, loop options and budget (defaults: :class:`TuningSetup`).
    vehicle
        The vehicle: a model, a preset name or a vehicle TOML file (default mUUV-WJ-1; the
        same keyword as :func:`uuvkit.plan` and :func:`uuvkit.track`).
    start
        Start parameters (default the family's ``hand_tuned(vehicle)``).
    model
        Deprecated name of ``vehicle`` (a :class:`DeprecationWarning`).

    Returns
    -------
    TuningResult
        The tuned parameters, their J and the history of the search.
    """
    from scipy.optimize import minimize

    from uuvkit.vehicle import resolve_vehicle

    vehicle = validation.renamed_keyword(vehicle, model, "tune", error=ParameterError)
    setup = setup or TuningSetup()
    cls = params_type(controller)
    model = resolve_vehicle(vehicle)
    weights = setup.weights or vehicle_weights(model)
    initial = start if start is not None else cls.hand_tuned(model)
    reference = reference_for(tuning_reference(setup.reference), model)
    history: list[float] = []
    best: dict[str, Any] = {"J": np.inf, "x": None}
    # the channels of axes without authority are masked: their gains are not searched
    frozen = [i for axis, on in enumerate(model.authority.controllable) if not on
              for i in channel_coordinates(controller, axis)]
    full = np.asarray(initial.to_vector(), dtype=float)
    searched = np.array([i for i in range(full.size) if i not in frozen])

    def expand(vector: FloatArray) -> FloatArray:
        out = full.copy()
        out[searched] = vector
        return out

    def cost(vector: FloatArray) -> float:
        if len(history) >= setup.evaluations:  # the budget is the paper's: never exceed it
            return DIVERGED_COST
        vector = expand(vector)
        j = tracking_cost(model, initial.with_vector(vector), reference, weights=weights,
                          options=setup.options, diverged_cost=DIVERGED_COST)
        j = j if np.isfinite(j) else DIVERGED_COST
        history.append(j)
        if j < best["J"]:
            best["J"], best["x"] = j, np.array(vector, dtype=float)
        return j

    began = time.perf_counter()
    x0 = full[searched]
    simplex = np.vstack([x0, x0 + setup.initial_step * np.eye(x0.size)])  # eq. 49
    initial_j = cost(x0)
    if setup.evaluations > 1:
        # scipy evaluates the first vertex (x0) again: that repeat counts against the budget
        minimize(cost, x0, method="Nelder-Mead",
                 options={"initial_simplex": simplex, "maxfev": setup.evaluations,
                          "xatol": 0.0, "fatol": 0.0, "adaptive": False})
    return TuningResult(controller=controller, initial=initial,
                        params=initial.with_vector(best["x"]), initial_J=initial_j,
                        J=float(best["J"]), history=np.asarray(history, dtype=float),
                        nfev=len(history), wall_time_s=time.perf_counter() - began,
                        vehicle=model.params.name, weights=weights)


def shipped_params(controller: str, vehicle: Any = "mUUV-WJ-1") -> Any:
    """The tuned parameters shipped with uuvkit for a preset vehicle
    (``uuvkit/data/tuned/<vehicle>/<controller>.json``).

    Made by ``make tuned-params`` (``uuvkit tune --vehicle V`` for each family and preset, with
    the default setup). ``vehicle`` is a preset name or a model of one (its ``params.name``);
    another vehicle has no shipped parameters: tune it (``uuvkit tune --vehicle FILE``).
    """
    params_type(controller)  # a known family, or a ParameterError naming it
    name = vehicle if isinstance(vehicle, str) else getattr(getattr(vehicle, "params", None),
                                                             "name", None)
    from uuvkit.vehicle import preset_names

    if name not in preset_names():
        raise InvalidInputError(f"no tuned parameters are shipped for vehicle {name!r} (only "
                                f"for the presets {', '.join(preset_names())}); tune it with "
                                "`uuvkit tune --vehicle FILE` and pass --params",
                                field="vehicle")
    resource = resources.files("uuvkit").joinpath("data", "tuned", str(name),
                                                  f"{controller}.json")
    with resources.as_file(resource) as path:
        if not Path(path).exists():
            # never fall back silently to the hand-tuned start: results would change meaning
            raise InvalidInputError(f"no tuned {controller} parameters are shipped for {name} "
                                    f"({path} is missing); run `make tuned-params`",
                                    field="controller")
        return load_params(path, controller, vehicle=str(name))


def load_params(path: str | Path, controller: str | None = None, *,
                vehicle: str | None = None) -> Any:
    """Controller parameters from a ``params.json`` written by ``uuvkit tune``.

    ``vehicle``: refuse a document tuned on another vehicle (one without a ``vehicle`` key was
    tuned on mUUV-WJ-1, the only vehicle before issue 14).
    """
    from uuvkit.errors import UuvkitError
    from uuvkit.io import read_json

    data = read_json(path)
    if not isinstance(data, dict) or data.get("format") != "uuvkit.controller-params":
        raise InvalidInputError("not a uuvkit params.json (format must be "
                                "'uuvkit.controller-params')", source=str(path), field="format")
    validation.format_version(data, 1, str(path))
    kind = data.get("controller")
    if controller is not None and kind != controller:
        raise InvalidInputError(f"holds {kind!r} parameters, not {controller!r}",
                                source=str(path), field="controller")
    tuned_on = data.get("vehicle", "mUUV-WJ-1")
    if vehicle is not None and tuned_on != vehicle:
        raise InvalidInputError(f"was tuned on {tuned_on!r}, not {vehicle!r}", source=str(path),
                                field="vehicle")
    try:
        return params_type(str(kind)).from_mapping(data.get("params"))
    except UuvkitError as exc:
        raise exc.with_source(str(path)).with_prefix("params") from None


def params_document(result: TuningResult, setup: TuningSetup) -> dict[str, Any]:
    """The ``params.json`` document of a tuning run."""
    return {
        "format": "uuvkit.controller-params",
        "version": 1,
        "controller": result.controller,
        "vehicle": result.vehicle,
        "params": result.params.to_mapping(),
        "initial_J": result.initial_J,
        "J": result.J,
        "nfev": result.nfev,
        "setup": setup.describe(result.weights),
    }
