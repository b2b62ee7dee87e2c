"""Review pages as a new user opens them: headless Chromium at 1400 x 1000, from file://.

Each page type (plan, track, check-mission) must open on its picture: the 3-D view's box within
the first screen, every layer in the legend under its real name, the start and goal markers
on screen (inside the camera's frustum and drawn), and on the track page every controller of
the run. Each check is run on a page built to fail it too (a negative control), so a check
that cannot fail is caught. The reproduction report's first screen is its verdict table.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from uuvkit.report import Report
from uuvkit.report.results import read_results, view_report
from uuvkit.report.view3d import GOAL_COLOR, START_COLOR
from uuvkit.scene import resolve_scene, scene_to_mapping

WIDTH, HEIGHT = 1400, 1000
#: Most time a review page may take to draw (s): the harbour's seabed and meshes in software
#: WebGL on a loaded 2-core machine take a minute; the limit catches a page that never ends.
REVIEW_TIMEOUT = 240.0
#: The page size limit of the issue: 5 MB (plotly.js, gzip-packed, is 2 MB of it).
PAGE_LIMIT = 5_000_000

#: Per view: its box on the page, and the names plotly shows in its legend and its traces'.
PROBE = """JSON.parse(JSON.stringify(Array.prototype.map.call(
  document.querySelectorAll('.uuvkit-view'), function (el) {
    var r = el.getBoundingClientRect();
    return {top: r.top, bottom: r.bottom, left: r.left, right: r.right,
            webgl: el.getAttribute('data-webgl') === '1',
            legend: Array.prototype.map.call(el.querySelectorAll('.legendtext'),
                                             function (t) { return t.textContent; }),
            traces: (el.data || []).map(function (t) {
              return {name: t.name, type: t.type, showlegend: t.showlegend}; })};
  })))"""


#: The verdict banner's box and text, and the first legs table's box and column names.
VERDICT = """JSON.parse(JSON.stringify((function () {
  var v = document.getElementById('verdict');
  var legs = document.querySelector('table[data-table="Legs"]');
  function box(el) { if (!el) { return null; } var r = el.getBoundingClientRect();
    return {top: r.top, bottom: r.bottom}; }
  return {verdict: v && Object.assign(box(v), {text: v.textContent}),
          legs: legs && Object.assign(box(legs), {columns: Array.prototype.map.call(
            legs.querySelectorAll('th'), function (th) { return th.textContent; })})};
})()))"""


def rgb(hex_colour: str) -> np.ndarray:
    return np.array([int(hex_colour[k:k + 2], 16) for k in (1, 3, 5)])


def pixels_of(image: np.ndarray, hex_colour: str, tolerance: int = 22) -> int:
    return int((np.abs(image - rgb(hex_colour)).max(axis=2) <= tolerance).sum())


# ----------------------------------------------------------------------------- the checks
def assert_in_first_screen(view: dict) -> None:
    """The 3-D view's box lies within the first 1400 x 1000 screen, and fills most of it."""
    assert view["top"] >= 0 and view["bottom"] <= HEIGHT + 0.5, view
    assert view["left"] >= 0 and view["right"] <= WIDTH + 0.5, view
    assert view["bottom"] - view["top"] >= 0.7 * HEIGHT, "the 3-D view is not window-sized"


def assert_legend_names(view: dict, layers: set[str]) -> None:
    """Every layer is an entry of the legend, under its name."""
    missing = layers - set(view["legend"])
    assert not missing, f"not in the legend: {sorted(missing)} (legend: {view['legend']})"


def assert_start_and_goal_on_screen(image: np.ndarray) -> None:
    """The start and goal markers are drawn (inside the camera's frustum, not hidden). The
    legend (top left, its markers in the same colours) is left out of the count."""
    scene = image[:, int(0.25 * image.shape[1]):]
    assert pixels_of(scene, START_COLOR) >= 8, "start is not on screen"
    assert pixels_of(scene, GOAL_COLOR) >= 8, "goal is not on screen"


def assert_verdict_first(page: dict, views: list[dict]) -> None:
    """The verdict, in words, is the first thing on the page: above the 3-D view and on the
    first screen."""
    verdict = page["verdict"]
    assert verdict is not None, "no verdict on the page"
    assert re.match(r"(SAFE|UNSAFE|SUCCESS|FAILED): \w", verdict["text"]), verdict["text"]
    assert 0 <= verdict["top"] and verdict["bottom"] <= min(views[0]["top"], HEIGHT) + 0.5, (
        "the verdict is not above the picture on the first screen")


