"""Pages in a real headless Chromium, from file:// with networking off.

A report (tables from CSV files, claims, a matplotlib figure, a 3-D view) and a ``uuvkit view``
page must load without console errors or network requests, draw a WebGL canvas for each 3-D
view, and show in their tables exactly the numbers of the files they came from. A page that
references something on the network must be caught (the check itself is checked).
"""

from __future__ import annotations

import csv
import json

import matplotlib
import numpy as np
import pytest

from uuvkit.cli.main import main
from uuvkit.report import Report, scene_figure
from uuvkit.report.colours import OKABE_ITO, SERIES_COLOURS
from uuvkit.report.tables import format_cell, parse_cell
from uuvkit.report.view3d import OBSTACLE_COLOR

matplotlib.use("Agg")

SCENE = {
    "name": "browser-test",
    "start": [0.5, 0.5, -10.5],
    "goal": [10.0, 0.5, -10.5],
    "bounds": {"min": [0.0, -10.0, -20.0], "max": [11.0, 13.0, 0.0]},
    "obstacles": [
        {"type": "cylinder", "center": [3.0, 1.0, 0.0], "radius": 1.5},
        {"type": "disk", "center": [6.0, 3.0, -8.5], "axis": [1.0, 0.0, 0.0],
         "thickness": 1.0, "radius": 4.0, "hole_radius": 0.5},
    ],
}


def arc(n: int = 80) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n)
    return np.column_stack([0.5 + 9.5 * t, 0.5 - 2.0 * np.sin(np.pi * t), -10.5 + 0.0 * t])


def only_local(requests: list[str], page) -> list[str]:
    """Requests other than the page itself and inline data."""
    return [u for u in requests if u != page.resolve().as_uri()
            and not u.startswith(("data:", "blob:", "about:"))]


def rgb(hex_colour: str) -> np.ndarray:
    return np.array([int(hex_colour[k:k + 2], 16) for k in (1, 3, 5)])


def pixels_near(image: np.ndarray, hex_colour: str, tolerance: int = 40) -> int:
    """How many pixels of a screenshot are within ``tolerance`` of a colour (per channel)."""
    return int((np.abs(image - rgb(hex_colour)).max(axis=2) <= tolerance).sum())


def assert_drawn(image: np.ndarray, line_colours: list[str]) -> None:
    """The WebGL canvas shows the obstacles and each line (not a blank or a grey box)."""
    assert pixels_near(image, OBSTACLE_COLOR, 60) > 500, "no obstacle surface on screen"
    for colour in line_colours:
        assert pixels_near(image, colour) > 60, f"no line of colour {colour} on screen"


def assert_clean_load(load, page, views: int, webgl: int | None = None) -> None:
    """No error, no request out; ``views`` views, of which the first ``webgl`` (default: all)
    are 3-D and have plotly's WebGL canvas inside their .gl-container."""
    webgl = views if webgl is None else webgl
    assert load.errors == [], f"console errors: {load.errors}"
    assert only_local(load.requests, page) == []
    assert load.status_state == "ready", load.status
    assert load.status["errors"] == [] and load.status["external"] == []
    assert load.status["views"] == views
    assert len(load.status["canvases"]) == views
    assert all(n > 0 for n in load.status["canvases"][:webgl])
    # and in the live DOM: plotly's WebGL canvas inside each 3-D view's .gl-container (a 2-D
    # plot has an empty one)
    assert sum(n > 0 for n in load.status["canvases"]) == webgl


def assert_table_matches_csv(rows_on_page, csv_path) -> None:
    with csv_path.open(newline="") as fh:
        records = list(csv.reader(fh))
    header, body = records[0], records[1:]
    assert len(rows_on_page) == len(body)
    for cells, record in zip(rows_on_page, body, strict=True):
        assert [c for c, _, _ in cells] == header
        for (column, value, text), raw in zip(cells, record, strict=True):
            expected = parse_cell(raw)
            assert parse_cell(value) == expected  # the exact value, to the last bit
            assert text == format_cell(expected, column)  # and the shown text its rounding


