"""The paper's tables from records (uuvkit.experiments.paper): PR, iterations to converge and
the empires per decade against hand-computed values; the run functions use the options their
parameters store and record what the report reads."""

from __future__ import annotations

import math
from dataclasses import asdict

import numpy as np
import pytest

from uuvkit.errors import InvalidInputError, ParameterError
from uuvkit.experiments import paper
from uuvkit.optimize import ABCOptions, ICAOptions, PSOOptions


# --------------------------------------------------------------------------- convergence
@pytest.mark.parametrize(("history", "expected"), [
    ([10.0, 5.0, 2.0, 1.0005, 1.0], 3),   # |1.0005 - 1| = 5e-4 <= 1e-3
    ([10.0, 5.0, 2.0, 1.0011, 1.0], 4),   # 1.1e-3 > 1e-3: only the last
    ([3.0, 3.0, 3.0], 0),                 # converged from the start
    ([-5.0, -9.99, -10.0], 1),            # a negative final cost: |-9.99 + 10| = 0.01 <= 0.01
    ([math.nan, 2.0, 1.0005, 1.0], 2),    # NaN is never within
    ([5.0, 1.0, 3.0, 1.0], 3),            # not a running best: after the last excursion
    ([7.0], 0),
])
def test_iterations_to_converge_by_hand(history, expected) -> None:
    assert paper.iterations_to_converge(history, rtol=1e-3) == expected


def test_iterations_to_converge_tolerance_and_bad_histories() -> None:
    assert paper.iterations_to_converge([10.0, 1.04, 1.0], rtol=0.05) == 1
    assert paper.iterations_to_converge([10.0, 1.04, 1.0], rtol=0.03) == 2
    edge = 2.0**-10  # exact in binary: |h - final| == rtol |final| is within
    assert paper.iterations_to_converge([10.0, 1.0 + edge, 1.0], rtol=edge) == 1
    assert paper.iterations_to_converge([10.0, 1.0 + 2 * edge, 1.0], rtol=edge) == 2
    for bad in ([], [1.0, math.nan], [1.0, math.inf]):
        with pytest.raises(InvalidInputError):
            paper.iterations_to_converge(bad)


# --------------------------------------------------------------------------- Table 6 rows
def rec(env: str, alg: str, cost: float, *, status: str = "ok", **result) -> dict:
    return {"status": status, "params": {"scene": env, "algorithm": alg},
            "result": {"cost": cost, "collision_free": True, "length": cost, "wall_time_s": 1.0,
                       "nfev": 100, **result}}


def by(rows: list[dict], env: str, alg: str) -> dict:
    return next(r for r in rows if r["environment"] == env and r["algorithm"] == alg)


def test_pr_by_hand_with_the_edge_nan_and_failed_runs() -> None:
    env = "two-cylinders"
    records = [rec(env, "ica", c) for c in (10.0, 11.0, 12.0)]    # 11.0 = best + 10 %: within
    records += [rec(env, "pso", c) for c in (10.9, 11.1)]
    records += [rec(env, "abc", c) for c in (math.nan, 10.5)]
    records += [rec(env, "abc", 1.0, status="error")]             # a failed run is not a run
    rows = paper.table6_rows(records)
    ica, pso, abc = by(rows, env, "ica"), by(rows, env, "pso"), by(rows, env, "abc")
    assert ica["PR"] == pytest.approx(2 / 3) and pso["PR"] == 0.5 and abc["PR"] == 0.5
    assert (ica["best"], ica["mean"], ica["worst"]) == (10.0, 11.0, 12.0)
    assert ica["std"] == pytest.approx(1.0)  # sample standard deviation (ddof = 1)
    # the NaN run counts as a run (and against PR); the statistics are over the finite ones
    assert (abc["runs"], abc["finite_runs"], abc["best"], abc["mean"], abc["std"]) == (
        2, 1, 10.5, 10.5, 0.0)


def test_pr_is_per_environment_and_works_for_negative_costs() -> None:
    records = [rec("open-water", "ica", c) for c in (-10.0, -9.5, -8.9)]  # within: <= -9
    records += [rec("open-water", "pso", -9.0)]
    records += [rec("holed-wall", "ica", 100.0), rec("holed-wall", "pso", 50.0)]
    rows = paper.table6_rows(records)
    assert by(rows, "open-water", "ica")["PR"] == pytest.approx(2 / 3)
    assert by(rows, "open-water", "pso")["PR"] == 1.0  # exactly at the edge
    # env 3's best is its own (50), not env 1's
    assert by(rows, "holed-wall", "pso")["PR"] == 1.0 and by(rows, "holed-wall", "ica")["PR"] == 0
    assert [r["environment"] for r in rows] == ["open-water"] * 2 + ["holed-wall"] * 2


