"""track.json as a file: `uuvkit track` writes the vehicle and, per run, the largest thrust,
the saturated fraction and the peak yaw rate asked, and TrackResult reads them back."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.cli.main import main
from uuvkit.errors import InvalidInputError
from uuvkit.io import atomic_write_json, read_json
from uuvkit.scene import preset, scene_to_mapping
from uuvkit.simulation import TrackResult, track_path
from uuvkit.simulation.closed_loop import SimulationOptions
from uuvkit.simulation.tuning import shipped_params

#: A path with a knot 0.1 m from the start (the near-cusp of issue 12): the tangent heading
#: swings at once, so the guidance's yaw-rate limit is reached.
KNOTS = np.array([[0.5, 0.5, -10.5], [0.55, 0.6, -10.5], [1.5, -0.5, -10.4], [2.5, 0.5, -10.4]])


def test_uuvkit_track_writes_what_track_json_reads_back(tmp_path) -> None:
    out = tmp_path / "track"
    assert main(["track", "open-water", "--iterations", "3", "--controller", "pid,it2",
                 "--out", str(out), "--no-figures"]) == 0
    doc = read_json(out / "track.json")
    assert doc["vehicle"] == "mUUV-WJ-1"
    back = TrackResult.from_json(doc, source="track.json")
    assert back.vehicle == "mUUV-WJ-1" and list(back.runs) == ["pid", "it2"]
    for run in back.runs.values():
        for key in ("max_abs_thrust_N", "saturated_fraction", "peak_yaw_rate_demand_rad_s",
                    "J_first_second_share"):
            assert isinstance(run[key], float)
        assert 0.0 < run["max_abs_thrust_N"] <= 3.0 + 1e-9  # within the 3 N jets
    # the headline run's figures sit at the top of the file too
    assert doc["max_abs_thrust_N"] == back.runs["pid"]["max_abs_thrust_N"]


def test_the_figures_in_the_file_are_the_runs(tmp_path) -> None:
    tight = SimulationOptions(thrust_limit=0.3)  # saturates, so the fraction is not 0
    runs = {"pid": track_path(KNOTS, shipped_params("pid"), hold=1.0, options=tight),
            "it2": track_path(KNOTS, shipped_params("it2"), hold=1.0)}
    tracked = TrackResult.from_runs(scene=scene_to_mapping(preset("open-water")), knots=KNOTS,
                                    speed=0.2, results=runs, vehicle="mUUV-WJ-1")
    path = atomic_write_json(tmp_path / "track.json", tracked.to_json())
    back = TrackResult.from_json(read_json(path), source=str(path))
    assert back.vehicle == "mUUV-WJ-1"
    pid, it2 = back.runs["pid"], back.runs["it2"]
    res = runs["pid"]
    assert pid["max_abs_thrust_N"] == float(np.max(np.abs(res.thrusts))) == pytest.approx(0.3)
    assert pid["saturated_fraction"] == float(np.mean(res.saturated())) > 0.0
    assert it2["max_abs_thrust_N"] > 0.3  # not held to the tighter limit
    peak = float(np.max(np.abs(res.reference.attitude_rate[:, 2])))
    assert pid["peak_yaw_rate_demand_rad_s"] == peak == pytest.approx(0.5)  # the rate limit
    assert back.to_json() == read_json(path)


def test_a_bad_vehicle_or_run_figure_names_the_field(tmp_path) -> None:
    runs = {"pid": track_path(KNOTS, shipped_params("pid"), hold=1.0)}
    doc = TrackResult.from_runs(scene=scene_to_mapping(preset("open-water")), knots=KNOTS,
                                speed=0.2, results=runs).to_json()
    assert doc["vehicle"] == "mUUV-WJ-1"  # the default preset's name
    cases = [({"vehicle": ""}, "vehicle"),
             ({"runs": {"pid": {**doc["runs"]["pid"], "saturated_fraction": 1.5}}},
              "runs.pid.saturated_fraction"),
             ({"runs": {"pid": {**doc["runs"]["pid"], "max_abs_thrust_N": "3"}}},
              "runs.pid.max_abs_thrust_N"),
             ({"channels_off": ["tilt"]}, "channels_off"),
             ({"channels_off": "pitch"}, "channels_off")]
    for change, field in cases:
        with pytest.raises(InvalidInputError) as info:
            TrackResult.from_json({**doc, **change}, source="t.json")
        assert info.value.field == field
    # a track.json written before the vehicle was recorded still reads, without one
    old = {k: v for k, v in doc.items() if k != "vehicle"}
    assert TrackResult.from_json(old).vehicle is None


def test_track_json_says_which_channels_were_off(tmp_path) -> None:
    """BlueROV2 has no pitch authority (rank-5 B): track.json records its pitch channel off,
    mUUV-WJ-1's file records none."""
    out = tmp_path / "track"
    assert main(["track", "open-water", "--iterations", "3", "--controller", "pid",
                 "--vehicle", "BlueROV2", "--out", str(out), "--no-figures"]) == 0
    doc = read_json(out / "track.json")
    assert doc["channels_off"] == ["pitch"]
    assert TrackResult.from_json(doc).channels_off == ("pitch",)
    runs = {"pid": track_path(KNOTS, shipped_params("pid"), hold=1.0)}
    doc = TrackResult.from_runs(scene=scene_to_mapping(preset("open-water")), knots=KNOTS,
                                speed=0.2, results=runs).to_json()
    assert doc["channels_off"] == []
    older = {k: v for k, v in doc.items() if k != "channels_off"}  # written before the field
    assert TrackResult.from_json(older).channels_off == ()
