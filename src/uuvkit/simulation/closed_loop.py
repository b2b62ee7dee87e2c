"""Closed-loop runs: a controller tracking a reference on the vehicle model (issue 4, 8).

Disturbances (issue 8), all off by default:

* ocean current: ``simulate(..., current=...)``, a (3,) constant or (N, 3) table of world
  velocities (m/s) at the control instants, held over each sample
  (:class:`uuvkit.vehicle.current.CurrentModel` samples one); and/or
  ``simulate(..., current_field=...)``, a :class:`uuvkit.scene.current.field.CurrentField` (a
  scene's ``[current]``) evaluated inside the compiled loop at the vehicle's position and
  time at every control step and held over it; the two add;
* model error: pass a perturbed ``vehicle`` (:mod:`uuvkit.vehicle.uncertainty`) and the nominal
  one as ``nominal_vehicle``, from which the thrust allocation is built;
* sensors: ``measurement_noise`` (N, 6) added to the measured pose (:class:`SensorNoise` draws
  one) and ``SimulationOptions.measurement_delay`` (whole samples);
* thrusters: per-jet limits (``Thruster.max_thrust`` of the vehicle, tightened by
  ``SimulationOptions.thrust_limit``), ``saturation`` mode and ``thrust_lag``.

The loop sees the vehicle only through :class:`uuvkit.vehicle.interface.Vehicle`: its compiled
dynamics, its thrust range and its allocator from the controllers' tau (N, N m) to thrusts.

J (eq. 48) always scores the true state, never the measurement.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.control.params import ControllerParams
from uuvkit.errors import ParameterError, SimulationDiverged
from uuvkit.frames import STATE_NAMES
from uuvkit.guidance.los import MEMORY_DONE, WaypointGuidance
from uuvkit.guidance.reference import Reference
from uuvkit.scene.current.field import CurrentField
from uuvkit.simulation.weights import CostWeights
from uuvkit.vehicle.allocators import saturations
from uuvkit.vehicle.integrate import Envelope
from uuvkit.vehicle.interface import Vehicle


@dataclass(frozen=True, kw_only=True)
class SimulationOptions:
    """How a closed loop is run.

    Attributes
    ----------
    substeps
        RK4 steps per controller sample (the integrator step is T_c / substeps). With T_c = 0.01 s
        one step is enough: halving it changes J by far less than 0.5 % (tested).
    thrust_limit
        A cap on |thrust| of every jet, N, for this run (inf: none, the default). The source of
        truth for a vehicle's jets is ``Thruster.max_thrust`` (vehicle file); the loop applies
        ``min(max_thrust, thrust_limit)`` to each jet, so this can only tighten it.
    saturation
        How tau becomes thrusts within the limits: ``"auto"`` (default) the vehicle's own
        choice (``VehicleParams.allocator``: "scale" for mUUV-WJ-1, "constrained" for the
        BlueROV2s); ``"scale"`` multiplies the whole linear allocation by the largest factor
        that puts every jet within its limit, so the wrench keeps the direction the controllers
        asked for; ``"clip"`` clips each jet on its own (the wrench direction changes);
        ``"constrained"`` solves the bounded least-squares problem of
        :mod:`uuvkit.vehicle.allocation` (tau whenever it is reachable).
    thrust_lag
        Time constant of a first-order thruster lag, s (0: each thruster's own
        ``time_constant``, none by default); it acts on the saturated commands, exactly
        discretised: u_k = u_(k-1) + (1 - exp(-T_c / T_lag)) (c_k - u_(k-1)).
    measurement_delay
        The controller at sample k sees the measurement of sample k - delay (of sample 0 before
        that), whole samples >= 0.
    anti_windup
        Hold the PID's integral while the thrusters saturate (conditional integration,
        :func:`uuvkit.simulation.kernels.closed_loop`; docs/controllers.md). On by default;
        off reproduces the plain integral. The fuzzy controllers (eq. 40-46) have no integral
        state to wind up.
    envelope
        The sane envelope (:class:`uuvkit.vehicle.Envelope`): a run whose state leaves it (or
        turns NaN) stops with :class:`~uuvkit.errors.SimulationDiverged`. Closed loops are held
        to tighter limits than open-loop runs: 20 m/s, 50 rad/s, 10 km, |pitch| 1.4 rad.
    """

    substeps: int = 1
    thrust_limit: float = math.inf
    thrust_lag: float = 0.0
    envelope: Envelope = field(default_factory=lambda: Envelope(
        max_speed=20.0, max_rate=50.0, max_distance=1.0e4, max_pitch=1.4))
    saturation: str = "auto"
    measurement_delay: int = 0
    anti_windup: bool = True

    def __post_init__(self) -> None:
        validation.integer(self.substeps, "substeps", ParameterError, low=1)
        validation.real(self.thrust_limit, "thrust_limit", ParameterError, low=0.0,
                        low_open=True, allow_inf=True)
        validation.real(self.thrust_lag, "thrust_lag", ParameterError, low=0.0)
        validation.choice(self.saturation, saturations(), "saturation", ParameterError)
        validation.integer(self.measurement_delay, "measurement_delay", ParameterError, low=0)
        validation.boolean(self.anti_windup, "anti_windup", ParameterError)


@dataclass(frozen=True, kw_only=True)
class SensorNoise:
    """Gaussian white noise on the measured pose, independent per sample and axis.

    The controller's tracking error (eq. 32-36) is computed from the measured pose (true pose
    plus this noise); the body velocities it uses for the error rates (u, v, w from a DVL, p, q,
    r from gyros) are taken as exact, but they are rotated with the measured attitude, so the
    rates see the attitude noise through R. J scores the true state.

    Attributes
    ----------
    position
        Standard deviation on each of x, y, z, m, >= 0.
    attitude
        Standard deviation on each of roll, pitch, yaw, rad, >= 0.
    """

    position: float = 0.0
    attitude: float = 0.0

    def __post_init__(self) -> None:
        for name in ("position", "attitude"):
            validation.real(getattr(self, name), name, ParameterError, low=0.0)

    def sample(self, n: int, rng: np.random.Generator) -> FloatArray:
        """(n, 6) noise rows [x, y, z, roll, pitch, yaw] (m, rad); draws exactly 6 n normals."""
        scale = np.array([self.position] * 3 + [self.attitude] * 3)
        return np.asarray(rng.standard_normal((n, 6)) * scale, dtype=np.float64)


#: A run succeeds when the vehicle ends within this distance of the reference's end (the goal,
#: where the reference holds), m: uuvkit's choice, ten times the 5 cm RMS error the shipped
#: controllers keep on the presets (tests/simulation/test_tracking_targets.py), far below a
#: scene's size.
GOAL_TOLERANCE = 0.5


@dataclass(frozen=True, kw_only=True, repr=False)
class ClosedLoopResult:
    """One closed-loop run.

    Attributes
    ----------
    t : (N,) s.  states : (N, 12).  reference : the Reference tracked.
    thrusts : (N, n) applied thrusts held over each sample, N.
    cost : (N,) running J of eq. 48 (J up to and including sample k).
    wall_time_s : wall time of the compiled loop, s.
    weights : J's weights.
    thrust_lower, thrust_upper : (n,) the thrust range the run was held to, N.
    legs : (N,) the active leg of each sample of a run with waypoint guidance, else None.
    """

    t: FloatArray
    states: FloatArray
    reference: Reference
    thrusts: FloatArray
    cost: FloatArray
    wall_time_s: float
    weights: CostWeights = field(default_factory=CostWeights)
    thrust_lower: FloatArray | None = None
    thrust_upper: FloatArray | None = None
    legs: NDArray[np.int64] | None = None

    @property
    def J(self) -> float:  # noqa: N802 - the paper's name
        """J of eq. 48 over the whole run."""
        return float(self.cost[-1])

    @property
    def success(self) -> bool:
        """True when the vehicle ends within :data:`GOAL_TOLERANCE` of the reference's end
        (a run that diverges raises instead of returning)."""
        return bool(self.position_error()[-1] <= GOAL_TOLERANCE)

    @property
    def message(self) -> str:
        """One line: whether it reached the goal, its final error and the thrust saturation."""
        final = float(self.position_error()[-1])
        saturated = float(np.mean(self.saturated()))
        verdict = "reached the goal" if self.success else "did NOT reach the goal"
        return (f"{verdict}: final position error {final:.3g} m (tolerance {GOAL_TOLERANCE:g} "
                f"m); thrusters at a limit {100.0 * saturated:.1f} % of the time")

    def __repr__(self) -> str:
        return (f"ClosedLoopResult({self.t.size} samples over {float(self.t[-1]):.1f} s, "
                f"J={self.J:.5g}, success={self.success})")

    def position_error(self) -> FloatArray:
        """(N,) distance between the desired and the actual position, m."""
        return np.linalg.norm(self.reference.position - self.states[:, :3], axis=1)

    def saturated(self) -> NDArray[np.bool_]:
        """(N,) True at samples where some thruster sits at a limit of its range."""
        if self.thrust_lower is None or self.thrust_upper is None:
            return np.zeros(self.t.shape, dtype=bool)
        finite_upper = np.where(np.isfinite(self.thrust_upper), self.thrust_upper, np.inf)
        finite_lower = np.where(np.isfinite(self.thrust_lower), self.thrust_lower, -np.inf)
        # a relative tolerance on finite limits only (inf - inf would be NaN)
        tolerance = 1e-9 * np.maximum(1.0, np.where(np.isfinite(self.thrust_upper),
                                                    np.abs(self.thrust_upper), 0.0))
        at_upper = self.thrusts >= finite_upper - tolerance
        at_lower = self.thrusts <= finite_lower + tolerance
        return np.any(at_upper | at_lower, axis=1)

    def J_within(self, duration: float) -> float:  # noqa: N802 - the paper's name
        """J of eq. 48 accumulated over the first ``duration`` seconds."""
        index = int(np.searchsorted(self.t, duration, side="left"))
        return float(self.cost[min(max(index - 1, 0), self.cost.size - 1)]) if index else 0.0

    def summary(self, *, settle_time: float = 5.0) -> dict[str, float]:
        """Headline figures: J (and its share from the first second), RMS/max position error
        after ``settle_time``, final error, thrust used, saturation, the peak yaw rate asked."""
        err = self.position_error()
        after = self.t >= settle_time
        if not np.any(after):
            after = np.ones_like(self.t, dtype=bool)
        dt = float(self.t[1] - self.t[0]) if self.t.size > 1 else 0.0
        first_second = self.J_within(1.0)
        return {
            "J": self.J,
            "J_first_second": first_second,
            "J_first_second_share": first_second / self.J if self.J > 0 else 0.0,
            "max_abs_thrust_N": float(np.max(np.abs(self.thrusts))) if self.thrusts.size else 0.0,
            "saturated_fraction": float(np.mean(self.saturated())),
            "peak_yaw_rate_demand_rad_s": float(np.max(np.abs(
                self.reference.attitude_rate[:, 2]))),
            "rms_position_error_m": float(np.sqrt(np.mean(err[after] ** 2))),
            "max_position_error_m": float(np.max(err[after])),
            "final_position_error_m": float(err[-1]),
            "mean_abs_thrust_N": float(np.mean(np.abs(self.thrusts))),
            "thrust_impulse_Ns": float(np.sum(np.abs(self.thrusts)) * dt),
            "sim_time_s": float(self.t[-1]),
            "wall_time_s": self.wall_time_s,
        }


#: The closed loop's waypoint-guidance arguments when it tracks a given reference (off).
_NO_ROUTE = (np.zeros((0, 3)), np.zeros(0), np.zeros(2), np.zeros(4), np.zeros(0, dtype=np.int64))


def thrust_limits(model: Vehicle, options: SimulationOptions) -> tuple[FloatArray, FloatArray]:
    """(lower, upper), each (n,): the thrust range of each jet, N, tightened to
    ``+-options.thrust_limit``."""
    lower, upper = model.thrust_bounds()
    cap = options.thrust_limit
    return np.maximum(lower, -cap), np.minimum(upper, cap)


def _table(values: FloatArray | None, n: int, width: int, name: str, *,
           row_allowed: bool) -> FloatArray:
    """An (n, width) contiguous float table from None (zeros), one row, or a full table."""
    if values is None:
        return np.zeros((n, width))
    array = np.asarray(values, dtype=float)
    if row_allowed and array.shape == (width,):
        array = np.broadcast_to(array, (n, width))
    if array.shape != (n, width):
        shapes = f"({width},) or " if row_allowed else ""
        raise ParameterError(f"must have shape {shapes}({n}, {width}) (one row per reference "
                             f"sample), got {array.shape}", field=name)
    if not np.all(np.isfinite(array)):
        raise ParameterError("must be finite", field=name)
    return np.ascontiguousarray(array, dtype=np.float64)


def initial_state_for(reference: Reference) -> FloatArray:
    """At rest at the reference's first pose."""
    state = np.zeros(12)
    state[:6] = reference.pose()[0]
    return state


