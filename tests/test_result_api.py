"""The public results' rows of issue 26: one vehicle keyword, honest success, short reprs."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import uuvkit
from uuvkit.optimize import Budget
from uuvkit.scene import Box, Scene

START, GOAL = (0.0, 0.0, -5.0), (10.0, 0.0, -5.0)
BOUNDS = {"bounds_min": (-1.0, -5.0, -10.0), "bounds_max": (11.0, 5.0, 0.0)}


def test_a_path_that_collides_is_no_success_and_the_message_says_why() -> None:
    # a wall across the whole box: every path from start to goal goes through it
    wall = Scene(name="wall", start=START, goal=GOAL,
                 obstacles=(Box(min=(4.0, -6.0, -11.0), max=(6.0, 6.0, 1.0)),), **BOUNDS)
    result = uuvkit.plan(wall, budget=Budget.iterations(2), population=4, seed=0)
    inside = (result.samples[:, 0] > 4.0) & (result.samples[:, 0] < 6.0)
    assert inside.any()  # the independent check: samples inside the wall
    assert not result.collision_free and result.success is False
    assert "NOT proven collision-free" in result.message
    assert result.certification.proven_min_margin_m is None
    assert result.certification.measured_min_margin_m < 0.0


def test_a_certified_path_is_a_success_and_its_repr_is_one_short_line() -> None:
    result = uuvkit.plan("env1", mode="robust")
    assert result.collision_free and result.success
    text = repr(result)
    assert "\n" not in text and len(text) < 200 and "open-water" in text and "success=True" in text
    assert "obstacles" not in text and "samples" not in text  # no scene or array dump


def test_track_takes_vehicle_like_plan_and_model_is_deprecated() -> None:
    knots = np.array([[0.5, 0.5, -10.5], [2.0, 0.5, -10.5], [4.0, 0.5, -10.5]])
    run = uuvkit.track(knots, "it2", vehicle="BlueROV2", hold=1.0)
    # the BlueROV2's cruise speed (0.5 m/s), not the default vehicle's 0.2 m/s
    speed = np.linalg.norm(np.diff(run.reference.position, axis=0), axis=1) / run.reference.dt
    assert np.max(speed) == pytest.approx(0.5, rel=1e-2)
    with pytest.warns(DeprecationWarning, match="vehicle="):
        old = uuvkit.track(knots, "it2", model="BlueROV2", hold=1.0)
    np.testing.assert_array_equal(old.states, run.states)
    assert run.success and "reached the goal" in run.message
    text = repr(run)
    assert "\n" not in text and len(text) < 120 and "success=True" in text


def test_track_defaults_to_the_plans_vehicle() -> None:
    planned = uuvkit.plan("env1", budget=Budget.iterations(5), population=10, vehicle="BlueROV2")
    assert planned.vehicle.name == "BlueROV2"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run = uuvkit.track(planned, "it2", hold=1.0)
    speed = np.linalg.norm(np.diff(run.reference.position, axis=0), axis=1) / run.reference.dt
    assert np.max(speed) == pytest.approx(0.5, rel=1e-2)


def test_a_run_that_ends_off_the_goal_is_no_success() -> None:
    from dataclasses import replace

    knots = np.array([[0.5, 0.5, -10.5], [2.0, 0.5, -10.5], [4.0, 0.5, -10.5]])
    run = uuvkit.track(knots, "it2", hold=1.0)
    states = run.states.copy()
    states[-1, 0] += 1.0  # the last sample 1 m past the goal: beyond the 0.5 m tolerance
    off = replace(run, states=states)
    assert off.success is False and "did NOT reach the goal" in off.message


def test_the_track_command_flies_the_plans_vehicle(tmp_path, capsys) -> None:
    from uuvkit.cli.main import main

    plan_dir, track_dir = tmp_path / "plan", tmp_path / "track"
    assert main(["plan", "env1", "--iterations", "5", "--population", "10", "--vehicle",
                 "BlueROV2", "--out", str(plan_dir), "--no-figures"]) == 0
    capsys.readouterr()
    assert main(["track", str(plan_dir / "path.json"), "--controller", "it2", "--out",
                 str(track_dir), "--no-figures"]) == 0
    assert capsys.readouterr().out.startswith("BlueROV2 at 0.5 m/s")