@pytest.mark.slow
def test_report_page_in_chromium(tmp_path, browser, tables_of):
    rng = np.random.default_rng(5)
    runs = tmp_path / "runs.csv"
    with runs.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["environment", "algorithm", "seed", "cost", "collision_free"])
        for env in ("env1", "env2"):
            for algorithm in ("ICA", "PSO"):
                writer.writerow([env, algorithm, int(rng.integers(1000)),
                                 repr(float(9.5 + rng.random())), "true"])
    ours = tmp_path / "table7.csv"
    ours.write_text("controller,env1,env2\nPID,0.0153,0.49\nIT2FLC,0.0071,0.2101\n")
    report = Report("Browser test report")
    report.add_table("runs", runs)
    report.add_table("Table 7", ours, paper={"PID": {"env1": 0.014, "env2": 0.514},
                                             "IT2FLC": {"env1": 0.007, "env2": 0.205}},
                     key="controller")
    report.add_claim("IT2FLC < PID in J, env 2", 0.2101 < 0.49, {"PID": 0.49, "IT2FLC": 0.2101})
    report.add_choice("P", "diag(1, 1, 1)", "the paper gives none")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1], [1, 0])
    report.add_figure(fig, title="Fig. 14")
    plt.close(fig)
    report.add_view(scene_figure(SCENE, {"ICA": arc()}, {"PID": arc() + 0.1}), "env 2")
    report.set_provenance("uuvkit reproduce --quick", {"env2": 11})
    page = report.write_html(tmp_path / "report.html")

    load = browser.load(page)
    assert_clean_load(load, page, views=1)
    assert_drawn(load.views[0], [SERIES_COLOURS["ica"], SERIES_COLOURS["pid"]])  # their own
    tables = tables_of(load.html)
    assert_table_matches_csv(tables["runs"], runs)
    table7 = {cells[0][1]: {c: parse_cell(v) for c, v, _ in cells} for cells in tables["Table 7"]}
    assert table7["PID"]["env1 ours"] == 0.0153 and table7["PID"]["env1 paper"] == 0.014
    assert table7["IT2FLC"]["env2 ours - paper"] == 0.2101 - 0.205


@pytest.mark.slow
def test_view_page_in_chromium(tmp_path, browser, tables_of):
    track = {"scene": SCENE, "controller": "IT2FLC", "path_samples": arc().tolist(),
             "j_index": 0.205, "max_error_m": 0.0712}
    (tmp_path / "track.json").write_text(json.dumps(track))
    with (tmp_path / "trajectory.csv").open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["t", "x", "y", "z"])
        for k, (x, y, z) in enumerate(arc(200) + 0.05):
            writer.writerow([k * 0.01, x, y, z])
    assert main(["view", str(tmp_path / "track.json")]) == 0
    page = tmp_path / "view.html"

    load = browser.load(page)
    assert_clean_load(load, page, views=2, webgl=1)  # the 3-D view and the chart
    # the planned path in the first free colour, the IT2FLC trajectory in its own
    assert_drawn(load.views[0], [next(iter(OKABE_ITO.values())), SERIES_COLOURS["it2"]])
    details = {cells[0][1]: (parse_cell(cells[1][1]), cells[2][1])
               for cells in tables_of(load.html)["Details"]}
    assert details == {"controller": ("IT2FLC", ""), "j_index": (0.205, ""),
                       "max_error_m": (0.0712, "m")}


def test_a_page_that_reaches_out_is_caught(tmp_path, browser):
    """The check is real: an external script is blocked, reported, and marks the page bad."""
    report = Report("Leaky page")
    report.add_table("t", [{"a": 1}])
    page = tmp_path / "leaky.html"
    text = report.write_html(page).read_text()
    page.write_text(text.replace(
        "</head>", '<script src="https://cdn.plot.ly/plotly-2.35.2.min.js"></script></head>', 1))
    load = browser.load(page)
    assert load.status_state == "error"
    assert any("cdn.plot.ly" in e for e in load.status["errors"])
    assert any("cdn.plot.ly" in e for e in load.errors)