def test_an_environment_of_only_nan_costs() -> None:
    rows = paper.table6_rows([rec("open-water", "ica", math.nan)])
    assert rows[0]["PR"] == 0.0 and math.isnan(rows[0]["best"]) and rows[0]["finite_runs"] == 0
    with pytest.raises(ValueError, match="no finished ica run"):
        paper.best_knots([rec("open-water", "ica", math.nan, knots=[[0, 0, 0]])], "open-water")


def test_convergence_curves_take_the_best_finite_run() -> None:
    records = [rec("open-water", "ica", 9.0, history=[12.0, 10.0, 9.0]),
               rec("open-water", "ica", 11.0, history=[12.0, 11.0, 11.0, 11.0]),
               rec("open-water", "ica", math.nan, history=[12.0, 12.0, 12.0])]
    curves = paper.convergence_curves(records, "open-water")
    np.testing.assert_array_equal(curves["ica"]["best"], [12.0, 10.0, 9.0])
    np.testing.assert_array_equal(curves["ica"]["median"], [12.0, 11.0, 11.0])  # cut to 3
    assert set(curves) == {"ica"}


def test_empires_curves_by_hand() -> None:
    records = [rec("holed-wall", "ica", 1.0, empires_history=[10, 1, 1]),
               rec("holed-wall", "ica", 1.0, empires_history=[10, 3, 2, 2]),
               rec("holed-wall", "pso", 1.0, empires_history=None),
               rec("open-water", "ica", 1.0, empires_history=[10, 10, 10])]
    curves = paper.empires_curves(records, "holed-wall")
    np.testing.assert_array_equal(curves["median"], [10, 2, 1.5])
    np.testing.assert_array_equal(curves["low"], [10, 1, 1])
    np.testing.assert_array_equal(curves["high"], [10, 3, 2])
    assert curves["runs"] == 2 and curves["decade_one_empire"] == [1, None]
    assert paper.empires_curves(records, "two-cylinders") is None


# --------------------------------------------------------------------------- stored options
def test_table6_params_store_each_algorithms_full_options() -> None:
    params = paper.table6_params(runs=2, iterations=30, population=40)
    assert len(params) == 2 * 3 * 3
    ica = next(p for p in params if p["algorithm"] == "ica")
    assert ica["options"] == asdict(ICAOptions().with_population(40))
    assert paper.stored_options(ica) == ICAOptions(countries=40, imperialists=4)
    pso = next(p for p in params if p["algorithm"] == "pso")
    assert paper.stored_options(pso) == PSOOptions(particles=40)
    abc = next(p for p in params if p["algorithm"] == "abc")
    assert paper.stored_options(abc) == ABCOptions(food_sources=20)
    assert (ica["samples"], ica["control_points"], ica["variant"]) == (100, 5, None)
    # a record written before the options were stored: the defaults with its population
    assert paper.stored_options({"algorithm": "pso", "population": 30}) == PSOOptions(particles=30)


def test_the_variant_is_stored_and_only_ica_has_variants() -> None:
    params = paper.table6_params(runs=1, iterations=30, algorithms=("ica",), variant="original")
    assert {p["variant"] for p in params} == {"original"}
    assert paper.stored_options(params[0]) == ICAOptions.original()
    with pytest.raises(ParameterError) as info:
        paper.table6_params(runs=1, iterations=30, algorithms=("pso",), variant="original")
    assert info.value.field == "variant"


def test_table6_run_uses_its_stored_options_and_records_the_empires() -> None:
    [ica] = paper.table6_params(runs=1, iterations=6, population=20,
                                environments=("open-water",), algorithms=("ica",))
    result = paper.table6_run(ica, seed=3, index=0)
    empires = result["empires_history"]
    assert len(empires) == len(result["history"]) == 7  # the initial empires and 6 decades
    assert empires[0] == 2 and all(1 <= k <= 2 for k in empires)  # 20 countries: 2 empires
    assert all(a >= b for a, b in zip(empires, empires[1:], strict=False))
    # 20 countries, not the default 100: about 18 new colonies per decade
    assert result["nfev"] <= 20 + 6 * 20
    [pso] = paper.table6_params(runs=1, iterations=3, population=10,
                                environments=("open-water",), algorithms=("pso",))
    result = paper.table6_run(pso, seed=3, index=0)
    assert result["empires_history"] is None and result["nfev"] == 10 * 4