LEG_COLUMNS = ["leg", "length_m", "smallest_clearance_m", "where (x, y, z m)", "safe"]


def assert_legs_table(page: dict, rows: list, legs: int) -> None:
    """A table of every leg with its index, length, smallest clearance, where and safe, right
    under the picture's summary (before the chart)."""
    assert page["legs"] is not None, "no table of legs"
    assert page["legs"]["columns"][:5] == LEG_COLUMNS, page["legs"]["columns"]
    assert [int(row[0][1]) for row in rows] == list(range(legs)), "not one row per leg"


def assert_every_controller(views: list[dict], controllers: list[str]) -> None:
    """The 3-D view holds one trajectory per controller, and every time plot a legend entry
    for each."""
    names = [t["name"] for t in views[0]["traces"]]
    for name in controllers:
        assert names.count(name) == 1, f"{name}: {names.count(name)} traces in the 3-D view"
    plots = [v for v in views if not v["webgl"] and "position error (cm)" not in v["legend"]
             and any(t["type"] == "scatter" for t in v["traces"])][1:]  # after the chart
    assert len(plots) == 2, "no time plots"
    for plot in plots:
        assert set(controllers) <= set(plot["legend"]), plot["legend"]


# ----------------------------------------------------------------------------- the pages
def harbour_path(tmp_path: Path) -> Path:
    """A path.json on the harbour (seabed, 20 pilings, a hull) as a robust plan writes it."""
    scene = scene_to_mapping(resolve_scene("harbour"))
    t = np.linspace(0.0, 1.0, 400)[:, None]
    start, goal = np.array(scene["start"]), np.array(scene["goal"])
    samples = start + t * (goal - start) + np.column_stack(
        [0 * t[:, 0], 4 * np.sin(np.pi * t[:, 0]), 0 * t[:, 0]])
    doc = {"format": "uuvkit.path", "version": 1, "scene": scene, "algorithm": "ica",
           "mode": "robust", "seed": 0, "nfev": 3000, "length": 120.6, "cost": 120.6,
           "collision_free": True, "min_clearance": 0.4, "clearance": 0.0,
           "samples": samples.tolist()}
    path = tmp_path / "plan" / "path.json"
    path.parent.mkdir()
    path.write_text(json.dumps(doc))
    return path


def track_doc(controllers: tuple[str, ...] = ("pid", "t1", "it2"), *, version: int = 2
              ) -> dict:
    """A track.json of ``controllers`` on env 2 (version 1: the first run's trajectory only)."""
    scene = scene_to_mapping(resolve_scene("env2"))
    t = np.linspace(0.0, 50.0, 2000)
    planned = np.column_stack([0.5 + 0.19 * t, 0.5 + np.sin(t / 8), np.full_like(t, -10.5)])
    runs, trajectories, series = {}, {}, {}
    for k, name in enumerate(controllers):
        offset = 0.02 * (k + 1) * np.exp(-t / 5)
        trajectories[name] = (planned + offset[:, None]).tolist()
        runs[name] = {"controller": name, "J": 0.05 + 0.01 * k, "rms_position_error_m": 0.01,
                      "max_position_error_m": 0.03, "final_position_error_m": 0.001,
                      "max_abs_thrust_N": 2.0, "saturated_fraction": 0.01}
        thrust = np.column_stack([np.sin(t / (3 + j)) * (3 if j == 0 else 1) for j in range(6)])
        series[name] = {"t_s": t.tolist(), "position_error_m": (offset * np.sqrt(3)).tolist(),
                        "attitude_rad": np.zeros((t.size, 3)).tolist(),
                        "attitude_d_rad": np.zeros((t.size, 3)).tolist(),
                        "thrust_N": np.clip(thrust, -2.0, 2.0).tolist(),
                        "saturated": (np.abs(thrust[:, 0]) >= 2.0).tolist()}
    doc = {"format": "uuvkit.track", "version": version, "scene": scene, "speed_m_s": 0.2,
           "knots": planned[::400].tolist(), "path_samples": planned.tolist(),
           **runs[controllers[0]], "runs": runs, "trajectory": trajectories[controllers[0]]}
    if version >= 2:
        doc |= {"trajectories": trajectories, "series": series,
                "thrust_limits_N": [[-2.0] * 6, [2.0] * 6]}
    return doc


