"""One colour per optimiser and controller, colour-blind safe, told apart where shown together."""

from __future__ import annotations

import itertools
import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from uuvkit.report.colours import (
    DICHROMACY,
    MIN_DELTA_E,
    MIN_DELTA_E_DICHROMAT,
    OKABE_ITO,
    SERIES_COLOURS,
    SHOWN_TOGETHER,
    as_seen_with,
    assign_colours,
    delta_e76,
    lab,
    series_key,
)

sys.path.insert(0, str(Path(__file__).parent))


def test_lab_and_delta_e_match_published_values():
    # sRGB red, green, blue in L*a*b* (D65), Lindbloom's calculator: (53.24, 80.09, 67.20),
    # (87.73, -86.18, 83.18), (32.30, 79.19, -107.86)
    for colour, expected in (("#ff0000", (53.24, 80.09, 67.20)),
                             ("#00ff00", (87.73, -86.18, 83.18)),
                             ("#0000ff", (32.30, 79.19, -107.86))):
        assert lab(colour) == pytest.approx(expected, abs=0.05)
    assert delta_e76("#000000", "#ffffff") == pytest.approx(100.0, abs=1e-4)
    assert delta_e76("#0072b2", "#0072b2") == 0.0


def test_every_pair_shown_together_differs_by_the_minimum():
    for group in SHOWN_TOGETHER:
        for a, b in itertools.combinations(group, 2):
            assert delta_e76(SERIES_COLOURS[a], SERIES_COLOURS[b]) >= MIN_DELTA_E, (a, b)
            for kind in DICHROMACY:
                seen = [as_seen_with(SERIES_COLOURS[n], kind) for n in (a, b)]
                assert delta_e76(*seen) >= MIN_DELTA_E_DICHROMAT, (a, b, kind)
    assert set(SERIES_COLOURS.values()) <= set(OKABE_ITO.values())


def test_the_old_pair_of_abc_and_it2_fails_the_check():
    """Negative control: plotly's green (abc) and cyan (it2), which the pages used before,
    are two bright blue-greens that a tritanope cannot tell apart."""
    green, cyan = "#00cc96", "#19d3f3"
    seen = [delta_e76(as_seen_with(green, k), as_seen_with(cyan, k)) for k in DICHROMACY]
    assert min(seen) < MIN_DELTA_E_DICHROMAT


def test_dichromacy_keeps_greys_and_the_simulation_is_machados():
    for grey in ("#000000", "#777777", "#ffffff"):
        for kind in DICHROMACY:
            assert delta_e76(as_seen_with(grey, kind), grey) < 1.0  # each row sums to 1
    # a deuteranope sees red and green nearly alike (Machado et al. 2009, Fig. 1), a
    # normal viewer does not
    assert delta_e76("#ff0000", "#00ff00") > 80
    assert delta_e76(as_seen_with("#ff0000", "deuteranopia"),
                     as_seen_with("#00a000", "deuteranopia")) < 25


def test_names_find_their_series_and_others_take_free_colours():
    assert [series_key(n) for n in ("ica best path", "paper's ICA", "ICA variant 'x'",
                                    "IT2FLC", "t1 trajectory", "CMA-ES", "ica-tuned",
                                    "robust path", "pidgin")] == [
        "ica", "ica", "ica", "it2", "t1", "cmaes", "ica", None, None]
    colours = assign_colours(["planned path", "pid", "t1", "it2", "mission"])
    assert colours["pid"] == SERIES_COLOURS["pid"] and colours["it2"] == SERIES_COLOURS["it2"]
    assert len(set(colours.values())) == 5  # the two unnamed ones take colours nobody has


def test_the_reproduction_view_draws_each_series_in_its_own_colour():
    from uuvkit.report.view3d import scene_figure
    from uuvkit.scene import preset, scene_to_mapping

    line = np.column_stack([np.linspace(0.5, 9.5, 20), np.full(20, 0.5), np.full(20, -10.5)])
    paths = {f"{a} best path": line for a in ("ica", "pso", "abc")}
    trajectories = {f"{c} trajectory": line + 0.1 for c in ("pid", "t1", "it2")}
    figure = scene_figure(scene_to_mapping(preset("env1")), paths, trajectories)
    drawn = {t.name: t.line.color for t in figure.data if t.name in {*paths, *trajectories}}
    assert drawn == {name: SERIES_COLOURS[name.split()[0]] for name in [*paths, *trajectories]}
    for a, b in itertools.combinations(drawn.values(), 2):
        assert delta_e76(a, b) >= MIN_DELTA_E


def test_the_track_pages_time_plots_use_each_controllers_colour(tmp_path):
    from test_review_pages import page_of, track_doc, write_track

    page = page_of(write_track(tmp_path, "all", track_doc())).read_text()
    specs = [json.loads(text) for text in re.findall(
        r'<script type="application/json" id="[^"]+">(.*?)</script>', page, re.S)]
    seen = {}
    for spec in specs:
        for trace in spec["data"]:
            colour = (trace.get("line") or {}).get("color")
            if trace.get("name") in ("pid", "t1", "it2") and colour:
                seen.setdefault(trace["name"], set()).add(colour)
    assert seen == {c: {SERIES_COLOURS[c]} for c in ("pid", "t1", "it2")}
