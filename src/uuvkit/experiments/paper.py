"""The paper's experiments as run functions for the one runner, and the tables built from them.

- Table 6 / Fig. 14: every environment x optimiser, seeded runs (:func:`table6_run`); each
  run's parameters hold the optimiser's full options, so a report reads the settings a run
  used from its record, and ICA runs record the number of empires per decade.
- Table 4 / Fig. 13: Nelder-Mead tuning of each controller family (:func:`table4_run`).
- Table 7 / Figs. 15-21: each controller tracking each environment's ICA path (:func:`table7_run`).

Run functions are top level so worker processes (local or Dask) can import them; each returns
a JSON-able dict. Table builders read only the runner's records.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from uuvkit.errors import ParameterError
from uuvkit.optimize import PAPER_ALGORITHMS, Budget

ENVIRONMENTS = ("open-water", "two-cylinders", "holed-wall")
ALGORITHMS = PAPER_ALGORITHMS  # the registry's (uuvkit.optimize): ica, pso, abc
CONTROLLERS = ("pid", "t1", "it2")
#: Most seeded runs per environment and algorithm (the paper has 25; 10 000 take days).
MAX_RUNS = 10_000
#: PR counts runs whose cost is within this fraction of the best cost of the environment.
PR_TOLERANCE = 0.10

#: The paper's own numbers (as printed in its tables and text).
PAPER_TABLE4 = {"pid": (6.1819, 2.7495), "t1": (0.9712, 0.8685), "it2": (0.9694, 0.8208)}
PAPER_TABLE7 = {"pid": (0.014, 0.514, 0.612), "t1": (0.009, 0.331, 0.452),
                "it2": (0.007, 0.205, 0.331)}
#: ICA's mean cost below PSO's and ABC's, % (Table 6 text).
PAPER_TABLE6_MEAN_GAIN = {"open-water": (1.0, 0.2), "two-cylinders": (2.1, 2.9),
                          "holed-wall": (10.8, 11.6)}
PAPER_CONVERGENCE = {"open-water": 100, "two-cylinders": 150, "holed-wall": 250}
#: nop of eq. 63-66 (not stated in the paper) and n of eq. 59-61 (the paper's 5).
DEFAULT_SAMPLES, DEFAULT_CONTROL_POINTS = 100, 5
#: The vehicle of Table 7 (the paper's).
DEFAULT_VEHICLE = "mUUV-WJ-1"


# --------------------------------------------------------------------------- Table 6
def algorithm_options(algorithm: str, *, population: int | None = None,
                      variant: str | None = None) -> Any:
    """The options object a Table 6 run of ``algorithm`` uses: the registry's defaults with
    ``population`` (None: the default), or for ICA the named ``variant`` of
    :meth:`uuvkit.optimize.ICAOptions.variant` (None: the paper's eq. 72-81)."""
    from uuvkit.errors import ParameterError
    from uuvkit.optimize import ICAOptions
    from uuvkit.optimize.dispatch import lookup

    entry = lookup(algorithm)
    if variant is None:
        return entry.default_options(population)
    if algorithm != "ica":
        raise ParameterError(f"only ICA has variants, got algorithm {algorithm!r}",
                             field="variant")
    options = ICAOptions.variant(variant)
    return options if population is None else options.with_population(population)


def stored_options(params: Mapping[str, Any]) -> Any:
    """The options object of a Table 6 run, rebuilt from its stored parameters (older records
    without ``options``: the defaults with the stored population)."""
    from uuvkit.optimize.dispatch import lookup

    if params.get("options") is None:
        return algorithm_options(params["algorithm"], population=params.get("population"),
                                 variant=params.get("variant"))
    return lookup(params["algorithm"]).options(**params["options"])


def table6_run(params: Mapping[str, Any], seed: int, index: int) -> dict[str, Any]:
    """One optimiser run on one environment (the paper's cost, eq. 63-67), with the options
    stored in ``params`` (:func:`stored_options`)."""
    from uuvkit.planning import plan

    result = plan(params["scene"], algorithm=params["algorithm"],
                  budget=Budget(max_iterations=params["iterations"]),
                  options=stored_options(params),
                  samples=params.get("samples", DEFAULT_SAMPLES),
                  control_points=params.get("control_points", DEFAULT_CONTROL_POINTS),
                  seed=seed)
    empires = result.empires_history
    return {
        "cost": result.cost,
        "length": result.length,
        "collision_free": result.collision_free,
        "measured_min_margin_m": result.certification.measured_min_margin_m,
        "nfev": result.nfev,
        "nit": result.iterations,
        "wall_time_s": result.wall_time_s,
        "knots": result.knots.tolist(),
        "history": result.history.tolist(),
        "empires_history": None if empires is None else [int(k) for k in empires],
    }


def table6_params(*, runs: int, iterations: int, population: int | None = None,
                  environments: Sequence[str] = ENVIRONMENTS,
                  algorithms: Sequence[str] = ALGORITHMS, variant: str | None = None,
                  samples: int = DEFAULT_SAMPLES,
                  control_points: int = DEFAULT_CONTROL_POINTS) -> list[dict[str, Any]]:
    """Parameter dicts of Table 6: ``runs`` repeats of every environment x algorithm.

    Each holds the algorithm's full options (``options``, from :func:`algorithm_options`),
    the ICA ``variant`` (None: the paper's), nop (``samples``) and n (``control_points``).
    """
    from dataclasses import asdict

    if isinstance(runs, bool) or not isinstance(runs, int) or not 1 <= runs <= MAX_RUNS:
        # the parameter list is built whole: 1e9 runs asked for 7.6 GB before anything ran
        raise ParameterError(f"must be an integer from 1 to {MAX_RUNS}, got {runs!r}",
                             field="runs")
    options = {alg: asdict(algorithm_options(alg, population=population, variant=variant))
               for alg in algorithms}
    return [{"scene": env, "algorithm": alg, "iterations": iterations, "population": population,
             "variant": variant, "options": dict(options[alg]), "samples": samples,
             "control_points": control_points}
            for env in environments for alg in algorithms for _ in range(runs)]


def within_tolerance(costs: Any, best: float, tolerance: float = PR_TOLERANCE) -> Any:
    """Which ``costs`` are within ``tolerance`` of ``best`` (``c <= best + tolerance |best|``,
    so a negative best works too); NaN is never within."""
    costs = np.asarray(costs, dtype=float)
    with np.errstate(invalid="ignore"):
        return costs <= best + tolerance * abs(best)


def table6_rows(records: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Table 6: best, mean, std, worst, PR, time and evaluations per environment x algorithm.

    PR is the fraction of an algorithm's runs whose cost is within :data:`PR_TOLERANCE` of
    the lowest cost any algorithm reached in that environment (:func:`within_tolerance`).
    A run whose cost is NaN counts in ``runs`` and against PR; best and worst are over the
    finite costs (NaN when there are none), and ``finite_runs`` says how many. ``mean`` and
    ``std`` are the paper's, over the collision-free runs (NaN when none is), with
    ``colliding_runs`` counting the others; ``mean_all_runs`` is over every finite cost.
    """
    ok = [r for r in records if r.get("status") == "ok"]
    rows = []
    for env in _ordered({r["params"]["scene"] for r in ok}, ENVIRONMENTS):
        in_env = [r for r in ok if r["params"]["scene"] == env]
        every = np.array([r["result"]["cost"] for r in in_env], dtype=float)
        global_best = float(np.min(every[np.isfinite(every)])) if np.isfinite(every).any() \
            else math.nan
        for alg in _ordered({r["params"]["algorithm"] for r in in_env}, ALGORITHMS):
            res = [r["result"] for r in in_env if r["params"]["algorithm"] == alg]
            costs = np.array([x["cost"] for x in res], dtype=float)
            finite = costs[np.isfinite(costs)]
            free = np.array([bool(x["collision_free"]) for x in res])
            clean = costs[free & np.isfinite(costs)]
            rows.append({
                "environment": env,
                "algorithm": alg,
                "runs": len(res),
                "finite_runs": int(finite.size),
                "colliding_runs": int(np.sum(~free)),
                "best": float(finite.min()) if finite.size else math.nan,
                # the paper's mean: over the collision-free paths (a colliding run's cost
                # holds the 1e10 penalty, which would swamp every average)
                "mean": float(clean.mean()) if clean.size else math.nan,
                "mean_all_runs": float(finite.mean()) if finite.size else math.nan,
                "std": float(clean.std(ddof=1)) if clean.size > 1 else 0.0,
                "worst": float(finite.max()) if finite.size else math.nan,
                "PR": float(np.mean(within_tolerance(costs, global_best))),
                "collision_free_fraction": float(np.mean([x["collision_free"] for x in res])),
                "mean_length_m": float(np.mean([x["length"] for x in res])),
                "mean_wall_time_s": float(np.mean([x["wall_time_s"] for x in res])),
                "evaluations_per_run": float(np.mean([x["nfev"] for x in res])),
            })
    return rows


def convergence_curves(records: Sequence[Mapping[str, Any]], env: str) -> dict[str, dict[str, Any]]:
    """Fig. 14 for one environment: per algorithm, the median and the best run's history
    (the best run: the lowest finite cost; histories cut to the shortest run's length)."""
    out: dict[str, dict[str, Any]] = {}
    for alg in ALGORITHMS:
        runs = [r["result"] for r in records if r.get("status") == "ok"
                and r["params"]["scene"] == env and r["params"]["algorithm"] == alg
                and r["result"].get("history")]
        if not runs:
            continue
        length = min(len(x["history"]) for x in runs)
        histories = np.array([x["history"][:length] for x in runs], dtype=float)
        costs = np.array([x["cost"] for x in runs], dtype=float)
        best = int(np.nanargmin(costs)) if np.isfinite(costs).any() else 0
        out[alg] = {"median": np.median(histories, axis=0), "best": histories[best]}
    return out


def empires_curves(records: Sequence[Mapping[str, Any]], env: str) -> dict[str, Any] | None:
    """The number of empires per decade of the ICA runs in ``env``: ``median``, ``low`` and
    ``high`` (min and max over runs) per decade, ``runs``, and ``decade_one_empire``: per
    run, the first decade with a single empire left (None if never). None without ICA runs
    that recorded it."""
    histories = [r["result"]["empires_history"] for r in records if r.get("status") == "ok"
                 and r["params"]["scene"] == env and r["params"]["algorithm"] == "ica"
                 and r["result"].get("empires_history")]
    if not histories:
        return None
    length = min(len(h) for h in histories)
    table = np.array([h[:length] for h in histories], dtype=float)
    first_one = [next((k for k, n in enumerate(h) if n <= 1), None) for h in histories]
    return {"median": np.median(table, axis=0), "low": table.min(axis=0),
            "high": table.max(axis=0), "runs": len(histories), "decade_one_empire": first_one}


def iterations_to_converge(history: Sequence[float], *, rtol: float = 1e-3) -> int:
    """First iteration (0-based index into ``history``) from which the best cost so far is
    within ``rtol`` of the run's final best, ``|h - h_final| <= rtol |h_final|``.

    ``history`` is a running best (non-increasing); a NaN entry is never within.

    Raises
    ------
    InvalidInputError
        An empty history or a final value that is not finite.
    """
    from uuvkit.errors import InvalidInputError

    h = np.asarray(history, dtype=float)
    if h.ndim != 1 or h.size == 0:
        raise InvalidInputError("must be a non-empty list of costs", field="history")
    final = h[-1]
    if not np.isfinite(final):
        raise InvalidInputError(f"final cost must be finite, got {final}", field="history")
    with np.errstate(invalid="ignore"):
        inside = np.abs(h - final) <= rtol * abs(final)
    # from the first index after the last one outside (the history is a running best)
    outside = np.nonzero(~inside)[0]
    return 0 if outside.size == 0 else int(outside[-1] + 1)


def best_knots(records: Sequence[Mapping[str, Any]], env: str, algorithm: str = "ica") -> Any:
    """Knots of the lowest-cost run of ``algorithm`` in ``env`` (the paths of Fig. 15).

    Raises
    ------
    ValueError
        No finished run of ``algorithm`` in ``env`` with a finite cost.
    """
    runs = [r for r in records if r.get("status") == "ok" and r["params"]["scene"] == env
            and r["params"]["algorithm"] == algorithm and math.isfinite(r["result"]["cost"])]
    if not runs:
        raise ValueError(f"no finished {algorithm} run with a finite cost in {env}")
    return min(runs, key=lambda r: r["result"]["cost"])["result"]["knots"]


# --------------------------------------------------------------------------- Table 4
def table4_run(params: Mapping[str, Any], seed: int, index: int) -> dict[str, Any]:
    """Nelder-Mead tuning of one controller family (deterministic: the seed is unused)."""
    from uuvkit.simulation.closed_loop import SimulationOptions
    from uuvkit.simulation.tuning import TuningSetup, params_document, tune

    # records from before the anti-windup option ran with it on (the library's default)
    options = SimulationOptions(anti_windup=bool(params.get("anti_windup", True)))
    setup = TuningSetup(evaluations=int(params["evaluations"]), options=options)
    result = tune(params["controller"], setup=setup)
    return {"initial_J": result.initial_J, "J": result.J, "nfev": result.nfev,
            "wall_time_s": result.wall_time_s, "history": result.history.tolist(),
            "document": params_document(result, setup)}


def table4_rows(records: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Table 4: initial and optimal J per controller, beside the paper's."""
    rows = []
    for r in sorted((r for r in records if r.get("status") == "ok"),
                    key=lambda r: CONTROLLERS.index(r["params"]["controller"])):
        name = r["params"]["controller"]
        paper_initial, paper_optimal = PAPER_TABLE4[name]
        res = r["result"]
        rows.append({"controller": name, "initial_J": res["initial_J"], "optimal_J": res["J"],
                     "reduction_pct": 100.0 * (1.0 - res["J"] / res["initial_J"]),
                     "paper_initial_J": paper_initial, "paper_optimal_J": paper_optimal,
                     "paper_reduction_pct": 100.0 * (1.0 - paper_optimal / paper_initial),
                     "evaluations": res["nfev"], "wall_time_s": res["wall_time_s"]})
    return rows


# --------------------------------------------------------------------------- Table 7
def table7_settings(*, vehicle: str = DEFAULT_VEHICLE, speed: float | None = None,
                    sample_time: float | None = None, hold: float | None = None,
                    max_yaw_rate: float | None = None, substeps: int = 1,
                    anti_windup: bool = True) -> dict[str, Any]:
    """The tracking settings a Table 7 run stores in its parameters (None: the library's
    default): vehicle preset, cruise speed V_d (m/s), controller sample time T_c (s), time
    held at the goal (s), the guidance's yaw-rate limit (rad/s), RK4 steps per sample and
    whether the PID's integral is held at the thrust limits (docs/controllers.md)."""
    from uuvkit.guidance.path import DEFAULT_MAX_YAW_RATE, DEFAULT_SAMPLE_TIME, DEFAULT_SPEED
    from uuvkit.simulation.tracking import DEFAULT_HOLD

    return {"vehicle": vehicle,
            "speed": DEFAULT_SPEED if speed is None else float(speed),
            "sample_time": DEFAULT_SAMPLE_TIME if sample_time is None else float(sample_time),
            "hold": DEFAULT_HOLD if hold is None else float(hold),
            "max_yaw_rate": DEFAULT_MAX_YAW_RATE if max_yaw_rate is None
            else float(max_yaw_rate),
            "substeps": int(substeps), "anti_windup": bool(anti_windup)}


def table7_run(params: Mapping[str, Any], seed: int, index: int) -> dict[str, Any]:
    """One controller tracking one planned path (deterministic: the seed is unused), with the
    tracking settings stored in ``params`` (:func:`table7_settings`; defaults when absent)."""
    from uuvkit import vehicle
    from uuvkit.guidance import path_reference
    from uuvkit.planning.spline import SplinePath
    from uuvkit.simulation.closed_loop import SimulationOptions, simulate
    from uuvkit.simulation.tuning import params_type, shipped_params

    name = params["controller"]
    controller = (params_type(name).from_mapping(params["controller_params"])
                  if params.get("controller_params") else shipped_params(name))
    settings = {**table7_settings(), **{k: params[k] for k in table7_settings() if k in params}}
    reference = path_reference(SplinePath(np.asarray(params["knots"], dtype=float)),
                               speed=settings["speed"], sample_time=settings["sample_time"],
                               hold=settings["hold"], max_yaw_rate=settings["max_yaw_rate"])
    res = simulate(vehicle.preset(settings["vehicle"]), controller, reference,
                   options=SimulationOptions(substeps=settings["substeps"],
                                             anti_windup=bool(settings["anti_windup"])))
    every = max(1, int(round(0.1 / res.reference.dt)))  # keep 10 Hz series for the figures
    return {**res.summary(),
            "series": {"t": res.t[::every].tolist(),
                       "desired": res.reference.pose()[::every].tolist(),
                       "states": res.states[::every, :6].tolist(),
                       "thrusts": res.thrusts[::every].tolist()}}


def table7_rows(records: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Table 7: J per controller and environment, beside the paper's, with force figures."""
    ok = [r for r in records if r.get("status") == "ok"]
    rows = []
    for env in _ordered({r["params"]["scene"] for r in ok}, ENVIRONMENTS):
        for name in CONTROLLERS:
            match = [r for r in ok if r["params"]["scene"] == env
                     and r["params"]["controller"] == name]
            if not match:
                continue
            res = match[0]["result"]
            env_index = ENVIRONMENTS.index(env) if env in ENVIRONMENTS else None
            rows.append({
                "environment": env, "controller": name, "J": res["J"],
                "paper_J": PAPER_TABLE7[name][env_index] if env_index is not None else None,
                "rms_position_error_m": res["rms_position_error_m"],
                "max_position_error_m": res["max_position_error_m"],
                "final_position_error_m": res["final_position_error_m"],
                "mean_abs_thrust_N": res["mean_abs_thrust_N"],
                "J_first_second": res.get("J_first_second"),
                "J_first_second_share": res.get("J_first_second_share"),
                "max_abs_thrust_N": res.get("max_abs_thrust_N"),
                "saturated_fraction": res.get("saturated_fraction"),
                "peak_yaw_rate_demand_rad_s": res.get("peak_yaw_rate_demand_rad_s"),
                "sim_time_s": res["sim_time_s"], "wall_time_s": res["wall_time_s"],
            })
    return rows


def _ordered(values: set[str], order: Sequence[str]) -> list[str]:
    return [v for v in order if v in values] + sorted(values - set(order))
