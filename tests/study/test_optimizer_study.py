"""The optimiser study: contenders and search spaces, tuning, tuned-settings file, runs."""

from __future__ import annotations

import json
import math
from dataclasses import asdict

import numpy as np
import pytest

from uuvkit.errors import InvalidInputError, ParameterError
from uuvkit.experiments import optimizer_study as ost
from uuvkit.io import atomic_write_json, read_json
from uuvkit.optimize import ICAOptions, PSOOptions, lookup
from uuvkit.optimize.testfunctions import sphere


@pytest.mark.parametrize("name", list(ost.CONTENDERS))
def test_every_contender_builds_valid_options_in_its_space(name):
    entry = ost.CONTENDERS[name]
    assert isinstance(entry.options(), lookup(entry.algorithm).options)
    for p in entry.space:
        if p.kind == "categorical":
            assert p.default in p.choices
        else:
            assert p.low <= p.default <= p.high, p.name
    for corner in ("low", "high"):
        values = {p.name: (p.choices[0] if p.kind == "categorical" else
                           (int(getattr(p, corner)) if p.kind == "int" else getattr(p, corner)))
                  for p in entry.space}
        options = entry.options(values)  # validated by the options' __post_init__
        assert isinstance(options, lookup(entry.algorithm).options)


def test_ica_defaults_are_the_variants_defaults():
    entry = ost.CONTENDERS["ica-paper"]
    tuned = entry.options(entry.defaults())
    assert tuned == ICAOptions.paper()
    assert ost.CONTENDERS["ica-rank"].options({"countries": 40}).normalisation == "rank"
    # 3 % of 20 countries rounds to 1 empire, never 0 and never all countries
    assert ost.CONTENDERS["ica-paper"].options({"countries": 20,
                                                "imperialist_share": 0.03}).imperialists == 1


def test_seeds_are_reproducible_and_training_disjoint_from_held_out():
    train = ost.seeds(7, 5, training=True)
    held = ost.seeds(7, 30, training=False)
    assert train == ost.seeds(7, 5, training=True)
    assert not set(train) & set(held)
    assert len(set(held)) == 30
    assert ost.seeds(8, 5, training=True) != train


def test_tuning_improves_a_contender_with_bad_defaults():
    """PSO whose default velocity clamp (0.001 of the range) cannot move the swarm."""
    bad = ost.Contender(
        name="pso-bad", algorithm="pso", title="PSO with a crippling clamp",
        space=(ost.Parameter(name="velocity_clamp", kind="float", low=0.001, high=0.5,
                             log=True, default=0.001),),
        base=lambda: PSOOptions(particles=20))

    def score(options):
        runs = [lookup("pso").run(sphere, ([-5.0] * 4, [5.0] * 4), options=options,
                                  budget=ost_budget(1000), seed=s).fun for s in (1, 2)]
        return float(np.mean(np.log(runs)))

    out = ost.tune(bad, score, trials=12, seed=3)
    assert out["scores"][0] == out["default_score"]
    assert out["score"] < out["default_score"] - 2.0  # e^2: more than 7 times lower cost
    assert out["values"]["velocity_clamp"] > 0.01
    assert out == ost.tune(bad, score, trials=12, seed=3)  # seeded TPE: the same trials


def ost_budget(n):
    from uuvkit.optimize import Budget

    return Budget(max_evaluations=n)


def _records():
    return [
        {"status": "ok", "params": {"contender": "pso-inertia", "cost": "paper"},
         "result": {"values": {"particles": 30}, "score": 2.0, "default_score": 2.5,
                    "options": asdict(PSOOptions(particles=30, velocity_clamp=0.1))}},
        {"status": "ok", "params": {"contender": "pso-constriction", "cost": "paper"},
         "result": {"values": {"particles": 40}, "score": 2.2, "default_score": 2.4,
                    "options": asdict(PSOOptions(particles=40, variant="constriction"))}},
        {"status": "ok", "params": {"contender": "de", "cost": "graded"},
         "result": {"values": {}, "score": 1.0, "default_score": 1.0,
                    "options": asdict(ost.CONTENDERS["de"].options())}},
    ]


def test_tuned_file_round_trips(tmp_path):
    document = ost.tuned_document(_records())
    assert document["chosen"]["paper"]["pso"] == "pso-inertia"  # the lower training score
    path = atomic_write_json(tmp_path / "tuned.json", document)
    assert read_json(path) == json.loads(json.dumps(document))
    assert ost.load_tuned(path, "pso") == PSOOptions(particles=30, velocity_clamp=0.1)
    # the dithered DE mutation comes back as a tuple, as DEOptions holds it
    assert ost.load_tuned(path, "de", "graded") == ost.CONTENDERS["de"].options()
    with pytest.raises(InvalidInputError, match="no tuned setting"):
        ost.load_tuned(path, "abc")
    with pytest.raises(InvalidInputError, match="not a tuned-settings"):
        ost.tuned_options({"settings": {}}, "pso")


