"""The Monte-Carlo robustness study: nominal limit, seeding, pairing, tables, CLI and report."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from uuvkit import vehicle
from uuvkit.experiments.paper_runs import Execution
from uuvkit.experiments.records import load_records, read_record, record_path
from uuvkit.experiments.robustness import (
    RobustnessSetup,
    draw_disturbance,
    robustness_params,
    robustness_rows,
    robustness_run,
    run_robustness,
)
from uuvkit.guidance import path_reference
from uuvkit.planning.spline import SplinePath
from uuvkit.report.robustness import robustness_section
from uuvkit.scene import scene_to_mapping
from uuvkit.simulation import simulate
from uuvkit.simulation.tuning import shipped_params

#: A short path (about 3 m: 15 s at 0.2 m/s, plus 5 s held at the goal).
KNOTS = [[0.5, 0.5, -10.5], [1.5, 1.0, -10.3], [2.5, 1.2, -10.0], [3.2, 0.8, -10.2]]
SERIAL = Execution(workers=1, progress=False)
NOMINAL = RobustnessSetup(runs=2, current=0.0, uncertainty=0.0, position_noise=0.0,
                          attitude_noise=0.0)
SMALL = RobustnessSetup(runs=3, controllers=("pid", "it2"), current=0.15, uncertainty=0.15,
                        position_noise=0.01, attitude_noise=0.01, thrust_limit=3.0,
                        thrust_lag=0.05, corridor=0.05, seed=5)


def reference():
    return path_reference(SplinePath(np.asarray(KNOTS)), speed=0.2, hold=5.0)


def test_no_disturbance_reproduces_the_nominal_J_exactly(tmp_path: Path) -> None:
    assert NOMINAL.is_nominal
    done = run_robustness(tmp_path, setup=NOMINAL, knots=KNOTS, execution=SERIAL)
    by_controller: dict[str, list[float]] = {}
    for r in done["records"]:
        by_controller.setdefault(r["params"]["controller"], []).append(r["result"]["J"])
    for name, values in by_controller.items():
        nominal = simulate(vehicle.preset(), shipped_params(name), reference())
        assert values == [nominal.J] * NOMINAL.runs
    rows = {row["controller"]: row for row in done["rows"]}
    assert rows["it2"]["J_median"] == by_controller["it2"][0]
    assert rows["pid"]["in_corridor_fraction"] == 1.0  # nominal errors are ~1 cm


def test_same_seed_same_distributions_other_seed_other_numbers(tmp_path: Path) -> None:
    first = run_robustness(tmp_path / "a", setup=SMALL, knots=KNOTS, execution=SERIAL)
    again = run_robustness(tmp_path / "b", setup=SMALL, knots=KNOTS,
                           execution=Execution(workers=1, progress=False, seed=99))
    assert first["rows"] == again["rows"]  # the runner's master seed plays no part
    other = run_robustness(tmp_path / "c", setup=dataclasses.replace(SMALL, seed=6),
                           knots=KNOTS, execution=SERIAL)
    assert [r["J_median"] for r in other["rows"]] != [r["J_median"] for r in first["rows"]]


def test_each_draw_gives_every_controller_the_same_sea_and_draws_differ(tmp_path: Path) -> None:
    done = run_robustness(tmp_path, setup=SMALL, knots=KNOTS, execution=SERIAL)
    seas: dict[int, list[tuple]] = {}
    for r in done["records"]:
        res = r["result"]
        seas.setdefault(r["params"]["draw"], []).append(
            (res["heading_rad"], res["mean_current_mps"], json.dumps(res["factors"])))
    assert sorted(seas) == [0, 1, 2]
    for draw in seas.values():
        assert len(draw) == 2 and draw[0] == draw[1]
    assert len({draw[0] for draw in seas.values()}) == 3
    js = [r["result"]["J"] for r in done["records"] if r["params"]["controller"] == "it2"]
    assert len(set(js)) == 3
    # and the disturbance is what draw_disturbance gives for (seed, draw)
    sea = draw_disturbance(SMALL, 1, reference().t)
    record = next(r for r in done["records"] if r["params"]["draw"] == 1)
    assert record["result"]["heading_rad"] == sea.heading
    assert record["result"]["factors"] == sea.factors.to_mapping()
    assert record["result"]["mean_current_mps"] == np.mean(np.linalg.norm(sea.current, axis=1))


def test_the_three_disturbances_draw_from_independent_streams():
    t = reference().t
    base = draw_disturbance(SMALL, 4, t)
    noisier = draw_disturbance(dataclasses.replace(SMALL, position_noise=0.02,
                                                   attitude_noise=0.02), 4, t)
    still = draw_disturbance(dataclasses.replace(SMALL, current=0.0), 4, t)
    np.testing.assert_array_equal(noisier.current, base.current)
    assert noisier.factors == base.factors
    np.testing.assert_array_equal(noisier.noise, 2.0 * base.noise)  # the same normals, scaled
    np.testing.assert_array_equal(still.current, 0.0)
    assert still.factors == base.factors and still.heading == base.heading
    np.testing.assert_array_equal(still.noise, base.noise)


def test_a_diverging_run_is_recorded_and_counted_outside_the_corridor():
    violent = dataclasses.replace(NOMINAL, current=30.0)  # beyond the 20 m/s envelope
    params = robustness_params(violent, KNOTS)[0]
    result = robustness_run(params, 0, 0)
    assert result["diverged"] is True and result["diverged_at_s"] > 0
    record = {"status": "ok", "params": params, "result": result}
    row = robustness_rows([record], corridor=0.1, controllers=("pid",))[0]
    assert (row["runs"], row["diverged"], row["in_corridor_fraction"]) == (1, 1, 0.0)
    assert row["J_median"] is None


def fake(controller: str, draw: int, j: float, max_error: float) -> dict:
    return {"status": "ok", "params": {"controller": controller, "draw": draw},
            "result": {"diverged": False, "J": j, "rms_error_m": max_error / 2,
                       "max_error_m": max_error, "impulse_Ns": 10.0 * j}}


def test_rows_are_the_statistics_of_the_records():
    pid_j = [1.0, 2.0, 3.0, 4.0, 10.0]
    it2_j = [1.5, 1.0, 2.0, 3.0, 5.0]
    records = [fake("pid", d, j, 0.02 * (d + 1)) for d, j in enumerate(pid_j)]
    records += [fake("it2", d, j, 0.01 * (d + 1)) for d, j in enumerate(it2_j)]
    records.append({"status": "failed", "params": {"controller": "it2", "draw": 9},
                    "result": None})
    rows = {r["controller"]: r for r in robustness_rows(records, corridor=0.045)}
    assert list(rows) == ["pid", "it2"]
    pid, it2 = rows["pid"], rows["it2"]
    assert pid["runs"] == 5 and pid["diverged"] == 0
    assert pid["J_median"] == 3.0 and it2["J_median"] == 2.0
    assert pid["J_p90"] == pytest.approx(np.quantile(pid_j, 0.9))
    assert pid["J_mean"] == pytest.approx(4.0)
    assert pid["max_error_worst_m"] == pytest.approx(0.1)
    assert pid["impulse_median_Ns"] == pytest.approx(30.0)
    # within 0.045 m: pid draws 0, 1 (0.02, 0.04); it2 draws 0-3 (0.01 .. 0.04)
    assert pid["in_corridor_fraction"] == pytest.approx(2 / 5)
    assert it2["in_corridor_fraction"] == pytest.approx(4 / 5)
    # lowest J per draw: pid wins draw 0 only
    assert pid["best_J_fraction"] == pytest.approx(1 / 5)
    assert it2["best_J_fraction"] == pytest.approx(4 / 5)


def test_the_cli_study_resumes_and_feeds_the_report(tmp_path: Path, capsys) -> None:
    from uuvkit.cli.main import cli, main
    from uuvkit.report.document import Report, Verdict
    from uuvkit.scene import preset

    path_json = tmp_path / "path.json"
    path_json.write_text(json.dumps({"format": "uuvkit.path", "knots": KNOTS,
                                     "scene": scene_to_mapping(preset("open-water"))}))
    out = tmp_path / "study"
    args = ["experiment", "robustness", "--controllers", "pid,it2", "--runs", "2",
            "--current", "0.1", "--uncertainty", "0.1", "--noise", "0.005", "--scene",
            str(path_json), "--workers", "1", "--seed", "3", "--out", str(out)]
    runner = CliRunner()
    result = runner.invoke(cli, args)
    assert result.exit_code == 0, result.output
    for name in ("robustness.csv", "robustness.md", "robustness.json", "runs.csv", "path.json",
                 "robustness_J.png", "robustness_max_error.png"):
        assert (out / name).exists(), name
    summary = json.loads((out / "robustness.json").read_text())
    assert summary["setup"]["attitude_noise"] == 0.005  # defaults to the --noise number
    records = load_records(out)
    assert summary["rows"] == robustness_rows(records, corridor=0.1,
                                              controllers=("pid", "it2"))
    # more draws: the finished runs are kept (same identity), only the new ones run
    first = {r["key"]: record_path(out, r["key"]).stat().st_mtime_ns for r in records}
    result = runner.invoke(cli, [*args[:5], "3", *args[6:], "--force"])
    assert result.exit_code == 0, result.output
    assert len(load_records(out)) == 6
    for key, stamp in first.items():
        assert record_path(out, key).stat().st_mtime_ns == stamp
        assert read_record(record_path(out, key)) is not None

    report = robustness_section(Report("test"), out)
    assert [t.name for t in report.tables] == ["Robustness"]
    assert len(report.figures) == 4
    rows = {r["controller"]: r for r in json.loads((out / "robustness.json").read_text())[
        "rows"]}
    expected = (rows["it2"]["J_median"] < rows["pid"]["J_median"]
                and rows["it2"]["in_corridor_fraction"] >= rows["pid"]["in_corridor_fraction"])
    assert report.claims[0].verdict == Verdict.of(expected)
    vehicle_choice = next(c for c in report.choices if c.name == "robustness vehicle")
    assert vehicle_choice.value == "mUUV-WJ-1" and summary["channels_off"] == []
    assert "every channel on" in vehicle_choice.why

    capsys.readouterr()
    assert main([*args, "--uncertainty", "1.5"]) == 2
    assert "--uncertainty: must be a number in [0, 1)" in capsys.readouterr().err