# --------------------------------------------------------------------------- Table 7
KNOTS = [[0.5, 0.5, -10.5], [1.5, 0.6, -10.5], [2.5, 0.5, -10.4]]


def test_table7_run_uses_its_stored_speed_and_reports_the_transient() -> None:
    base = {"scene": "open-water", "controller": "pid", "knots": KNOTS, "controller_params": None}
    slow = paper.table7_run({**base, **paper.table7_settings(speed=0.2, hold=1.0)}, 0, 0)
    fast = paper.table7_run({**base, **paper.table7_settings(speed=0.4, hold=1.0)}, 0, 0)
    from uuvkit.planning.spline import SplinePath

    length = SplinePath(np.asarray(KNOTS)).length
    # the reference lasts length / V_d + hold: the stored speed is the one used
    assert slow["sim_time_s"] == pytest.approx(length / 0.2 + 1.0, abs=0.011)
    assert fast["sim_time_s"] == pytest.approx(length / 0.4 + 1.0, abs=0.011)
    for res in (slow, fast):
        assert 0.0 <= res["J_first_second_share"] <= 1.0
        assert 0.0 < res["max_abs_thrust_N"] <= 3.0 + 1e-9  # the vehicle's 3 N jets
    rows = paper.table7_rows([{"status": "ok", "params": {**base, "speed": 0.2},
                               "result": slow}])
    for key in ("J_first_second", "J_first_second_share", "max_abs_thrust_N",
                "saturated_fraction", "peak_yaw_rate_demand_rad_s"):
        assert rows[0][key] == slow[key]
    assert rows[0]["paper_J"] == paper.PAPER_TABLE7["pid"][0]


def test_the_reproductions_anti_windup_switch_reaches_table4_table7_and_robustness() -> None:
    # a PID with a large surge integral asked for 1 m/s, which the 3 N jets cannot give: they
    # sit at their limits, and the plain and the held integral then give different J
    from dataclasses import replace

    from uuvkit import vehicle
    from uuvkit.control.params import PIDGains
    from uuvkit.experiments.robustness import RobustnessSetup, describe
    from uuvkit.guidance import path_reference
    from uuvkit.planning.spline import SplinePath
    from uuvkit.simulation.closed_loop import SimulationOptions, simulate
    from uuvkit.simulation.tuning import shipped_params

    model = vehicle.preset("mUUV-WJ-1")
    shipped = shipped_params("pid", model)
    windy = replace(shipped, surge=PIDGains(kp=shipped.surge.kp, ki=20.0, kd=shipped.surge.kd))
    base = {"scene": "open-water", "controller": "pid", "knots": KNOTS,
            "controller_params": windy.to_mapping()}
    runs = {held: paper.table7_run({**base, **paper.table7_settings(
        speed=1.0, hold=3.0, anti_windup=held)}, 0, 0) for held in (True, False)}
    reference = path_reference(SplinePath(np.asarray(KNOTS)), speed=1.0, hold=3.0)
    for held, run in runs.items():
        direct = simulate(model, windy, reference, options=SimulationOptions(anti_windup=held))
        assert run["J"] == pytest.approx(direct.summary()["J"], rel=1e-12)
        assert run["saturated_fraction"] > 0.0
    assert runs[True]["J"] < 0.98 * runs[False]["J"]  # the wound-up integral costs 4 %
    # the robustness study and Table 4's tuning run with the switch's option
    setup = RobustnessSetup(anti_windup=False)
    assert setup.options().anti_windup is False
    assert RobustnessSetup.from_mapping(setup.to_mapping()) == setup
    assert "integral not held" in describe(setup)
    with pytest.raises(ParameterError, match="anti_windup"):
        RobustnessSetup(anti_windup="no")  # type: ignore[arg-type]
    tuned = paper.table4_run({"controller": "pid", "evaluations": 1, "anti_windup": False},
                             0, 0)
    assert tuned["document"]["setup"]["anti_windup"] is False
