"""Survey missions (issue 24): the coverage definition of docs/survey.md checked against closed
forms, a finer Monte Carlo and the geometry of a constant-depth baseline; the certificate on
relief with pilings; the pieces (envelope, cells, variants) against brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.planning.survey_helpers import flat, slope, survey_scene

import uuvkit
from uuvkit.planning.survey.lines import Cell, decompose, line_spacing, swath_width
from uuvkit.planning.survey.profile import envelope
from uuvkit.planning.survey.route import order_cells, reversed_variant, tour_length

RECTANGLE = "10,5 50,5 50,35 10,35"  # 40 m x 30 m inside the 60 m x 40 m scene


def test_rectangle_flat_seabed_matches_the_closed_form(tmp_path):
    # overlap -0.5: strips W wide, 1.5 W apart: n W L of strips plus the turns' share of the
    # gaps beside the edges they run along (radius W / 2, the gap's width), nothing else
    scene = survey_scene(tmp_path, flat(20.0))
    altitude, fov = 4.0, 60.0
    result = uuvkit.survey(scene, RECTANGLE, altitude=altitude, fov=fov, overlap=-0.5, angle=0,
                           grid_step=0.1)
    width = swath_width(altitude, fov)
    assert result.spacing_m == pytest.approx(1.5 * width)
    lines = math.ceil(30.0 / result.spacing_m)
    assert result.lines == lines and result.cells == 1 and result.gaps == ()
    pitch = 30.0 / lines  # the lines' actual spacing (module docstring of lines.py)
    gap = pitch - width
    assert gap > 0
    covered = lines * width * 40.0 + (lines - 1) * (width / 2.0) * gap
    assert result.coverage == pytest.approx(covered / 1200.0, abs=0.005)
    assert result.surveyable_area_m2 == pytest.approx(1200.0)
    assert result.certified


def test_full_overlap_covers_the_rectangle_and_length_is_lines_plus_turns(tmp_path):
    scene = survey_scene(tmp_path, flat(20.0))
    result = uuvkit.survey(scene, RECTANGLE, altitude=4.0, fov=60.0, angle=90)
    assert result.coverage > 0.999
    n = result.lines
    assert n == math.ceil(40.0 / line_spacing(4.0, 60.0, 0.2))
    # lines along y (30 m each) plus n - 1 turns of one pitch: the spline rounds the corners
    expected = n * 30.0 + (n - 1) * 40.0 / n
    assert result.length == pytest.approx(expected, rel=0.01)
    assert result.travel_time_s == pytest.approx(result.length / result.speed_m_s, rel=1e-3)


def test_estimator_agrees_with_a_finer_monte_carlo(tmp_path):
    # a holed area over a slope at constant depth: partly covered, edges everywhere
    scene = survey_scene(tmp_path, slope(-20.0, 0.1))
    area = {"type": "Polygon", "coordinates": [[[5, 5], [55, 5], [55, 35], [5, 35], [5, 5]],
                                               [[25, 15], [35, 15], [35, 25], [25, 25],
                                                [25, 15]]]}
    from shapely.geometry import Polygon

    polygon = Polygon(area["coordinates"][0], [area["coordinates"][1]])
    result = uuvkit.survey(scene, polygon, altitude=4.0, fov=70.0, depth=14.0, angle=90)
    rng = np.random.default_rng(3)
    points = rng.uniform([5, 5], [55, 35], size=(60_000, 2))
    import shapely

    points = points[shapely.contains_xy(polygon, points[:, 0], points[:, 1])]
    path = uuvkit.planning.SplinePath(result.path.knots)
    samples = path.resample(0.05)
    altitude = samples[:, 2] - (-20.0 + 0.1 * samples[:, 0])
    band = (altitude >= 3.0) & (altitude <= 5.0)
    from scipy.spatial import cKDTree

    # the definition at random points against the path 5 cm apart (the grid's points and
    # spacing are the estimator's own)
    hits = cKDTree(points).query_ball_point(samples[band, :2],
                                            altitude[band] * math.tan(math.radians(35.0)))
    covered = np.zeros(points.shape[0], dtype=bool)
    covered[np.unique(np.concatenate([np.asarray(h, dtype=int) for h in hits]))] = True
    monte_carlo = covered.mean()
    assert 0.2 < monte_carlo < 0.8  # a real test of the edges, not of an all-covered area
    assert result.coverage == pytest.approx(monte_carlo, abs=0.015)


def test_constant_depth_over_a_slope_loses_what_the_geometry_predicts(tmp_path):
    # seabed -20 + 0.1 x; at z = -13 the altitude is 7 - 0.1 x, in [A - T, A + T] = [3, 5]
    # for x in [20, 40]; lines along y see strips a tan(fov / 2) either side; overlap 0.5
    # makes the in-band strips overlap, so the covered set is one x-interval (up to the
    # turns' corners, a few m^2)
    scene = survey_scene(tmp_path, slope(-20.0, 0.1))
    area = "0,0 60,0 60,40 0,40"
    base = uuvkit.survey(scene, area, altitude=4.0, fov=70.0, overlap=0.5, depth=13.0,
                         angle=90, grid_step=0.1)
    xs = np.array([line.start[0] for line in base.path.survey.lines])
    a = 7.0 - 0.1 * xs
    seen = (a >= 3.0) & (a <= 5.0)
    r = a[seen] * math.tan(math.radians(35.0))
    low, high = max(0.0, float(np.min(xs[seen] - r))), min(60.0, float(np.max(xs[seen] + r)))
    predicted = (high - low) / 60.0
    assert 0.3 < predicted < 0.5
    assert base.coverage == pytest.approx(predicted, abs=0.01)
    follow = uuvkit.survey(scene, area, altitude=4.0, fov=70.0, overlap=0.5, angle=90)
    assert follow.coverage > 0.99 and follow.certified
    assert len(base.gaps) > 0 and not follow.gaps


PILINGS = "".join(
    f'[[obstacles]]\ntype = "cylinder"\ncenter = [{x}, {y}, -10.0]\nradius = 0.4\n'
    f"length = 20.0\n" for x, y in ((20.0, 15.0), (30.0, 22.0), (41.0, 12.0)))


def test_clearance_is_certified_on_relief_with_pilings_inside_the_area(tmp_path):
    def relief(x, y):
        return -18.0 + 2.0 * np.sin(x / 6.0) * np.cos(y / 5.0) + 0.05 * x

    scene = survey_scene(tmp_path, relief, obstacles=PILINGS, clearance=0.3)
    result = uuvkit.survey(scene, RECTANGLE, altitude=3.0, fov=70.0, clearance=0.5)
    assert result.certified and result.success
    loaded = uuvkit.scene.resolve_scene(str(scene))
    samples = uuvkit.planning.SplinePath(result.path.knots).resample(0.02)
    # independently: every sample beyond both clearances from seabed, pilings and bounds
    assert float(np.min(loaded.field(clearance=0.5)(samples))) > 0.0
    for x, y in ((20.0, 15.0), (30.0, 22.0), (41.0, 12.0)):
        assert float(np.min(np.hypot(samples[:, 0] - x, samples[:, 1] - y))) > 0.4 + 0.8
    # the footprints are left out of the area and the rest is covered
    assert result.surveyable_area_m2 == pytest.approx(1200.0 - 3 * math.pi * 1.2**2, rel=0.01)
    assert result.coverage > 0.97


def test_survey_names_its_three_clearances_apart_in_the_cli_and_survey_json(tmp_path, capsys):
    import json

    from uuvkit.cli.main import main

    def relief(x, y):
        return -18.0 + 2.0 * np.sin(x / 6.0) * np.cos(y / 5.0) + 0.05 * x

    scene = survey_scene(tmp_path, relief, obstacles=PILINGS, clearance=0.3)
    out = tmp_path / "out"
    assert main(["survey", str(scene), "--area", RECTANGLE, "--altitude", "3", "--fov", "70",
                 "--clearance", "0.5", "--angle", "0", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    document = json.loads((out / "survey.json").read_text())
    path = json.loads((out / "path.json").read_text())
    assert document["version"] == 2
    assert not {"certified", "min_clearance_m", "clearance_m"} & set(document)
    cert = document["certification"]
    assert cert == path["certification"]  # one record, the path's own
    assert (cert["scene_clearance_m"], cert["extra_clearance_m"]) == (0.3, 0.5)
    assert cert["certified_distance_m"] == pytest.approx(0.8)
    assert cert["certified"] and cert["proven_min_margin_m"] >= 0.5
    # the measured margin, independently: the scene's field on 2 cm samples of the spline
    loaded = uuvkit.scene.resolve_scene(str(scene))
    samples = uuvkit.planning.SplinePath(np.asarray(path["knots"])).resample(0.02)
    measured = float(np.min(loaded.field()(samples)))
    assert cert["measured_min_margin_m"] == pytest.approx(measured, abs=2e-3)
    assert cert["proven_min_margin_m"] <= cert["measured_min_margin_m"]
    # the CLI line says each by its name, as `uuvkit plan` does
    assert ("certified) at 0.8 m from every obstacle and the seabed (scene clearance 0.3 m + "
            "extra clearance (--clearance) 0.5 m); proven margin >= ") in text
    assert f"measured margin {cert['measured_min_margin_m']:.4f} m beyond the scene" in text
    assert "min_clearance" not in text and "smallest margin" not in text
    # the survey goes through the coverage objective: its path says so and its angle is the
    # objective's choice among the measured sweeps
    assert path["objective"] == "coverage" and path["cost"] == document["travel_time_s"]
    times = [tuple(t) for t in document["angle_times_s"]]
    assert document["angle_deg"] == min(times, key=lambda t: t[1])[0] == 0.0
    assert uuvkit.planning.PlanResult.from_json(path).objective == "coverage"


def test_envelope_is_the_lowest_climbable_curve_above_the_target():
    rng = np.random.default_rng(0)
    s = np.cumsum(rng.uniform(0.1, 1.0, 300))
    target = np.cumsum(rng.normal(0.0, 1.0, 300))
    g = 0.4
    z = envelope(s, target, g)
    brute = np.max(target[None, :] - g * np.abs(s[:, None] - s[None, :]), axis=1)
    np.testing.assert_allclose(z, brute, atol=1e-12)
    assert np.all(z >= target - 1e-12)
    assert np.all(np.abs(np.diff(z)) <= g * np.diff(s) + 1e-9)


def test_a_hole_splits_the_sweep_into_four_cells():
    from shapely.geometry import LineString, Polygon

    region = Polygon([(0, 0), (30, 0), (30, 20), (0, 20)], [[(10, 8), (20, 8), (20, 12),
                                                             (10, 12)]])
    cells = decompose(region, 0.0, 1.0)
    assert len(cells) == 4  # below, left, right, above the hole
    assert sum(c.lines.shape[0] for c in cells) == 20 + 4  # 20 lines, 4 of them split in two
    for cell in cells:
        for (a, b) in cell.lines:
            assert region.buffer(1e-9).contains(LineString([a, b]))


@pytest.mark.parametrize("count", [1, 2, 3, 6])
def test_reversed_variant_flies_the_same_lines_backwards(count):
    lines = np.array([[[0.0, y], [10.0, y]] for y in range(count)], dtype=float)
    cell = Cell(lines=lines)
    for variant in range(4):
        back = cell.traversal(reversed_variant(count, variant))
        np.testing.assert_array_equal(back, cell.traversal(variant)[::-1, ::-1])


def test_tour_is_no_longer_than_any_single_nearest_neighbour_start():
    rng = np.random.default_rng(5)
    cells = []
    for _ in range(9):
        x, y = rng.uniform(0, 100, 2)
        cells.append(Cell(lines=np.array([[[x, y + k], [x + 8, y + k]] for k in range(3)])))
    tour = order_cells(cells)
    assert sorted(c for c, _ in tour) == list(range(9))
    assert tour_length(cells, tour) <= tour_length(cells, [(c, 0) for c in range(9)])