def write_track(tmp_path: Path, name: str, doc: dict) -> Path:
    path = tmp_path / name / "track.json"
    path.parent.mkdir()
    path.write_text(json.dumps(doc))
    return path


def mission_findings(tmp_path: Path) -> Path:
    """check-mission's findings.json on the harbour: leg 0 unsafe near the pier."""
    scene = scene_to_mapping(resolve_scene("harbour"))
    points = [[-60.0, 50.0, -4.0], [0.0, 47.0, -4.0], [30.0, 46.0, -4.0], [60.0, 45.0, -4.0]]
    legs = []
    for k in range(3):
        legs.append({"leg": k, "from": points[k], "to": points[k + 1], "safe": k != 0,
                     "proven_margin_m": None if k == 0 else 0.5,
                     "min_clearance_m": 0.0002 if k == 0 else 1.5 + k,
                     "where": [-3.0, 47.2, -4.0] if k == 0 else points[k + 1]})
    doc = {"format": "uuvkit.mission-check", "version": 1, "mission": "mission.plan",
           "clearance_m": 1.0, "safe": False, "scene": scene, "waypoints": points,
           "legs": legs}
    path = tmp_path / "check" / "findings.json"
    path.parent.mkdir()
    path.write_text(json.dumps(doc))
    return path


def page_of(result: Path) -> Path:
    return view_report(read_results(result)).write_html(result.parent / "view.html")


def load(browser, page: Path):
    got = browser.load(page, REVIEW_TIMEOUT, width=WIDTH, height=HEIGHT,
                       probe=f"[{PROBE}, {VERDICT}]")
    got.probe, got.page = got.probe  # the views, and the verdict and legs
    assert got.errors == [] and got.status_state == "ready", got.status
    assert page.stat().st_size <= PAGE_LIMIT, f"{page}: {page.stat().st_size} bytes"
    return got


# ----------------------------------------------------------------------------- the tests
@pytest.mark.slow
def test_plan_page_opens_on_its_picture_with_every_layer_named(tmp_path, browser):
    page = page_of(harbour_path(tmp_path))
    got = load(browser, page)
    view3d, chart = got.probe[0], got.probe[1]
    assert view3d["webgl"] and not chart["webgl"]
    assert_in_first_screen(view3d)
    # the layers by their files' stems, the robust planner's path by its name, not "ica"
    layers = {"harbour-seabed", "pier", "hull", "robust path", "start", "goal"}
    assert_legend_names(view3d, layers)
    assert_legend_names(chart, layers)
    assert "ica" not in view3d["legend"]
    assert_start_and_goal_on_screen(got.views[0])
    # the chart reads latitude and longitude, and the summary is in words with units
    assert "54.3" in got.html and "\u00b0N" in got.html
    assert re.search(r"Path length 120.60 m", got.html)  # to the centimetre
    assert "Certified collision-free" in got.html


@pytest.mark.slow
def test_the_checks_fail_on_pages_built_to_fail_them(tmp_path, browser):
    """Negative controls: the 3-D view below a long table, layers without legend entries,
    a camera looking away from the scene."""
    views = read_results(harbour_path(tmp_path))
    old = Report("old layout")  # the table first, as the page opened before
    old.add_table("Summary", [{"field": f"f{k}", "value": k} for k in range(28)])
    review = view_report(views)
    spec = json.loads(review.views[0].spec)
    for trace in spec["data"]:
        if trace["type"] in ("surface", "mesh3d"):
            trace["showlegend"] = False  # plotly's default for surfaces and meshes
    old.add_view(spec, "harbour")
    away = json.loads(review.views[0].spec)
    # from outside the box, looking away from it (the box behind the camera)
    away["layout"]["scene"]["camera"] = {"eye": {"x": 4.0, "y": 4.0, "z": 0.4},
                                         "center": {"x": 6.0, "y": 6.0, "z": 0.4}}
    old.add_view(away, "looking away")
    page = old.write_html(tmp_path / "old.html")
    got = browser.load(page, REVIEW_TIMEOUT, width=WIDTH, height=HEIGHT, probe=PROBE)
    assert got.errors == []
    with pytest.raises(AssertionError, match="top|bottom|window-sized"):
        assert_in_first_screen(got.probe[0])
    with pytest.raises(AssertionError, match="not in the legend.*harbour-seabed.*hull.*pier"):
        assert_legend_names(got.probe[0], {"harbour-seabed", "pier", "hull"})
    assert_start_and_goal_on_screen(got.views[0])  # the same camera as the review page's
    with pytest.raises(AssertionError, match="start is not on screen"):
        assert_start_and_goal_on_screen(got.views[1])