def broken_view_page(tmp_path, break_it) -> object:
    report = Report("Broken view")
    report.add_view({"data": [], "layout": {}}, "empty")
    page = tmp_path / "broken.html"
    page.write_text(break_it(report.write_html(page).read_text()))
    return page


def test_a_view_with_bad_data_is_caught(tmp_path, browser):
    page = broken_view_page(tmp_path, lambda text: text.replace(
        '{"data": [], "layout": {}}', "{not json", 1))
    load = browser.load(page)
    assert load.status_state == "error"
    assert any("view view-1" in e for e in load.status["errors"])
    assert load.status["canvases"] == [0]
    assert "could not be drawn" in load.html
    # and the pixel check that passes drawn views fails on this one
    assert pixels_near(load.views[0], OBSTACLE_COLOR, 60) < 500


def test_a_view_without_webgl_library_is_caught(tmp_path, browser):
    """Without plotly (as if scripts failed), the reader is told and the page is marked bad."""
    from uuvkit.report.library import packed_plotly

    page = broken_view_page(tmp_path, lambda text: text.replace(packed_plotly(), "", 1))
    load = browser.load(page)
    assert load.status_state == "error"
    assert any("Plotly is not defined" in e for e in load.status["errors"])
    assert "could not be drawn" in load.html


def test_missing_chromium_fails_with_the_fix(monkeypatch, find_chromium):
    monkeypatch.setenv("UUVKIT_CHROMIUM", "")
    monkeypatch.setenv("PATH", "/nonexistent")
    with pytest.raises(pytest.fail.Exception, match="Run `make test`, which installs it"):
        find_chromium()


def wide_tables_report(tmp_path):
    """A report with a Table 4-like comparison (10 columns of long names) and a 24-column
    table of runs, the shapes of Table 4 and of the tracking table of the reproduction."""
    report = Report("Wide tables")
    ours = [{"controller": c, "initial_J": 3.24834 * k, "optimal_J": 0.61952 * k,
             "reduction_pct": 80.9281 / k} for k, c in enumerate(("pid", "t1", "it2"), 1)]
    report.add_table("Table 4", ours, key="controller",
                     paper={c: {"initial_J": 6.1819, "optimal_J": 2.7495,
                                "reduction_pct": 55.5234} for c in ("pid", "t1", "it2")})
    columns = [f"peak_yaw_rate_demand_{k}_rad_s" for k in range(22)]
    report.add_table("Runs", [{"environment": "two-cylinders", "controller": "it2",
                               **{c: 0.123456789 * (i + 1) for i, c in enumerate(columns)}}])
    return report.write_html(tmp_path / "wide.html")


@pytest.mark.slow
def test_wide_tables_fit_their_column_or_scroll_at_1400_px(tmp_path, browser, table_layout):
    probe, check = table_layout
    page = wide_tables_report(tmp_path)
    load = browser.load(page, width=1400, probe=probe)
    assert load.probe["viewport"] == 1400
    tables = check(load.probe)
    # Table 4's shape fits the page's column (its headings wrap at underscores) ...
    assert tables["Table 4"]["right"] <= tables["Table 4"]["box_right"] + 0.5
    # ... and a table that cannot fit scrolls inside its own box, not the page
    runs = tables["Runs"]
    assert runs["right"] > runs["box_right"] and runs["scroll_width"] > runs["client_width"]


@pytest.mark.slow
def test_a_cut_off_table_is_caught(tmp_path, browser, table_layout):
    """The check is real: with the scrolling box's overflow hidden, the wide table is cut
    off and the check fails."""
    probe, check = table_layout
    page = wide_tables_report(tmp_path)
    page.write_text(page.read_text().replace(".scroll { overflow-x: auto;",
                                             ".scroll { overflow-x: hidden;", 1))
    load = browser.load(page, width=1400, probe=probe)
    with pytest.raises(AssertionError, match="Runs is cut off"):
        check(load.probe)
