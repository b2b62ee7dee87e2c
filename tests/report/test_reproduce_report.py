"""`uuvkit reproduce` end to end on reduced sizes, through the same code, checked in Chromium."""

from __future__ import annotations

import csv

import pytest

from uuvkit.experiments.paper_runs import Execution
from uuvkit.experiments.reproduce import ReproduceSettings, reproduce
from uuvkit.report.document import Verdict
from uuvkit.report.paper_report import build_report
from uuvkit.report.tables import format_cell, parse_cell


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    settings = ReproduceSettings(runs=2, iterations=40, evaluations=6, robustness_runs=2,
                                 quick=True)
    results = reproduce(out, settings, Execution(workers=1, progress=False), log=lambda m: None)
    report = build_report(results, out, command="uuvkit reproduce (test sizes)")
    return out, results, report


@pytest.mark.slow
def test_every_claim_has_a_verdict_and_every_file_is_there(reproduction):
    out, results, report = reproduction
    assert len(report.claims) >= 15
    assert all(c.verdict in (Verdict.REPRODUCED, Verdict.NOT_REPRODUCED) for c in report.claims)
    for name in ("report.html", "report.md", "table4/table4.csv", "table4/tuning.svg",
                 "table6/table6.csv", "table6/runs.csv", "table6/convergence.png",
                 "table7/table7.csv", "table7/fig15_env3.svg", "table7/thrusts_env2.png",
                 "robustness/robustness.csv"):
        assert (out / name).is_file(), name
    # the paths of Fig. 15 are the best ICA runs of Table 6
    for env, knots in results["knots"].items():
        ica = [r for r in results["table6"]["records"] if r["params"]["scene"] == env
               and r["params"]["algorithm"] == "ica"]
        assert knots == min(ica, key=lambda r: r["result"]["cost"])["result"]["knots"]


@pytest.mark.slow
def test_rerun_reuses_every_finished_run(reproduction):
    out, results, _ = reproduction
    settings = ReproduceSettings(runs=2, iterations=40, evaluations=6, robustness_runs=2,
                                 quick=True)
    again = reproduce(out, settings, Execution(workers=1, progress=False), log=lambda m: None)
    assert again["table6"]["rows"] == results["table6"]["rows"]
    assert again["table4"]["rows"][0]["optimal_J"] == results["table4"]["rows"][0]["optimal_J"]


@pytest.mark.slow
def test_report_opens_offline_and_its_tables_equal_the_csv(reproduction, browser, tables_of):
    out, _, _ = reproduction
    page = out / "report.html"
    load = browser.load(page)
    assert load.errors == [], load.errors
    assert load.status_state == "ready", load.status
    assert load.status["views"] == 3 and all(n > 0 for n in load.status["canvases"])
    tables = tables_of(load.html)
    for name, csv_path in (("Table 6: path cost per environment and optimiser",
                            out / "table6" / "table6.csv"),
                           ("Tracking errors and forces", out / "table7" / "table7.csv")):
        with csv_path.open(newline="") as fh:
            header, *body = list(csv.reader(fh))
        rows = tables[name]
        assert len(rows) == len(body)
        for cells, record in zip(rows, body, strict=True):
            assert [c for c, _, _ in cells] == header
            for (_, value, text), raw in zip(cells, record, strict=True):
                assert parse_cell(value) == parse_cell(raw)
                assert text == format_cell(parse_cell(raw))