@pytest.mark.slow
def test_track_page_shows_every_controller_with_time_plots(tmp_path, browser):
    page = page_of(write_track(tmp_path, "all", track_doc()))
    got = load(browser, page)
    assert_in_first_screen(got.probe[0])
    assert_every_controller(got.probe, ["pid", "t1", "it2"])
    thrust = got.probe[3]
    assert "saturated (at a limit)" in thrust["legend"]
    assert sum(t["name"] == "saturated" for t in thrust["traces"]) >= 1  # marks drawn
    assert_start_and_goal_on_screen(got.views[0])
    for name in ("pid:", "t1:", "it2:"):
        assert name in got.html  # one sentence per controller
    # negative control: a version-1 track.json of the same run without its CSVs holds the
    # first controller only, and the check says so
    old = page_of(write_track(tmp_path, "v1", track_doc(version=1)))
    got_old = load(browser, old)
    with pytest.raises(AssertionError, match="t1: 0 traces"):
        assert_every_controller(got_old.probe, ["pid", "t1", "it2"])


@pytest.mark.slow
def test_mission_page_says_the_verdict_first_and_lists_the_legs(tmp_path, browser, tables_of):
    page = page_of(mission_findings(tmp_path))
    got = load(browser, page)
    assert_verdict_first(got.page, got.probe)
    assert "UNSAFE: 1 of 3 legs" in got.page["verdict"]["text"]
    assert_in_first_screen(got.probe[0])
    assert_legend_names(got.probe[0], {"harbour-seabed", "pier", "hull", "UNSAFE leg 0",
                                       "closest approach of each leg"})
    legs = tables_of(got.html)["Legs"]
    assert_legs_table(got.page, legs, 3)
    assert got.page["legs"]["top"] < got.probe[1]["top"]  # the legs before the chart
    first = {c: (v, text) for c, v, text in legs[0]}
    assert float(first["length_m"][0]) == pytest.approx(np.hypot(60.0, 3.0))
    assert first["length_m"][1] == "60.07"  # to the centimetre
    assert first["safe"][0] == "false" and float(first["smallest_clearance_m"][0]) == 0.0002
    assert first["where (x, y, z m)"][1] == "-3.00, 47.20, -4.00"


@pytest.fixture(scope="module")
def harbour_flight(tmp_path_factory):
    """``uuvkit fly``'s flight.json of a mission past the pier, flown by the closed loop
    (BlueROV2, IT2FLC, 0.5 m/s, 0.5 m clearance): legs 0 and 1 pass too close."""
    from uuvkit.guidance.los import WaypointGuidance
    from uuvkit.simulation.flight import fly_route

    scene = resolve_scene("harbour")
    points = np.array([[-60.0, 50.0, -4.0], [0.0, 47.0, -4.0], [30.0, 46.0, -4.0],
                       [60.0, 45.0, -4.0]])
    guidance = WaypointGuidance(points=points, ground_speeds=np.full(3, 0.5))
    result = fly_route(guidance, scene=scene, vehicle="BlueROV2", controller="it2",
                       clearance=0.5)
    path = tmp_path_factory.mktemp("fly") / "flight.json"
    path.write_text(json.dumps({**result.to_json(), "scene": scene_to_mapping(scene)}))
    return path