def _uuvkit(args, capsys):
    """Run the CLI in this process: (exit code, stdout + stderr)."""
    from uuvkit.cli.main import main

    code = main(list(args))
    captured = capsys.readouterr()
    return code, captured.out + captured.err


def test_plan_tuned_uses_the_files_options(tmp_path, capsys):
    from uuvkit.optimize import Budget
    from uuvkit.planning import plan

    path = atomic_write_json(tmp_path / "tuned.json", ost.tuned_document(_records()))
    out = tmp_path / "plan"
    code, output = _uuvkit(["plan", "env2", "--algorithm", "pso", "--tuned", str(path),
                            "--iterations", "20", "--out", str(out)], capsys)
    assert code == 0, output
    cost = read_json(out / "path.json")["cost"]
    want = plan("env2", algorithm="pso", budget=Budget(max_iterations=20),
                options=PSOOptions(particles=30, velocity_clamp=0.1), seed=0)
    untuned = plan("env2", algorithm="pso", budget=Budget(max_iterations=20), seed=0)
    assert cost == pytest.approx(want.cost)
    assert cost != pytest.approx(untuned.cost)
    code, output = _uuvkit(["plan", "env2", "--algorithm", "abc", "--tuned", str(path),
                            "--out", str(tmp_path / "p2")], capsys)
    assert code == 2 and "no tuned setting of abc" in output


def test_evaluation_run_reads_every_budget_from_one_run():
    params = {"environment": "env2", "cost": "paper", "contender": "pso-inertia",
              "algorithm": "pso", "options": asdict(PSOOptions(particles=20)),
              "budgets": [200, 600, 1500], "block": 0, "seed": 5}
    out = ost.evaluation_run(params, 0, 0)
    costs = [b["cost"] for b in out["budgets"]]
    assert costs == sorted(costs, reverse=True)  # best so far: never worse with more budget
    assert all(b["nfev"] <= b["budget"] for b in out["budgets"])
    assert out["budgets"][-1]["cost"] == pytest.approx(out["fun"])
    assert out["budgets"][-1]["nfev"] == 1500
    curve = np.array(out["curve"])
    assert np.all(np.diff(curve[np.isfinite(curve)]) <= 0)
    assert curve[-1] == pytest.approx(out["fun"])
    # the same seed gives the same run (the runner's seed is not used)
    assert ost.evaluation_run(params, 99, 0)["fun"] == out["fun"]
    # the result at 600 equals a run's best so far after its last iteration within 600
    fun, bounds, _ = ost.objective("env2", "paper")
    alone = lookup("pso").run(fun, bounds, options=PSOOptions(particles=20),
                              budget=ost_budget(1500), seed=5)
    within = alone.nfev_history <= 600
    assert out["budgets"][1]["cost"] == pytest.approx(alone.history[within][-1])


def test_study_size_checks():
    with pytest.raises(ParameterError, match="contender"):
        ost.StudySize(contenders=("ica-paper", "nope"))
    with pytest.raises(ParameterError):
        ost.StudySize(runs=0)
    assert ost.StudySize(budgets=(300, 100, 300)).budgets == (100, 300)


def _verdict_records(shift, blocks=10):
    """Fake evaluation records: ica-paper lower than every rival by ``shift``."""
    rng = np.random.default_rng(0)
    out = []
    for name in ("ica-paper", "pso-inertia", "pso-constriction", "abc"):
        for block in range(blocks):
            cost = 10 + rng.random() + (0.0 if name == "ica-paper" else shift)
            out.append({"status": "ok",
                        "params": {"environment": "env1", "cost": "paper", "contender": name,
                                   "block": block},
                        "result": {"budgets": [{"budget": 100, "cost": cost,
                                                "collision_free": True, "nfev": 100}]}})
    return out


def test_verdicts_planted_and_null():
    tuned = {"chosen": {"paper": {"ica": "ica-paper"}}}
    (win,) = ost.verdict_rows(_verdict_records(5.0), tuned)
    assert win["beats_all"] and win["verdict"] == "ICA beats PSO and ABC"
    assert win["A12_abc"] == 1.0 and win["p_holm_abc"] <= 0.05
    (null,) = ost.verdict_rows(_verdict_records(0.0), tuned)
    assert not null["beats_all"]
    rows = ost.result_rows(_verdict_records(5.0))
    ica = next(r for r in rows if r["contender"] == "ica-paper")
    assert ica["PR"] == 1.0 and ica["mean_rank"] == 1.0 and ica["runs"] == 10
    assert next(r for r in rows if r["contender"] == "abc")["PR"] == 0.0


