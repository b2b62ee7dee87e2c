"""`uuvkit reproduce` end to end on reduced sizes, through the same code, checked in Chromium.

The run uses a population and a cruise speed other than the defaults, so the report's choices
can be seen to come from the run's stored options."""

from __future__ import annotations

import csv
import re

import pytest

from uuvkit.experiments.paper_runs import Execution
from uuvkit.experiments.reproduce import ReproduceSettings, reproduce
from uuvkit.report.document import Verdict
from uuvkit.report.paper_report import build_report
from uuvkit.report.tables import format_cell, parse_cell

#: The page size limit of issue 25 (bytes).
PAGE_LIMIT = 5_000_000
#: What a reader sees first: the window of the review tests.
WIDTH, HEIGHT = 1400, 1000
#: The verdict table's box and the text of every text node drawn within the first screen.
FIRST_SCREEN = """JSON.parse(JSON.stringify((function () {
  var h = window.innerHeight, table = document.getElementById('claims-table');
  var box = table ? table.getBoundingClientRect() : null, texts = [], node;
  var walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  while ((node = walker.nextNode())) {
    if (!node.textContent.trim()) { continue; }
    var range = document.createRange();
    range.selectNodeContents(node);
    var shown = Array.prototype.some.call(range.getClientRects(), function (r) {
      return r.width > 0 && r.top < h && r.bottom > 0; });
    if (shown) { texts.push(node.textContent); }
  }
  return {height: h, table: box && {top: box.top, bottom: box.bottom}, texts: texts};
})()))"""
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def assert_first_screen_is_the_verdict_table(screen: dict) -> None:
    """The verdict table starts in the top half of the first screen, and no number drawn on
    that screen is above 1e6 in size (a collision penalty leaking into a mean is 1e10)."""
    assert screen["table"] is not None, "no verdict table"
    assert 0 <= screen["table"]["top"] < 0.5 * screen["height"], (
        f"the verdict table starts at {screen['table']['top']} px, not on the first screen")
    numbers = [float(m) for text in screen["texts"] for m in _NUMBER.findall(text)]
    assert len(numbers) >= 10, "no numbers read: the probe is broken"
    large = [x for x in numbers if abs(x) > 1e6]
    assert not large, f"numbers above 1e6 on the first screen: {large}"


#: Not the defaults (100 and 0.2 m/s): the report must show these.
POPULATION, SPEED = 30, 0.25


def settings_for_test() -> ReproduceSettings:
    return ReproduceSettings(runs=2, iterations=40, evaluations=6, robustness_runs=2,
                             quick=True, population=POPULATION, speed=SPEED)


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    settings = settings_for_test()
    results = reproduce(out, settings, Execution(workers=1, progress=False), log=lambda m: None)
    report = build_report(results, out, command="uuvkit reproduce (test sizes)")
    return out, results, report


@pytest.mark.slow
def test_every_claim_has_a_verdict_and_every_file_is_there(reproduction):
    out, results, report = reproduction
    assert len(report.claims) >= 15
    assert all(c.verdict is not Verdict.NO_DATA for c in report.claims)
    # the study's cells have 3 held-out seeds here: none can reach significance, and each
    # says so rather than "not reproduced"
    study_claims = [c for c in report.claims if "tuned ICA beats" in c.statement]
    assert study_claims and all(c.verdict is Verdict.UNDERPOWERED for c in study_claims)
    assert all("cannot decide the claim" in c.note for c in study_claims)
    for name in ("report.html", "report.md", "table4/table4.csv", "table4/tuning.svg",
                 "table6/table6.csv", "table6/runs.csv", "table6/convergence.png",
                 "table7/table7.csv", "table7/fig15_env3.svg", "table7/thrusts_env2.png",
                 "robustness/robustness.csv", "table6/empires.png", "table6/empires.svg",
                 "ica-variant/table6.csv", "optimizers/verdicts.csv", "optimizers/tuned.json"):
        assert (out / name).is_file(), name
    # the optimiser study's section: one claim per environment, cost and budget, decided by
    # the tuned comparison (and its verdicts are the ones the study's table holds)
    markdown = (out / "report.md").read_text()
    assert "Does ICA beat PSO and ABC?" in markdown
    study = results["optimizer_study"]
    assert len(study["verdicts"]) >= 3 * 2 * 2  # environments x costs x budgets (x variants)
    # the paths of Fig. 15 are the best ICA runs of Table 6
    for env, knots in results["knots"].items():
        ica = [r for r in results["table6"]["records"] if r["params"]["scene"] == env
               and r["params"]["algorithm"] == "ica"]
        assert knots == min(ica, key=lambda r: r["result"]["cost"])["result"]["knots"]


@pytest.mark.slow
def test_rerun_reuses_every_finished_run(reproduction):
    out, results, _ = reproduction
    settings = settings_for_test()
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
            for (column, value, text), raw in zip(cells, record, strict=True):
                assert parse_cell(value) == parse_cell(raw)
                assert text == format_cell(parse_cell(raw), column)  # rounded as its column


@pytest.mark.slow
def test_the_choices_in_report_md_are_the_runs_options(reproduction):
    """The run's population (30) and cruise speed (0.25 m/s) are not the defaults: report.md
    shows them, as the records store them."""
    out, results, _ = reproduction
    text = (out / "report.md").read_text()
    assert f"`{POPULATION} countries, 3 imperialists" in text
    assert f"`{POPULATION} particles" in text
    assert f"`{POPULATION // 2} food sources ({POPULATION} bees)" in text
    assert f"`{SPEED:g} m/s`" in text and "`0.2 m/s`" not in text
    assert "100 countries" not in text and "100 particles" not in text
    for r in results["table6"]["records"] + results["ica_variant"]["records"]:
        assert r["params"]["population"] == POPULATION
    for r in results["table7"]["records"]:
        assert r["params"]["speed"] == SPEED


