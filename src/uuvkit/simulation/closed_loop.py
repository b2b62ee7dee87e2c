"""Closed-loop runs: a controller tracking a reference on the vehicle model (issue 4, 8)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from uuvkit.errors import ParameterError, SimulationDiverged
from uuvkit.guidance.reference import Reference
from uuvkit.simulation.weights import CostWeights
from uuvkit.vehicle.integrate import Envelope

FloatArray = NDArray[np.float64]

_STATE_NAMES = ("x", "y", "z", "roll", "pitch", "yaw", "u", "v", "w", "p", "q", "r")


class ControllerParams(Protocol):
    """What the loop needs of a controller's parameters (PID, T1 and IT2 params all have it)."""

    kind_code: int

    def packed(self) -> FloatArray: ...


@dataclass(frozen=True)
class SimulationOptions:
    """How a closed loop is run.

    Attributes
    ----------
    substeps
        RK4 steps per controller sample (the integrator step is T_c / substeps). With T_c = 0.01 s
        one step is enough: halving it changes J by far less than 0.5 % (tested).
    thrust_limit
        Largest |thrust| of each jet, N (inf: ideal thrusters, the paper's assumption).
    thrust_lag
        Time constant of a first-order thruster lag, s (0: none).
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

    def __post_init__(self) -> None:
        if not isinstance(self.substeps, int) or self.substeps < 1:
            raise ParameterError(f"must be an integer >= 1, got {self.substeps!r}",
                                 field="substeps")
        if math.isnan(self.thrust_limit) or self.thrust_limit <= 0:
            raise ParameterError(f"must be > 0, got {self.thrust_limit}", field="thrust_limit")
        if not math.isfinite(self.thrust_lag) or self.thrust_lag < 0:
            raise ParameterError(f"must be a finite number >= 0, got {self.thrust_lag}",
                                 field="thrust_lag")


@dataclass(frozen=True)
class ClosedLoopResult:
    """One closed-loop run.

    Attributes
    ----------
    t : (N,) s.  states : (N, 12).  reference : the Reference tracked.
    thrusts : (N, n) applied thrusts held over each sample, N.
    cost : (N,) running J of eq. 48 (J up to and including sample k).
    wall_time_s : wall time of the compiled loop, s.
    """

    t: FloatArray
    states: FloatArray
    reference: Reference
    thrusts: FloatArray
    cost: FloatArray
    wall_time_s: float
    weights: CostWeights = field(default_factory=CostWeights)

    @property
    def J(self) -> float:  # noqa: N802 - the paper's name
        """J of eq. 48 over the whole run."""
        return float(self.cost[-1])

    def position_error(self) -> FloatArray:
        """(N,) distance between the desired and the actual position, m."""
        return np.linalg.norm(self.reference.position - self.states[:, :3], axis=1)

    def summary(self, *, settle_time: float = 5.0) -> dict[str, float]:
        """Headline figures: J, RMS/max position error after ``settle_time``, final error, force."""
        err = self.position_error()
        after = self.t >= settle_time
        if not np.any(after):
            after = np.ones_like(self.t, dtype=bool)
        dt = float(self.t[1] - self.t[0]) if self.t.size > 1 else 0.0
        return {
            "J": self.J,
            "rms_position_error_m": float(np.sqrt(np.mean(err[after] ** 2))),
            "max_position_error_m": float(np.max(err[after])),
            "final_position_error_m": float(err[-1]),
            "mean_abs_thrust_N": float(np.mean(np.abs(self.thrusts))),
            "thrust_impulse_Ns": float(np.sum(np.abs(self.thrusts)) * dt),
            "sim_time_s": float(self.t[-1]),
            "wall_time_s": self.wall_time_s,
        }


def _allocation_matrix(model: Any) -> FloatArray:
    """The linear map from the six channel commands to thrusts, column by column."""
    return np.column_stack([model.allocate(np.eye(6)[c]) for c in range(6)])


def initial_state_for(reference: Reference) -> FloatArray:
    """At rest at the reference's first pose."""
    state = np.zeros(12)
    state[:6] = reference.pose()[0]
    return state


def simulate(
    model: Any,
    controller: ControllerParams,
    reference: Reference,
    *,
    initial_state: FloatArray | None = None,
    weights: CostWeights | None = None,
    options: SimulationOptions | None = None,
) -> ClosedLoopResult:
    """Track ``reference`` with ``controller`` on ``model`` (compiled loop).

    Parameters
    ----------
    model
        A :class:`uuvkit.vehicle.VehicleModel`.
    controller
        PID, T1 or IT2 parameters (anything with ``kind_code`` and ``packed()``).
    reference
        Desired signals; the controller runs at the reference's sample time.
    initial_state
        (12,) start state; default at rest on the reference's first pose.
    weights, options
        J's weights (eq. 48) and how the loop is run.

    Raises
    ------
    SimulationDiverged
        When the state turns NaN/inf or leaves the envelope: says when and in which state.
    """
    from uuvkit.simulation.kernels import closed_loop

    weights = weights or CostWeights()
    options = options or SimulationOptions()
    state0 = initial_state_for(reference) if initial_state is None else np.array(
        initial_state, dtype=float)
    if state0.shape != (12,) or not np.all(np.isfinite(state0)):
        raise ParameterError("must be 12 finite numbers", field="initial_state")
    sample_time = reference.dt
    if sample_time <= 0:
        raise ParameterError("the reference needs at least two samples", field="reference")
    allocation = np.ascontiguousarray(_allocation_matrix(model))
    n_thr = allocation.shape[0]
    n = reference.t.shape[0]
    states = np.empty((n, 12))
    thrusts = np.zeros((n, n_thr))
    cost = np.zeros(n)
    lag = 1.0 if options.thrust_lag == 0 else 1.0 - math.exp(-sample_time / options.thrust_lag)
    env = options.envelope
    envelope = np.array([env.max_speed, env.max_rate, env.max_distance, env.max_pitch])
    start = time.perf_counter()
    status = closed_loop(
        state0, reference.stacked(), sample_time, options.substeps, model.packed(),
        controller.kind_code, np.ascontiguousarray(controller.packed(), dtype=float),
        allocation, weights.p_diagonal(), weights.q_diagonal(n_thr),
        np.full(n_thr, options.thrust_limit), lag, envelope, states, thrusts, cost,
    )
    wall = time.perf_counter() - start
    if status >= 0:
        bad = states[status]
        described = ", ".join(f"{name}={value:.3g}" for name, value in zip(_STATE_NAMES, bad,
                                                                           strict=True))
        error = SimulationDiverged(
            f"the closed loop diverged at t = {reference.t[status]:.2f} s: "
            f"{env.violation(bad) or 'the state left the envelope'} (state {described})",
            field="simulation",
        )
        error.time = float(reference.t[status])  # type: ignore[attr-defined]
        error.state = np.array(bad)  # type: ignore[attr-defined]
        raise error
    return ClosedLoopResult(t=reference.t, states=states, reference=reference, thrusts=thrusts,
                            cost=cost, wall_time_s=wall, weights=weights)


def tracking_cost(
    model: Any,
    controller: ControllerParams,
    reference: Reference,
    *,
    weights: CostWeights | None = None,
    options: SimulationOptions | None = None,
    diverged_cost: float = 1e6,
) -> float:
    """J of eq. 48 for one run; a run that diverges costs ``diverged_cost`` (for tuning)."""
    try:
        return simulate(model, controller, reference, weights=weights, options=options).J
    except SimulationDiverged:
        return diverged_cost