@pytest.mark.slow
def test_fly_page_says_the_verdict_first_and_lists_the_legs(harbour_flight, browser,
                                                           tables_of):
    flight = json.loads(harbour_flight.read_text())
    got = load(browser, page_of(harbour_flight))
    assert_verdict_first(got.page, got.probe)
    assert got.page["verdict"]["text"].startswith("FAILED: arrived after 236 s")
    assert "does NOT keep 1.00 m" in got.page["verdict"]["text"]
    assert_in_first_screen(got.probe[0])
    layers = {"harbour-seabed", "pier", "hull", "mission", "flown track",
              "closest approach on each leg", "start", "goal"}
    assert_legend_names(got.probe[0], layers)
    assert_legend_names(got.probe[1], layers)
    assert_start_and_goal_on_screen(got.views[0])
    legs = tables_of(got.html)["Legs"]
    assert_legs_table(got.page, legs, 3)
    rows = [{c: v for c, v, _ in row} for row in legs]
    # the legs' smallest clearances, measured at the track's recorded samples (every 0.1 s
    # at 0.5 m/s: 5 cm apart), come within a centimetre of the flight's own at full rate
    smallest = min(float(r["smallest_clearance_m"]) for r in rows)
    flown = flight["measured_min_margin_m"]
    assert flown - 1e-9 <= smallest <= flown + 0.01
    assert [r["safe"] for r in rows] == [
        "true" if float(r["smallest_clearance_m"]) >= 0 else "false" for r in rows]
    assert rows[0]["safe"] == "false"  # past the pilings


@pytest.mark.slow
def test_the_verdict_and_legs_checks_fail_on_a_page_built_to_fail_them(tmp_path, browser,
                                                                      tables_of):
    """Negative controls: the mission page without its verdict, its legs table among the
    details (after the chart) and without the smallest clearance."""
    from uuvkit.report.tables import Table

    review = view_report(read_results(mission_findings(tmp_path)))
    review.banner = None
    review.lead_tables.clear()
    legs = next(t for t in review.tables if t.name == "Legs")
    keep = [c for c in legs.columns if c != "smallest_clearance_m"]
    review.tables[review.tables.index(legs)] = Table.from_rows(
        "Legs", [{c: row[c] for c in keep} for row in legs.as_dicts()], columns=keep)
    got = load(browser, review.write_html(tmp_path / "bad.html"))
    with pytest.raises(AssertionError, match="no verdict"):
        assert_verdict_first(got.page, got.probe)
    with pytest.raises(AssertionError, match="smallest_clearance_m|where"):
        assert_legs_table(got.page, tables_of(got.html)["Legs"], 3)
    assert got.page["legs"]["top"] > got.probe[1]["top"]  # below the chart, in the details


def test_the_report_opens_on_its_verdict_table():
    """A report's first thing after its header is the claims table; every section folds."""
    from uuvkit.report.html import render_html

    report = Report("r", introduction="intro")
    for k in range(30):
        report.add_table(f"t{k}", [{"a": k}])
    report.add_claim("c", True, {"x": 1.0})
    text = render_html(report)
    body = text[text.index("<main>"):]
    assert body.index('id="claims"') < body.index('id="tables"')
    assert body.count('<details class="section"') == 2
    assert 'id="toc"' in text and 'href="#claims"' in text


@pytest.mark.slow
def test_a_flight_without_leg_indices_shows_no_clearances_rather_than_wrong_ones(
        harbour_flight, tmp_path):
    flight = json.loads(harbour_flight.read_text())
    for broken in (["a"] * len(flight["track"]["leg"]), flight["track"]["leg"][:-1], None):
        flight["track"]["leg"] = broken
        path = tmp_path / "flight.json"
        path.write_text(json.dumps(flight))
        review = view_report(read_results(path))
        legs = next(t for t in review.tables if t.name == "Legs").as_dicts()
        assert len(legs) == 3 and all(row["smallest_clearance_m"] is None for row in legs)
        assert "closest approach on each leg" not in review.views[0].spec


def test_pages_read_both_names_of_the_clearances() -> None:
    """Version 2 of flight.json / findings.json names the clearances apart; a version-1 file's
    names are still read, and a version-2 name wins over an old one beside it."""
    from uuvkit.report.pages.common import field_of, scalar_of

    old = {"clearance_m": 0.25, "min_clearance_m": -0.5, "clearance_bound_m": None}
    new = {"extra_clearance_m": 0.75, "measured_min_margin_m": 1.5, "proven_min_margin_m": 1.25}
    assert [scalar_of(old, k) for k in new] == [0.25, -0.5, None]
    assert [scalar_of(new, k) for k in new] == [0.75, 1.5, 1.25]
    assert field_of({**old, **new}, "extra_clearance_m") == 0.75
    assert field_of({}, "measured_min_margin_m") is None