def simulate(
    vehicle: Vehicle,
    controller: ControllerParams,
    reference: Reference,
    *,
    initial_state: FloatArray | None = None,
    weights: CostWeights | None = None,
    options: SimulationOptions | None = None,
    current: FloatArray | None = None,
    measurement_noise: FloatArray | None = None,
    nominal_vehicle: Vehicle | None = None,
    current_field: CurrentField | None = None,
    start_time: float = 0.0,
    guidance: WaypointGuidance | None = None,
    nominal_model: Vehicle | None = None,
) -> ClosedLoopResult:
    """Track ``reference`` with ``controller`` on ``vehicle`` (compiled loop).

    Parameters
    ----------
    vehicle
        The simulated vehicle (:class:`uuvkit.vehicle.interface.Vehicle`, e.g. a
        :class:`uuvkit.vehicle.VehicleModel`).
    controller
        PID, T1 or IT2 parameters (anything with ``kind_code`` and ``packed()``).
    reference
        Desired signals; the controller runs at the reference's sample time.
    initial_state
        (12,) start state; default at rest on the reference's first pose.
    weights, options
        J's weights (eq. 48) and how the loop is run.
    current
        World velocity of the water, m/s: (3,) constant or (N, 3) at the reference's instants,
        row k held from t_k to t_(k+1) (default still water).
    current_field
        A current field (local frame = world frame, m/s): at each control instant t_k it is
        evaluated at the vehicle's position and field time ``start_time + t_k`` and held
        to t_(k+1), added to ``current``. Default none.
    start_time
        Field time (s since the field's first time) of the reference's t = 0.
    measurement_noise
        (N, 6) added to the pose [x, y, z, roll, pitch, yaw] (m, rad) the controller measures
        at each instant (default none; :class:`SensorNoise` draws one).
    nominal_vehicle
        The vehicle the controllers were designed on: the allocator is built from it (default
        ``vehicle``), with ``options.saturation`` and ``options.thrust_limit``. ``vehicle`` is
        the simulated, possibly perturbed, one, whose thrust range limits the applied thrusts.
    guidance
        Waypoint legs flown by LOS guidance (:mod:`uuvkit.guidance.los`): each reference row
        is then computed in the loop from the measured position (``reference`` only sets the
        sample time and the longest run), the run stops once the last waypoint is reached,
        and the result holds the reference flown and ``legs``, the active leg of each sample.
    nominal_model
        Deprecated name of ``nominal_vehicle`` (a :class:`DeprecationWarning`).

    Returns
    -------
    ClosedLoopResult
        Time ``(N,)`` s, states ``(N, 12)``, thrusts ``(N, n)`` N, the running J, and
        ``success``/``message`` (whether the vehicle ended at the reference's end).

    Raises
    ------
    SimulationDiverged
        When the state turns NaN/inf or leaves the envelope: says when and in which state.
    """
    from uuvkit.simulation.kernels import closed_loop

    nominal_vehicle = validation.renamed_keyword(nominal_vehicle, nominal_model, "simulate",
                                                 name="nominal_vehicle",
                                                 old_name="nominal_model", error=ParameterError)
    weights = weights or CostWeights()
    options = options or SimulationOptions()
    state0 = initial_state_for(reference) if initial_state is None else np.array(
        initial_state, dtype=float)
    if state0.shape != (12,) or not np.all(np.isfinite(state0)):
        raise ParameterError("must be 12 finite numbers", field="initial_state")
    sample_time = reference.dt
    if sample_time <= 0:
        raise ParameterError("the reference needs at least two samples", field="reference")
    allocator = (nominal_vehicle or vehicle).allocator(saturation=options.saturation,
                                                       limit=options.thrust_limit).compiled()
    n_thr = allocator.matrix.shape[0]
    lower, upper = thrust_limits(vehicle, options)
    n = reference.t.shape[0]
    current_table = _table(current, n, 3, "current", row_allowed=True)
    if current_field is not None and not isinstance(current_field, CurrentField):
        raise ParameterError(f"must be a CurrentField, got {type(current_field).__name__}",
                             field="current_field")
    field_pack = (current_field or CurrentField.constant((0.0, 0.0, 0.0))).packed()
    validation.finite_real(start_time, "start_time", ParameterError)
    noise_table = _table(measurement_noise, n, 6, "measurement_noise", row_allowed=False)
    states = np.empty((n, 12))
    thrusts = np.zeros((n, n_thr))
    cost = np.zeros(n)
    lags = np.full(n_thr, options.thrust_lag) if options.thrust_lag else np.broadcast_to(
        vehicle.thrust_time_constants(), (n_thr,))
    lag = np.array([1.0 if t == 0 else 1.0 - math.exp(-sample_time / t) for t in lags])
    env = options.envelope
    envelope = np.array([env.max_speed, env.max_rate, env.max_distance, env.max_pitch])
    stacked = reference.stacked()
    route = _NO_ROUTE if guidance is None else (*guidance.packed(), np.zeros(n, dtype=np.int64))
    start = time.perf_counter()
    status = closed_loop(
        state0, stacked, sample_time, options.substeps, vehicle.packed(),
        controller.kind_code, np.ascontiguousarray(controller.packed(), dtype=float),
        allocator.kind, allocator.matrix, allocator.lower, allocator.upper,
        weights.p_diagonal(), weights.q_diagonal(n_thr), lower, upper, lag,
        current_table, field_pack, float(start_time), noise_table, options.measurement_delay,
        envelope, states, thrusts, cost, *route, options.anti_windup,
    )
    wall = time.perf_counter() - start
    if status >= 0:
        bad = states[status]
        described = ", ".join(f"{name}={value:.3g}" for name, value in zip(STATE_NAMES, bad,
                                                                           strict=True))
        raise SimulationDiverged(
            f"the closed loop diverged at t = {reference.t[status]:.2f} s: "
            f"{env.violation(bad) or 'the state left the envelope'} (state {described})",
            field="simulation", time=float(reference.t[status]), state=np.array(bad))
    legs = None
    if guidance is not None:
        done = int(route[3][MEMORY_DONE])
        end = done if done > 0 else n
        reference = Reference(t=reference.t[:end], position=stacked[:end, :3],
                              attitude=stacked[:end, 3:6], velocity=stacked[:end, 6:9],
                              attitude_rate=stacked[:end, 9:])
        states, thrusts, cost, legs = states[:end], thrusts[:end], cost[:end], route[4][:end]
    return ClosedLoopResult(t=reference.t, states=states, reference=reference, thrusts=thrusts,
                            cost=cost, wall_time_s=wall, weights=weights, thrust_lower=lower,
                            thrust_upper=upper, legs=legs)


def tracking_cost(
    vehicle: Vehicle,
    controller: ControllerParams,
    reference: Reference,
    *,
    weights: CostWeights | None = None,
    options: SimulationOptions | None = None,
    diverged_cost: float = 1e6,
) -> float:
    """J of eq. 48 for one run; a run that diverges costs ``diverged_cost`` (for tuning)."""
    try:
        return simulate(vehicle, controller, reference, weights=weights, options=options).J
    except SimulationDiverged:
        return diverged_cost
