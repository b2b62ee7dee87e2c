"""The functions that decide the reproduction report's verdicts, on constructed inputs: each
threshold from both sides and at the edge, ties, NaN rows and a missing environment, and the
settling time against hand-computed values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uuvkit.experiments import paper
from uuvkit.report.document import Report, Verdict
from uuvkit.report.paper_report import (
    CONVERGENCE_SLACK,
    SETTLE_ERROR_M,
    SETTLE_TIME_S,
    STRAIGHT_TOLERANCE,
    add_choices,
    convergence_claims,
    convergence_verdict,
    ordering_verdict,
    path_claims,
    path_verdict,
    settling_time,
    settling_verdict,
    straight_line_m,
    table4_claims,
    table6_claims,
    table6_statement,
    table6_verdict,
    table7_claims,
)


# --------------------------------------------------------------------------- Table 6
def row6(env: str, alg: str, best: float, mean: float, pr: float) -> dict:
    return {"environment": env, "algorithm": alg, "best": best, "mean": mean, "PR": pr,
            "mean_length_m": mean, "collision_free_fraction": 1.0}


def rows6(env: str = "two-cylinders", **values: tuple[float, float, float]) -> list[dict]:
    base = {"ica": (10.0, 10.2, 1.0), "pso": (10.5, 10.9, 0.6), "abc": (10.7, 11.1, 0.4)}
    base.update(values)
    return [row6(env, alg, *v) for alg, v in base.items()]


def test_table6_ica_ahead_on_all_three_is_reproduced() -> None:
    verdict, evidence, note = table6_verdict(rows6(), "two-cylinders")
    assert verdict is True and note.startswith("best: yes; mean: yes; PR: yes")
    assert evidence["ica mean"] == 10.2 and evidence["pso PR"] == 0.6
    # our gap and the paper's (Table 6 text: 2.1 % below PSO, 2.9 % below ABC in env 2)
    assert evidence["ICA mean below pso (ours, %)"] == pytest.approx(100 * (1 - 10.2 / 10.9))
    assert evidence["ICA mean below abc (paper, %)"] == 2.9


@pytest.mark.parametrize(("change", "failed"), [
    ({"ica": (10.6, 10.2, 1.0)}, "best"),     # PSO's best is lower
    ({"ica": (10.0, 11.0, 1.0)}, "mean"),     # PSO's mean is lower
    ({"abc": (10.7, 11.1, 1.0 + 1e-12)}, "PR"),  # ABC's PR is (barely) higher
])
def test_table6_losing_any_one_of_the_three_is_not_reproduced(change, failed) -> None:
    verdict, _, note = table6_verdict(rows6(**change), "two-cylinders")
    assert verdict is False
    assert f"{failed}: no" in note and note.count(": no") == 1


def test_table6_an_equal_pr_counts_for_ica_but_costs_within_the_band_are_a_tie() -> None:
    equal_pr = rows6(ica=(10.0, 10.2, 0.6), pso=(10.5, 10.9, 0.6))
    assert table6_verdict(equal_pr, "two-cylinders")[0] is True
    # equal costs, and costs 0.4 % apart either way: decided by less than the 0.5 % band
    for factor in (1.0, 1.004, 1 / 1.004):
        tied = rows6(ica=(10.5, 10.9 * factor, 0.6), pso=(10.5, 10.9, 0.6))
        verdict, _, note = table6_verdict(tied, "two-cylinders")
        assert verdict is Verdict.TIE and "mean: tie" in note and "best: tie" in note
    # 0.6 % is past the band: decided
    assert table6_verdict(rows6(ica=(10.0, 10.9 * 1.006, 1.0), pso=(10.5, 10.9, 0.6)),
                          "two-cylinders")[0] is False
    assert table6_verdict(rows6(ica=(10.0, 10.9 / 1.006, 1.0), pso=(10.5, 10.9, 0.6)),
                          "two-cylinders")[0] is True


def test_table6_means_are_over_collision_free_runs_with_the_colliding_counted() -> None:
    rows = [{**r, "colliding_runs": 2 if r["algorithm"] == "ica" else 0} for r in rows6()]
    _, evidence, note = table6_verdict(rows, "two-cylinders")
    assert evidence["ica colliding runs (left out of the mean)"] == 2
    assert "collision-free" in note
    # table6_rows: a colliding run's 1e10 penalty never reaches the mean
    records = [{"status": "ok", "params": {"scene": "open-water", "algorithm": "ica"},
                "result": {"cost": c, "collision_free": free, "length": 9.5,
                           "wall_time_s": 1.0, "nfev": 10}}
               for c, free in ((9.5, True), (9.7, True), (1e10, False))]
    (row,) = paper.table6_rows(records)
    assert row["mean"] == pytest.approx(9.6) and row["colliding_runs"] == 1
    assert row["mean_all_runs"] > 1e9


def test_table6_missing_algorithm_environment_or_nan_is_no_data() -> None:
    without_abc = [r for r in rows6() if r["algorithm"] != "abc"]
    verdict, _, note = table6_verdict(without_abc, "two-cylinders")
    assert verdict is None and "abc" in note
    verdict, _, note = table6_verdict(rows6(), "holed-wall")  # no rows of env 3 at all
    assert verdict is None and "ica and pso and abc" in note
    verdict, evidence, note = table6_verdict(rows6(pso=(10.5, math.nan, 0.6)), "two-cylinders")
    assert verdict is None and "NaN" in note and math.isnan(evidence["pso mean"])


def test_table6_claims_keep_their_statement_and_show_the_variant_beside_the_verdict() -> None:
    report = Report("t")
    rows = rows6("open-water") + rows6("two-cylinders", ica=(10.0, 11.5, 0.2))
    variant_rows = rows6("open-water", ica=(9.0, 9.1, 1.0)) + rows6("two-cylinders")
    table6_claims(report, rows, variant_rows=variant_rows, variant="original")
    assert [c.statement for c in report.claims] == [table6_statement(e)
                                                    for e in paper.ENVIRONMENTS]
    env1, env2, env3 = report.claims
    assert env1.verdict is Verdict.REPRODUCED and env2.verdict is Verdict.NOT_REPRODUCED
    assert env3.verdict is Verdict.NO_DATA
    # the variant never changes the verdict; it is shown beside it
    assert env2.alternative is not None and env2.alternative.verdict is Verdict.REPRODUCED
    assert "'original'" in env2.alternative.label
    # numbers equal to the main claim's (the same PSO and ABC runs) are not repeated
    names = dict(env1.alternative.evidence)
    assert names["ica best"] == 9.0 and "pso best" not in names


# --------------------------------------------------------------------------- Fig. 14
def history(converged_at: int, length: int = 400, final: float = 10.0) -> list[float]:
    """A running best that enters 0.1 % of ``final`` exactly at index ``converged_at``."""
    h = np.full(length, final)
    h[:converged_at] = final * 1.01
    return h.tolist()


def records6(env: str, at: dict[str, int], cost: float = 10.0) -> list[dict]:
    return [{"status": "ok", "params": {"scene": env, "algorithm": alg},
             "result": {"cost": cost, "history": history(n, final=cost)}}
            for alg, n in at.items()]


def test_convergence_threshold_from_both_sides() -> None:
    limit = paper.PAPER_CONVERGENCE["open-water"]  # 100 iterations: reproduced up to 150
    edge = int(CONVERGENCE_SLACK * limit)
    on_time = records6("open-water", {"ica": 20, "pso": edge, "abc": 90})
    verdict, evidence, _ = convergence_verdict(on_time, "open-water")
    assert verdict is True
    assert evidence["pso best run: iterations to within 0.1 % of its final cost"] == edge
    late = records6("open-water", {"ica": 20, "pso": edge + 1, "abc": 90})
    assert convergence_verdict(late, "open-water")[0] is False


def test_convergence_uses_the_best_run_and_needs_all_three() -> None:
    records = records6("open-water", {"ica": 20, "pso": 50, "abc": 90})
    # a worse PSO run that converges late does not decide: the best run's history does
    records += [{"status": "ok", "params": {"scene": "open-water", "algorithm": "pso"},
                 "result": {"cost": 11.0, "history": history(399, final=11.0)}}]
    assert convergence_verdict(records, "open-water")[0] is True
    verdict, _, note = convergence_verdict(records6("open-water", {"ica": 20, "pso": 5}),
                                           "open-water")
    assert verdict is None and "abc" in note
    assert convergence_verdict(records, "holed-wall")[0] is None  # a missing environment


def test_convergence_claims_show_the_variant_with_the_same_pso_and_abc() -> None:
    report = Report("t")
    records = records6("open-water", {"ica": 300, "pso": 50, "abc": 90})
    variant = records6("open-water", {"ica": 40})
    convergence_claims(report, records, variant_records=variant, variant="rank")
    first = report.claims[0]
    assert first.verdict is Verdict.NOT_REPRODUCED
    assert first.alternative is not None and first.alternative.verdict is Verdict.REPRODUCED
    assert [c.verdict for c in report.claims[1:]] == [Verdict.NO_DATA] * 2


# --------------------------------------------------------------------------- Fig. 15a
def test_path_verdict_against_the_straight_line() -> None:
    from uuvkit.scene import preset

    scene = preset("open-water")
    start, goal = np.asarray(scene.start), np.asarray(scene.goal)
    assert straight_line_m() == pytest.approx(np.linalg.norm(goal - start)) == pytest.approx(9.5)
    straight = np.linspace(start, goal, 7)
    rows = rows6("open-water")
    verdict, evidence, _ = path_verdict(rows, {"open-water": straight})
    assert verdict is True and evidence["best ICA path length (m)"] == pytest.approx(9.5)
    # the table argument is used: the ICA row's mean length over its runs is in the evidence
    assert evidence["mean ICA path length over its runs (m)"] == 10.2
    # a detour whose length is 1.5 % over the line is not "almost straight" (tolerance 1 %)
    bump = straight.copy()
    for height in np.linspace(0.1, 1.5, 60):
        bump[3, 1] = start[1] + height
        verdict, evidence, _ = path_verdict(rows, {"open-water": bump})
        length = evidence["best ICA path length (m)"]
        assert verdict is (length <= 9.5 * (1 + STRAIGHT_TOLERANCE))
    assert length > 9.5 * (1 + STRAIGHT_TOLERANCE) and verdict is False
    assert path_verdict(rows, {})[0] is None


def test_path_claim_shows_the_variants_path() -> None:
    from uuvkit.scene import preset

    scene = preset("open-water")
    straight = np.linspace(scene.start, scene.goal, 7)
    bent = straight.copy()
    bent[3, 1] += 2.0
    report = Report("t")
    path_claims(report, rows6("open-water"), {"open-water": straight},
                variant_knots={"open-water": bent}, variant="original")
    claim = report.claims[0]
    assert claim.verdict is Verdict.REPRODUCED
    assert claim.alternative is not None and claim.alternative.verdict is Verdict.NOT_REPRODUCED


# --------------------------------------------------------------------------- Table 7
def series(t: list[float], errors: list[float]) -> dict:
    """A run whose position error (along x) is ``errors`` at times ``t``."""
    desired = np.zeros((len(t), 6))
    states = np.zeros((len(t), 6))
    states[:, 0] = errors
    return {"t": t, "desired": desired.tolist(), "states": states.tolist()}


@pytest.mark.parametrize(("errors", "expected"), [
    ([0.10, 0.06, 0.04, 0.06, 0.01], 0.4),        # last above at t = 0.3: settled from 0.4
    ([0.10, 0.04, 0.01, 0.01, 0.01], 0.1),
    ([0.01, 0.02, 0.03, 0.04, 0.01], 0.0),        # never above
    ([0.01, 0.02, 0.03, 0.04, 0.06], math.inf),   # above at the end: never settles
    ([0.10, SETTLE_ERROR_M, 0.01, 0.01, 0.01], 0.2),  # exactly at the threshold is not below
    ([0.01, math.nan, 0.01, 0.01, 0.01], 0.2),    # NaN is not below
])
def test_settling_time_by_hand(errors, expected) -> None:
    assert settling_time(series([0.0, 0.1, 0.2, 0.3, 0.4], errors)) == expected


def test_settling_time_uses_the_3d_position_error() -> None:
    s = series([0.0, 1.0, 2.0], [0.0, 0.0, 0.0])
    s["states"][1][:3] = [0.03, 0.03, 0.03]  # |e| = 0.052 m: above 5 cm, each axis below
    assert settling_time(s) == 2.0


def track_record(env: str, controller: str, settle: float) -> dict:
    t = np.round(np.arange(0.0, 6.0, 0.1), 10)
    errors = np.where(t < settle, 0.2, 0.0)
    return {"status": "ok", "params": {"scene": env, "controller": controller},
            "result": {"series": series(t.tolist(), errors.tolist())}}


def test_settling_verdict_threshold_from_both_sides() -> None:
    on_time = [track_record("open-water", "pid", SETTLE_TIME_S),
               track_record("open-water", "it2", 1.0)]
    verdict, evidence, _ = settling_verdict(on_time)
    assert verdict is True and evidence["env 1 pid: settling time (s)"] == SETTLE_TIME_S
    late = [*on_time, track_record("holed-wall", "t1", SETTLE_TIME_S + 0.1)]
    verdict, evidence, _ = settling_verdict(late)
    assert verdict is False and evidence["env 3 t1: settling time (s)"] == pytest.approx(3.1)
    failed = [{"status": "error", "params": {"scene": "open-water", "controller": "pid"}}]
    assert settling_verdict(failed)[0] is None


def row7(env: str, controller: str, J: float, *, first: float = 0.0,  # noqa: N803
         force: float = 1.0) -> dict:
    return {"environment": env, "controller": controller, "J": J, "J_first_second": first,
            "J_first_second_share": first / J if J else 0.0, "mean_abs_thrust_N": force}


def test_ordering_needs_every_controller_and_a_near_tie_is_a_tie() -> None:
    rows = [row7("two-cylinders", "pid", 0.5), row7("two-cylinders", "t1", 0.3),
            row7("two-cylinders", "it2", 0.2)]
    verdict, evidence, _ = ordering_verdict(rows, "two-cylinders", "J")
    assert verdict is True and evidence["pid J (paper)"] == 0.514
    tie = [*rows[:1], row7("two-cylinders", "t1", 0.2), rows[2]]
    verdict, _, note = ordering_verdict(tie, "two-cylinders", "J")
    assert verdict is Verdict.TIE and "IT2FLC vs T1FLC: tie" in note
    # 0.4 % apart: a tie; 0.6 % apart: decided (the 0.5 % band)
    near = [*rows[:1], row7("two-cylinders", "t1", 0.2 * 1.004), rows[2]]
    assert ordering_verdict(near, "two-cylinders", "J")[0] is Verdict.TIE
    apart = [*rows[:1], row7("two-cylinders", "t1", 0.2 * 1.006), rows[2]]
    assert ordering_verdict(apart, "two-cylinders", "J")[0] is True
    wrong = [*rows[:1], row7("two-cylinders", "t1", 0.2 / 1.006), rows[2]]
    assert ordering_verdict(wrong, "two-cylinders", "J")[0] is False
    swapped = [row7("two-cylinders", "pid", 0.25), *rows[1:]]
    assert ordering_verdict(swapped, "two-cylinders", "J")[0] is False
    verdict, _, note = ordering_verdict(rows[:2], "two-cylinders", "J")
    assert verdict is None and "it2" in note
    assert ordering_verdict(rows, "open-water", "J")[0] is None  # a missing environment
    nan = [row7("two-cylinders", "pid", math.nan), *rows[1:]]
    assert ordering_verdict(nan, "two-cylinders", "J")[0] is None


def test_ordering_says_when_the_first_second_decides_it() -> None:
    # PID's J is mostly its first second: without it, PID would be best
    rows = [row7("holed-wall", "pid", 0.5, first=0.45), row7("holed-wall", "t1", 0.3, first=0.01),
            row7("holed-wall", "it2", 0.2, first=0.01)]
    verdict, evidence, note = ordering_verdict(rows, "holed-wall", "J")
    assert verdict is True
    assert evidence["pid share of J from the first second"] == pytest.approx(0.9)
    assert evidence["pid J after the first second"] == pytest.approx(0.05)
    assert "does not hold without the first second" in note and "start transient" in note
    rows[0] = row7("holed-wall", "pid", 0.5, first=0.01)
    assert ordering_verdict(rows, "holed-wall", "J")[2].endswith(
        "; the ordering also holds without the first second")


def test_table7_claims_in_a_report() -> None:
    rows = [row7(env, c, j, force=f) for env in paper.ENVIRONMENTS[:2]
            for c, j, f in (("pid", 0.5, 1.0), ("t1", 0.3, 1.2), ("it2", 0.2, 0.9))]
    report = Report("t")
    table7_claims(report, rows, [track_record("open-water", "pid", 1.0)])
    verdicts = [c.verdict for c in report.claims]
    assert verdicts == ([Verdict.REPRODUCED] * 2 + [Verdict.NO_DATA]  # J in env 1, 2, 3
                        + [Verdict.NOT_REPRODUCED] * 2 + [Verdict.NO_DATA]  # force
                        + [Verdict.REPRODUCED])  # settling


# --------------------------------------------------------------------------- Table 4
def row4(controller: str, initial: float, optimal: float) -> dict:
    return {"controller": controller, "initial_J": initial, "optimal_J": optimal,
            "reduction_pct": 100 * (1 - optimal / initial), "paper_reduction_pct": 50.0}


def verdicts4(rows: list[dict]) -> list[Verdict]:
    report = Report("t")
    table4_claims(report, rows)
    return [c.verdict for c in report.claims]


def test_table4_lowering_and_ordering() -> None:
    ok = [row4("pid", 3.0, 1.0), row4("t1", 1.0, 0.5), row4("it2", 1.0, 0.4)]
    assert verdicts4(ok) == [Verdict.REPRODUCED] * 4
    same = [row4("pid", 3.0, 3.0), *ok[1:]]  # tuning that does not lower J
    assert verdicts4(same)[0] is Verdict.NOT_REPRODUCED
    tie = [ok[0], row4("t1", 1.0, 0.4), ok[2]]  # IT2 == T1: the ordering is strict
    assert verdicts4(tie)[3] is Verdict.NOT_REPRODUCED


def test_table4_missing_or_nan_is_no_data() -> None:
    ok = [row4("pid", 3.0, 1.0), row4("t1", 1.0, 0.5), row4("it2", 1.0, 0.4)]
    assert verdicts4(ok[:2]) == [Verdict.REPRODUCED, Verdict.REPRODUCED, Verdict.NO_DATA,
                                 Verdict.NO_DATA]
    nan = [ok[0], row4("t1", 1.0, math.nan), ok[2]]
    assert verdicts4(nan) == [Verdict.REPRODUCED, Verdict.NO_DATA, Verdict.REPRODUCED,
                              Verdict.NO_DATA]


# --------------------------------------------------------------------------- choices
def constructed_results(*, population: int | None, speed: float, sample_time: float,
                        variant: str | None = "original") -> dict:
    """Records as the runner stores them, for options other than the defaults."""
    records6 = [{"status": "ok", "params": p, "result": {"cost": 1.0}}
                for p in paper.table6_params(runs=2, iterations=77, population=population,
                                             environments=("two-cylinders",))]
    variant_records = [{"status": "ok", "params": p, "result": {"cost": 1.0}}
                       for p in paper.table6_params(runs=2, iterations=77, population=population,
                                                    environments=("two-cylinders",),
                                                    algorithms=("ica",), variant=variant)]
    settings = paper.table7_settings(speed=speed, sample_time=sample_time, substeps=2)
    records7 = [{"status": "ok", "params": {"scene": "two-cylinders", "controller": "pid",
                                            **settings}, "result": {}}]
    setup = {"duration_s": 33.0, "evaluations": 12}
    records4 = [{"status": "ok", "params": {"controller": "pid"},
                 "result": {"document": {"setup": setup}}}]
    return {"table6": {"records": records6}, "ica_variant": {"records": variant_records},
            "table7": {"records": records7}, "table4": {"records": records4}}


def test_choices_are_the_runs_settings(tmp_path) -> None:
    report = Report("t")
    add_choices(report, constructed_results(population=38, speed=0.35, sample_time=0.02))
    choices = {c.name: c.value for c in report.choices}
    assert choices["ICA parameters (Table 5 is lost)"].startswith("38 countries, 3 imperialists")
    assert "no revolution" in choices["ICA parameters (Table 5 is lost)"]
    assert choices["PSO parameters"].startswith("38 particles")
    assert "c1 = 2, c2 = 2" in choices["PSO parameters"]
    assert choices["ABC parameters"] == "19 food sources (38 bees), limit SN x d = 285"
    assert choices["runs and iterations (Table 6)"].startswith("2 runs x 77 iterations")
    assert choices["cruise speed V_d"] == "0.35 m/s"
    assert choices["controller sample time and integrator"].startswith(
        "50 Hz (T_c = 0.02 s), zero-order hold, RK4 with dt = 0.01 s")
    assert choices["tuning: duration_s"] == "33" and choices["tuning: evaluations"] == "12"
    variant = choices["ICA variant shown beside the ICA verdicts: 'original'"]
    assert "revolution 0.3 damped by 0.99 per decade" in variant
    assert "competition probability 0.11" in variant
    assert choices["jet thrust limit (mUUV-WJ-1)"].startswith("3 N per jet")
    # and they reach report.md
    text = report.write_markdown(tmp_path / "report.md").read_text()
    assert "`38 countries, 3 imperialists" in text and "`0.35 m/s`" in text


def test_choices_follow_a_changed_option() -> None:
    """Nothing is literal: the defaults give the defaults' values, other settings theirs."""
    def choices(**kw) -> dict[str, str]:
        report = Report("t")
        add_choices(report, constructed_results(**kw))
        return {c.name: c.value for c in report.choices}

    default = choices(population=None, speed=0.2, sample_time=0.01, variant="rank")
    assert default["ICA parameters (Table 5 is lost)"].startswith("100 countries, 10 imp")
    assert default["ABC parameters"].startswith("50 food sources (100 bees)")
    assert default["cruise speed V_d"] == "0.2 m/s"
    assert default["controller sample time and integrator"].startswith("100 Hz")
    assert "normalisation rank" in default["ICA variant shown beside the ICA verdicts: 'rank'"]
    assert default["samples of the path cost (nop) and control points (n)"] == "100 and 5"
    assert choices(population=60, speed=0.2, sample_time=0.01)[
        "PSO parameters"].startswith("60 particles")
