"""Monte-Carlo robustness study: each controller tracking one path in a disturbed sea.

The paper calls the IT2FLC "more robust against uncertainties" but tests every controller on the
nominal model in still water. Here one *draw* is one random sea and vehicle:

* an ocean current of mean speed ``current`` (m/s) towards a uniformly random horizontal heading,
  plus a Gauss-Markov part of standard deviation ``current_variation * current`` on each world
  axis and correlation time ``current_time_constant`` (:mod:`uuvkit.vehicle.current`);
* a vehicle whose mass (and inertia), volume, added mass and damping are each uniform within
  +-``uncertainty`` of the nominal (:mod:`uuvkit.vehicle.uncertainty`); the controllers and the
  allocation keep the nominal model;
* Gaussian noise on the measured position (``position_noise``, m) and attitude
  (``attitude_noise``, rad), a measurement delay of ``delay`` samples, and optional jet limits
  and lag (:class:`uuvkit.simulation.SimulationOptions`).

A run is one controller on one draw. Its disturbances come from ``SeedSequence(seed,
spawn_key=(draw,))`` alone, so every controller meets exactly the same sea and vehicle on the
same draw index (a paired, fair comparison), whatever the order, workers or cluster. The runs go
through :func:`uuvkit.experiments.run_experiment` (parallel, distributed, resumable).

Per run: J (eq. 48, true state), the RMS and maximum distance to the desired position over the
whole run (m), the thrust impulse ``integral of sum_i |F_i| dt`` (N s, our energy measure: at a
fixed jet speed a water jet's power is proportional to its thrust), and whether the distance
stayed within ``corridor`` (m) all along. A run that diverges counts as outside the corridor and
has no J.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError

EXPERIMENT = "robustness"
CONTROLLERS = ("pid", "t1", "it2")


@dataclass(frozen=True, kw_only=True)
class RobustnessSetup:
    """The disturbances of a study and how its runs are scored (module docstring).

    Attributes
    ----------
    vehicle
        The vehicle: a preset name (its shipped tuning) or a vehicle TOML file (default
        mUUV-WJ-1). The controllers and the allocation keep its nominal model.
    controllers
        Controller families compared (``pid``, ``t1``, ``it2``), with their shipped tuning.
    runs
        Draws; every controller runs on each.
    current
        Mean current speed, m/s, >= 0, towards a random horizontal heading per draw.
    current_variation
        Standard deviation of the Gauss-Markov part on each axis, as a fraction of ``current``.
    current_time_constant
        Its correlation time, s (> 0).
    uncertainty
        Half-width of the uniform model error, a fraction of each nominal value, in [0, 1).
    position_noise, attitude_noise
        Standard deviations of the measured position (m) and attitude (rad) noise, >= 0.
    delay
        Measurement delay, whole samples.
    thrust_limit
        Cap on every jet's |thrust|, N (inf: the vehicle's own limits, ideal by default).
    thrust_lag
        Thruster time constant, s (0: none).
    saturation
        ``"auto"`` (the vehicle's own allocator: "scale" for mUUV-WJ-1, "constrained" for the
        BlueROV2s), ``"scale"`` (keep the wrench direction), ``"clip"`` (each jet on its own)
        or ``"constrained"`` (bounded least squares).
    corridor
        A run "stays in the corridor" if its position error never exceeds this, m.
    speed, hold
        Cruise speed along the path (m/s; None: the vehicle's ``cruise_speed``) and time held
        at the goal (s) of the reference.
    seed
        Study seed: the disturbances of draw i derive from (seed, i) only.
    anti_windup
        Hold the PID's integral while a jet is at its limit (conditional integration,
        docs/controllers.md; :class:`~uuvkit.simulation.SimulationOptions`); False: the plain
        integral.
    """

    controllers: tuple[str, ...] = CONTROLLERS
    vehicle: str = "mUUV-WJ-1"
    runs: int = 50
    current: float = 0.1
    current_variation: float = 0.2
    current_time_constant: float = 30.0
    uncertainty: float = 0.1
    position_noise: float = 0.01
    attitude_noise: float = 0.01
    delay: int = 0
    thrust_limit: float = math.inf
    thrust_lag: float = 0.0
    saturation: str = "auto"
    corridor: float = 0.1
    speed: float | None = None
    hold: float = 5.0
    seed: int = 0
    anti_windup: bool = True

    def __post_init__(self) -> None:
        from uuvkit.vehicle.uncertainty import check_fraction

        controllers = tuple(self.controllers)
        if not controllers or any(c not in CONTROLLERS for c in controllers):
            raise ParameterError(f"must be some of {', '.join(CONTROLLERS)}, got "
                                 f"{','.join(map(str, controllers))!r}", field="controllers")
        if len(set(controllers)) != len(controllers):
            raise ParameterError("lists a controller twice", field="controllers")
        object.__setattr__(self, "controllers", controllers)
        for name in ("runs", "delay", "seed"):
            validation.integer(getattr(self, name), name, ParameterError,
                               low=1 if name == "runs" else 0)
        for name in ("current", "current_variation", "position_noise", "attitude_noise",
                     "thrust_lag"):
            _check_number(getattr(self, name), name, minimum=0.0)
        for name in ("current_time_constant", "corridor"):
            _check_number(getattr(self, name), name, minimum=0.0, strict=True)
        if self.speed is not None:
            _check_number(self.speed, "speed", minimum=0.0, strict=True)
        if not isinstance(self.vehicle, str) or not self.vehicle:
            raise ParameterError(f"must be a preset name or a .toml file, got {self.vehicle!r}",
                                 field="vehicle")
        _check_number(self.hold, "hold", minimum=0.0)
        check_fraction(self.uncertainty, "uncertainty")
        validation.real(self.thrust_limit, "thrust_limit", ParameterError, low=0.0,
                        low_open=True, allow_inf=True)
        validation.choice(self.saturation, ("auto", "scale", "clip", "constrained"),
                          "saturation", ParameterError)
        validation.boolean(self.anti_windup, "anti_windup", ParameterError)

    # -- JSON form (run parameters) ---------------------------------------------------------

    def to_mapping(self) -> dict[str, Any]:
        """JSON data (an infinite ``thrust_limit`` is written as None)."""
        data = asdict(self)
        data["controllers"] = list(self.controllers)
        data["thrust_limit"] = None if math.isinf(self.thrust_limit) else self.thrust_limit
        return data

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> RobustnessSetup:
        """Inverse of :meth:`to_mapping`."""
        values = dict(data)
        values["controllers"] = tuple(values.get("controllers", CONTROLLERS))
        if values.get("thrust_limit", None) is None:
            values["thrust_limit"] = math.inf
        return cls(**values)

    def disturbance_mapping(self) -> dict[str, Any]:
        """What a run needs (no controller list, run count or corridor): the run parameters.

        Leaving them out keeps a run's identity, so adding draws or controllers, or changing
        the corridor, reuses the finished runs.
        """
        data = self.to_mapping()
        for name in ("controllers", "runs", "corridor"):
            data.pop(name)
        return data

    @property
    def is_nominal(self) -> bool:
        """True when nothing disturbs the nominal loop (still water, exact model and sensors,
        ideal jets)."""
        return (self.current == 0.0 and self.uncertainty == 0.0 and self.position_noise == 0.0
                and self.attitude_noise == 0.0 and self.delay == 0
                and math.isinf(self.thrust_limit) and self.thrust_lag == 0.0)

    def options(self) -> Any:
        """The :class:`~uuvkit.simulation.SimulationOptions` of every run."""
        from uuvkit.simulation import SimulationOptions

        return SimulationOptions(thrust_limit=self.thrust_limit, thrust_lag=self.thrust_lag,
                                 saturation=self.saturation,  # type: ignore[arg-type]
                                 measurement_delay=self.delay, anti_windup=self.anti_windup)


def _check_number(value: Any, name: str, *, minimum: float, strict: bool = False) -> None:
    validation.real(value, name, ParameterError, low=minimum, low_open=strict)


# --------------------------------------------------------------------------- one draw


@dataclass(frozen=True, kw_only=True)
class Disturbance:
    """One draw's sea, vehicle and sensors (the same for every controller).

    Attributes
    ----------
    heading
        Direction of the mean current, rad from world x towards y.
    current
        (N, 3) world current at the reference's instants, m/s.
    factors
        The model-error factors (:class:`uuvkit.vehicle.uncertainty.ParameterFactors`).
    noise
        (N, 6) measurement noise on [x, y, z, roll, pitch, yaw], m and rad.
    """

    heading: float
    current: FloatArray
    factors: Any
    noise: FloatArray = field(repr=False)


def draw_disturbance(setup: RobustnessSetup, draw: int, t: FloatArray) -> Disturbance:
    """The disturbances of draw ``draw`` on the time grid ``t`` (N,), s.

    Three independent streams spawned from ``SeedSequence(setup.seed, spawn_key=(draw,))``
    feed the current, the model error and the noise, so e.g. a study with more noise meets the
    same currents and vehicles.
    """
    from uuvkit.simulation.closed_loop import SensorNoise
    from uuvkit.vehicle.current import CurrentModel
    from uuvkit.vehicle.uncertainty import ParameterFactors

    validation.integer(draw, "draw", ParameterError, low=0)
    streams = np.random.SeedSequence(setup.seed, spawn_key=(draw,)).spawn(3)
    current_rng, model_rng, noise_rng = (np.random.default_rng(s) for s in streams)
    heading = float(current_rng.uniform(0.0, 2.0 * math.pi))
    current = CurrentModel.horizontal(setup.current, heading, variation=setup.current_variation,
                                      time_constant=setup.current_time_constant)
    return Disturbance(
        heading=heading,
        current=current.sample(t, current_rng),
        factors=ParameterFactors.draw(setup.uncertainty, model_rng),
        noise=SensorNoise(position=setup.position_noise,
                          attitude=setup.attitude_noise).sample(t.size, noise_rng),
    )


def _reference(knots: Any, setup: RobustnessSetup) -> Any:
    from uuvkit.guidance import path_reference
    from uuvkit.planning.spline import SplinePath
    from uuvkit.simulation.tuning import reference_for

    model = _nominal(setup)
    speed = model.params.cruise_speed if setup.speed is None else setup.speed
    return reference_for(path_reference(SplinePath(np.asarray(knots, dtype=float)), speed=speed,
                                        hold=setup.hold), model)


def _nominal(setup: RobustnessSetup) -> Any:
    from uuvkit import vehicle

    return vehicle.resolve_vehicle(setup.vehicle)


def run_metrics(result: Any) -> dict[str, float]:
    """J, RMS / max / final position error (m, whole run), impulse (N s), peak thrust (N)."""
    error = result.position_error()
    dt = result.reference.dt
    return {
        "J": result.J,
        "rms_error_m": float(np.sqrt(np.mean(error**2))),
        "max_error_m": float(np.max(error)),
        "final_error_m": float(error[-1]),
        "impulse_Ns": float(np.sum(np.abs(result.thrusts)) * dt),
        "peak_thrust_N": float(np.max(np.abs(result.thrusts))),
    }


def _prepare(params: Mapping[str, Any]) -> tuple[RobustnessSetup, Any, Disturbance]:
    setup = RobustnessSetup.from_mapping(params["setup"])
    reference = _reference(params["knots"], setup)
    return setup, reference, draw_disturbance(setup, int(params["draw"]), reference.t)


def _simulate(controller: str, setup: RobustnessSetup, reference: Any,
              disturbance: Disturbance) -> Any:
    from uuvkit import vehicle
    from uuvkit.simulation import simulate
    from uuvkit.simulation.tuning import shipped_params

    nominal = _nominal(setup)
    true_model = (nominal if setup.uncertainty == 0.0
                  else vehicle.VehicleModel(disturbance.factors.apply(nominal.params)))
    return simulate(true_model, shipped_params(controller, nominal), reference,
                    options=setup.options(),
                    current=disturbance.current, measurement_noise=disturbance.noise,
                    nominal_vehicle=nominal)


def simulate_draw(params: Mapping[str, Any]) -> tuple[Any, Disturbance]:
    """The closed loop of one run (controller, draw, disturbances, knots): (result, draw).

    The controller keeps its shipped tuning and the allocation the nominal vehicle
    (``setup.vehicle``); the simulated vehicle carries the draw's model error. Raises
    :class:`~uuvkit.errors.SimulationDiverged` like :func:`uuvkit.simulation.simulate`.
    """
    setup, reference, disturbance = _prepare(params)
    return _simulate(params["controller"], setup, reference, disturbance), disturbance


def robustness_run(params: Mapping[str, Any], seed: int, index: int) -> dict[str, Any]:
    """Run function for the runner: one controller on one draw (the runner's seed is unused:
    the draw's disturbances derive from the study seed and the draw index)."""
    from uuvkit.errors import SimulationDiverged

    setup, reference, disturbance = _prepare(params)
    sea = {"heading_rad": disturbance.heading,
           "mean_current_mps": float(np.mean(np.linalg.norm(disturbance.current, axis=1))),
           "factors": disturbance.factors.to_mapping()}
    try:
        result = _simulate(params["controller"], setup, reference, disturbance)
    except SimulationDiverged as exc:
        return {"diverged": True, "diverged_at_s": getattr(exc, "time", None),
                "message": str(exc), **sea}
    return {"diverged": False, **run_metrics(result), **sea, "wall_time_s": result.wall_time_s}


def robustness_params(setup: RobustnessSetup, knots: Any) -> list[dict[str, Any]]:
    """One parameter dict per run: draws x controllers."""
    knot_list = np.asarray(knots, dtype=float).tolist()
    disturbances = setup.disturbance_mapping()
    return [{"controller": name, "draw": draw, "setup": disturbances, "knots": knot_list}
            for draw in range(setup.runs) for name in setup.controllers]


# --------------------------------------------------------------------------- tables


def _quantiles(values: Sequence[float]) -> tuple[float | None, float | None, float | None]:
    if not values:
        return None, None, None
    q = np.quantile(np.asarray(values, dtype=float), [0.1, 0.5, 0.9])
    return float(q[0]), float(q[1]), float(q[2])


def robustness_rows(records: Sequence[Mapping[str, Any]], *, corridor: float,
                    controllers: Sequence[str] = CONTROLLERS) -> list[dict[str, Any]]:
    """Per controller: the distribution of J, errors and impulse, and the corridor fraction.

    ``best_J_fraction`` is the fraction of the draws (run by every listed controller) on which
    this controller had the lowest J (paired comparison; a diverged run never wins).
    """
    ok = [r for r in records if r.get("status") == "ok"]
    by_draw: dict[int, dict[str, float]] = {}
    for r in ok:
        if not r["result"]["diverged"]:
            by_draw.setdefault(int(r["params"]["draw"]), {})[r["params"]["controller"]] = \
                r["result"]["J"]
    pairs = {(int(r["params"]["draw"]), r["params"]["controller"]) for r in ok}
    present = [c for c in controllers if any(name == c for _, name in pairs)]
    complete = [d for d in sorted({d for d, _ in pairs})
                if all((d, c) in pairs for c in present)]
    rows = []
    for name in present:
        runs = [r["result"] for r in ok if r["params"]["controller"] == name]
        fine = [x for x in runs if not x["diverged"]]
        j10, j50, j90 = _quantiles([x["J"] for x in fine])
        _, rms50, rms90 = _quantiles([x["rms_error_m"] for x in fine])
        _, max50, max90 = _quantiles([x["max_error_m"] for x in fine])
        _, imp50, _ = _quantiles([x["impulse_Ns"] for x in fine])
        inside = sum(1 for x in fine if x["max_error_m"] <= corridor)
        wins = sum(1 for d in complete if by_draw.get(d, {})
                   and min(by_draw[d], key=lambda c: by_draw[d][c]) == name)
        rows.append({
            "controller": name, "runs": len(runs), "diverged": len(runs) - len(fine),
            "J_p10": j10, "J_median": j50, "J_p90": j90,
            "J_mean": float(np.mean([x["J"] for x in fine])) if fine else None,
            "rms_error_median_m": rms50, "rms_error_p90_m": rms90,
            "max_error_median_m": max50, "max_error_p90_m": max90,
            "max_error_worst_m": max((x["max_error_m"] for x in fine), default=None),
            "impulse_median_Ns": imp50,
            "in_corridor_fraction": inside / len(runs) if runs else None,
            "best_J_fraction": wins / len(complete) if complete else None,
        })
    return rows


def metric_groups(records: Sequence[Mapping[str, Any]], metric: str,
                  controllers: Sequence[str] = CONTROLLERS) -> dict[str, FloatArray]:
    """Per controller, the values of ``metric`` over its non-diverged runs (box plots)."""
    groups: dict[str, FloatArray] = {}
    for name in controllers:
        values = [r["result"][metric] for r in records if r.get("status") == "ok"
                  and r["params"]["controller"] == name and not r["result"]["diverged"]]
        if values:
            groups[name] = np.asarray(values, dtype=float)
    return groups


def run_robustness(out: Path, *, setup: RobustnessSetup, knots: Any,
                   execution: Any) -> dict[str, Any]:
    """Run the study into ``out``: ``robustness.csv/.md``, ``runs.csv`` and ``robustness.json``
    (setup and rows). Returns the rows, the records and the setup (as its mapping); the box
    plots are drawn from them by :func:`uuvkit.report.robustness.robustness_figures`.

    ``execution`` is a :class:`uuvkit.experiments.paper_runs.Execution`; its ``seed`` is the
    runner's master seed, and ``setup.seed`` the disturbances'.
    """
    from uuvkit.experiments import records_table, table_csv
    from uuvkit.experiments.tables import write_table
    from uuvkit.io import atomic_write_json, atomic_write_text

    out = Path(out)
    result = execution.run(EXPERIMENT, robustness_run, robustness_params(setup, knots), out)
    records = [r for r in result.records if r.get("status") == "ok"]
    atomic_write_text(out / "runs.csv", table_csv(records_table(result.records)))
    rows = robustness_rows(records, corridor=setup.corridor, controllers=setup.controllers)
    write_table(rows, out, EXPERIMENT, title="Robustness: each controller over random seas",
                note=describe(setup))
    atomic_write_json(out / "robustness.json", {
        "format": "uuvkit.robustness", "version": 1, "setup": setup.to_mapping(),
        "knots": np.asarray(knots, dtype=float).tolist(), "rows": rows,
        "channels_off": list(_nominal(setup).authority.off_axes),
        "description": describe(setup)})
    return {"rows": rows, "records": records, "failed": result.failed,
            "setup": setup.to_mapping()}


def describe(setup: RobustnessSetup) -> str:
    """One paragraph saying what the study did."""
    limit = ("none" if math.isinf(setup.thrust_limit) else f"{setup.thrust_limit:g} N per jet "
             f"({setup.saturation})")
    return (f"{setup.vehicle}; {setup.runs} draws per controller (study seed {setup.seed}); "
            "the same draw gives "
            f"every controller the same disturbances. Current: mean {setup.current:g} m/s "
            f"towards a random horizontal heading, Gauss-Markov variation "
            f"{setup.current_variation:g} x the mean speed per axis, time constant "
            f"{setup.current_time_constant:g} s. Model error: mass, volume, added mass and "
            f"damping uniform within +-{100 * setup.uncertainty:g} %. Sensor noise: "
            f"{setup.position_noise:g} m (position), {setup.attitude_noise:g} rad (attitude); "
            f"delay {setup.delay} samples. Jet limit: {limit}; lag {setup.thrust_lag:g} s; "
            f"the PID's integral {'held' if setup.anti_windup else 'not held'} at the "
            "limits. "
            f"Errors over the whole run; corridor {setup.corridor:g} m; impulse = integral of "
            "sum |F_i| dt (N s).")


__all__ = [
    "CONTROLLERS",
    "EXPERIMENT",
    "Disturbance",
    "RobustnessSetup",
    "describe",
    "draw_disturbance",
    "metric_groups",
    "robustness_params",
    "robustness_rows",
    "robustness_run",
    "run_metrics",
    "run_robustness",
    "simulate_draw",
]