def test_a_five_seed_cell_reads_underpowered_and_an_eight_seed_one_can_win():
    # the exact two-sided Wilcoxon floor 2 / 2^n, checked against scipy at its extreme
    from scipy import stats

    from uuvkit.experiments import statistics as st
    from uuvkit.report.document import Verdict
    from uuvkit.report.optimizer_study import explain_study_row, study_verdict
    for n in (3, 5, 8):
        diffs = np.arange(1.0, n + 1)
        assert st.smallest_wilcoxon_p(n) == pytest.approx(
            stats.wilcoxon(diffs, method="exact").pvalue)
    tuned = {"chosen": {"paper": {"ica": "ica-paper"}}}
    # ICA lower than every rival on every seed, yet 5 seeds x 3 Holm comparisons cannot
    # reach 0.05 (3 x 0.0625): underpowered, not "not reproduced"
    (five,) = ost.verdict_rows(_verdict_records(5.0, blocks=5), tuned)
    assert five["underpowered"] and not five["beats_all"]
    assert five["verdict"].startswith("underpowered")
    assert five["smallest_reachable_p"] == pytest.approx(3 * 0.0625)
    assert study_verdict(five) is Verdict.UNDERPOWERED
    assert "cannot decide the claim" in explain_study_row(five)
    # 8 seeds: 3 x 2/256 < 0.05, so the same planted win is reproduced
    (eight,) = ost.verdict_rows(_verdict_records(5.0, blocks=8), tuned)
    assert eight["beats_all"] and not eight["underpowered"]
    assert study_verdict(eight) is Verdict.REPRODUCED
    # 8 seeds and no difference: not underpowered, simply not reproduced
    (null,) = ost.verdict_rows(_verdict_records(0.0, blocks=8), tuned)
    assert study_verdict(null) is Verdict.NOT_REPRODUCED


@pytest.mark.slow
def test_quick_study_cli_same_numbers_for_any_workers_and_resumes(tmp_path, capsys):
    args = ["experiment", "optimizers", "--quick", "--runs", "3", "--trials", "3",
            "--budgets", "300,900", "--tuning-evaluations", "300", "--environments",
            "env1,env3", "--contenders", "ica-paper,ica-rank,pso-inertia,pso-constriction,"
            "abc,de"]
    code, output = _uuvkit([*args, "--workers", "1", "--out", str(tmp_path / "w1")], capsys)
    assert code == 0, output
    code, output = _uuvkit([*args, "--workers", "2", "--out", str(tmp_path / "w2")], capsys)
    assert code == 0, output
    for name in ("results.csv", "verdicts.csv", "tuned.json"):
        assert (tmp_path / "w1" / name).read_text() == (tmp_path / "w2" / name).read_text()
    html = (tmp_path / "w1" / "optimizer-study.html").read_text()
    assert "Does ICA beat PSO and ABC?" in html and "Tuned settings" in html
    assert (tmp_path / "w1" / "ecdf_anytime.png").stat().st_size > 0
    tuned = read_json(tmp_path / "w1" / "tuned.json")
    assert set(tuned["settings"]["graded"]) == {"ica-paper", "ica-rank", "pso-inertia",
                                                 "pso-constriction", "abc", "de"}
    # resume: a second call runs nothing and gives the same tables
    runs = sorted((tmp_path / "w1" / "evaluation" / "runs").glob("*.json"))
    stamps = [p.stat().st_mtime_ns for p in runs]
    code, output = _uuvkit([*args, "--workers", "2", "--out", str(tmp_path / "w1")], capsys)
    assert code == 0, output
    assert [p.stat().st_mtime_ns for p in runs] == stamps
    assert (tmp_path / "w1" / "results.csv").read_text() == \
        (tmp_path / "w2" / "results.csv").read_text()
    assert math.isfinite(float(read_json(tmp_path / "w1" / "tuned.json")["settings"]["paper"]
                               ["abc"]["training_score"]))


def test_cli_refuses_bad_options(tmp_path, capsys):
    for args, word in ((["--budgets", "10,x"], "--budgets"), (["--runs", "0"], "--runs"),
                       (["--contenders", "ica-paper,zzz"], "--contenders"),
                       (["--costs", "nope"], "--costs")):
        code, output = _uuvkit(["experiment", "optimizers", *args, "--out",
                                str(tmp_path / "x")], capsys)
        assert code == 2, output
        assert word in output