@pytest.mark.slow
def test_the_report_shows_icas_empires_and_the_best_variant(reproduction):
    from uuvkit.optimize import BEST_ICA_VARIANT

    out, results, report = reproduction
    for r in results["table6"]["records"]:
        empires = r["result"]["empires_history"]
        if r["params"]["algorithm"] == "ica":  # the initial empires and one count per decade
            assert len(empires) == len(r["result"]["history"]) and empires[0] == 3
        else:
            assert empires is None
    assert {r["params"]["variant"] for r in results["ica_variant"]["records"]} == {
        BEST_ICA_VARIANT}
    ica_claims = [c for c in report.claims if c.statement.startswith(("ICA has", "All three",
                                                                      "The env-1 path"))]
    assert len(ica_claims) == 7
    for claim in ica_claims:
        assert claim.alternative is not None and repr(BEST_ICA_VARIANT) in claim.alternative.label
    study_claims = [c for c in report.claims if "tuned ICA beats tuned" in c.statement]
    assert study_claims  # the optimiser study's section, with its own tuned-best variant
    others = [c for c in report.claims if c not in ica_claims and c not in study_claims]
    assert all(c.alternative is None for c in others)
    figures = [f.title for f in report.figures]
    assert figures.index("Beside Fig. 14: ICA's empires per decade") == figures.index(
        "Fig. 14: convergence") + 1
    text = (out / "report.md").read_text()
    assert f"best ICA variant (ICAOptions.best() = {BEST_ICA_VARIANT!r}): " in text


@pytest.mark.slow
def test_table7_reports_the_start_transient_and_the_thrust(reproduction):
    out, results, report = reproduction
    with (out / "table7" / "table7.csv").open(newline="") as fh:
        header, *body = list(csv.reader(fh))
    for column in ("J_first_second_share", "max_abs_thrust_N", "saturated_fraction",
                   "peak_yaw_rate_demand_rad_s"):
        assert column in header
    assert len(body) == 9
    for row in results["table7"]["rows"]:
        assert 0 <= row["J_first_second_share"] <= 1 and row["max_abs_thrust_N"] <= 3 + 1e-9
    table = next(t for t in report.tables if t.name.startswith("Table 7: the start transient"))
    assert "J_first_second_share" in table.columns and len(table.rows) == 9


@pytest.mark.slow
def test_wide_tables_of_the_report_fit_or_scroll_at_1400_px(reproduction, browser,
                                                            table_layout):
    out, _, _ = reproduction
    probe, check = table_layout
    load = browser.load(out / "report.html", width=1400, probe=probe)
    assert load.status_state == "ready", load.status
    tables = check(load.probe)
    for name in ("Table 4: J before and after tuning",
                 "Table 6: path cost per environment and optimiser",
                 "Table 7: J of each controller on each path"):
        # checked above: it fits its column, or its box scrolls and holds all of it
        assert name in tables and tables[name]["box_right"] <= load.probe["viewport"] + 0.5


@pytest.mark.slow
def test_the_reports_first_screen_is_its_verdict_table_without_runaway_numbers(
        reproduction, browser):
    out, _, _ = reproduction
    load = browser.load(out / "report.html", width=WIDTH, height=HEIGHT, probe=FIRST_SCREEN)
    assert load.errors == [] and load.status_state == "ready", load.status
    assert_first_screen_is_the_verdict_table(load.probe)


def test_the_first_screen_check_fails_on_reports_built_to_fail_it(tmp_path, browser):
    """Negative controls: a mean of colliding runs (1e10 penalty) in the verdict table, and
    a report whose long table comes before its verdicts."""
    from uuvkit.report import Report

    leaky = Report("leaky means")
    for k in range(6):
        leaky.add_claim(f"claim {k}", True, {"ica mean": 9.5 + k, "pso mean": 9.7 + k})
    leaky.add_claim("ICA beats PSO", False, {"ica mean": 2e9, "ICA below PSO (%)": -1.38e10})
    got = browser.load(leaky.write_html(tmp_path / "leaky.html"), width=WIDTH, height=HEIGHT,
                       probe=FIRST_SCREEN)
    with pytest.raises(AssertionError, match=r"above 1e6.*2000000000\.0"):
        assert_first_screen_is_the_verdict_table(got.probe)
    late = Report("late verdicts")
    late.introduction = " ".join(["A long introduction that says 12.5 things."] * 120)
    late.add_claim("c", True, {"x": 1.0})
    got = browser.load(late.write_html(tmp_path / "late.html"), width=WIDTH, height=HEIGHT,
                       probe=FIRST_SCREEN)
    with pytest.raises(AssertionError, match="not on the first screen"):
        assert_first_screen_is_the_verdict_table(got.probe)


@pytest.mark.slow
def test_the_report_fits_the_page_size_limit_and_still_draws_its_figures(reproduction,
                                                                          browser):
    """The reproduction report (the demo's, at test sizes: every figure and view the demo
    has) stays under 5 MB, and its views are drawn from the packed library."""
    out, _, report = reproduction
    page = out / "report.html"
    assert len(report.figures) >= 15 and len(report.views) == 3
    assert page.stat().st_size <= PAGE_LIMIT, f"{page.stat().st_size} bytes"
    load = browser.load(page)
    assert load.status_state == "ready" and load.errors == [], load.status
    assert load.status["canvases"] == [1, 1, 1]  # plotly ran: a WebGL canvas per view
    # and it drew the scene: more than a blank box of the views' background
    for image in load.views:
        assert (image.std(axis=(0, 1)) > 10).all()
