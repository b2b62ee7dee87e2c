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


def test_tune_takes_vehicle_like_plan_and_model_is_deprecated() -> None:
    from uuvkit.errors import ParameterError
    from uuvkit.guidance import TuningReferenceSpec
    from uuvkit.simulation.tuning import TuningSetup

    setup = TuningSetup(reference=TuningReferenceSpec(duration=2.0), evaluations=3)
    heavy = uuvkit.tune("pid", setup=setup, vehicle="BlueROV2-Heavy")
    default = uuvkit.tune("pid", setup=setup)
    assert heavy.vehicle == "BlueROV2-Heavy" and default.vehicle == "mUUV-WJ-1"
    assert heavy.initial_J != default.initial_J  # another vehicle really was tuned
    with pytest.warns(DeprecationWarning, match=r"tune\(model=\) is deprecated: use vehicle="):
        old = uuvkit.tune("pid", setup=setup, model="BlueROV2-Heavy")
    np.testing.assert_array_equal(old.history, heavy.history)
    with pytest.warns(DeprecationWarning), pytest.raises(ParameterError, match="vehicle= only"):
        uuvkit.tune("pid", setup=setup, vehicle="BlueROV2", model="BlueROV2-Heavy")


def test_simulate_names_its_vehicles_vehicle_and_nominal_vehicle() -> None:
    from uuvkit import vehicle
    from uuvkit.control import PIDParams
    from uuvkit.guidance import TuningReferenceSpec, tuning_reference

    model = vehicle.preset("mUUV-WJ-1")
    reference = tuning_reference(TuningReferenceSpec(duration=2.0))
    pid = PIDParams.hand_tuned(model)
    run = uuvkit.simulate(vehicle=model, controller=pid, reference=reference,
                          nominal_vehicle=model)
    with pytest.warns(DeprecationWarning, match="use nominal_vehicle="):
        old = uuvkit.simulate(model, pid, reference, nominal_model=model)
    np.testing.assert_array_equal(old.states, run.states)
    with pytest.raises(TypeError, match="'model'"):
        uuvkit.simulate(model=model, controller=pid, reference=reference)


def test_no_entry_point_names_the_vehicle_model() -> None:
    import inspect

    for name in ("plan", "track", "tune", "fly", "survey", "simulate"):
        signature = inspect.signature(getattr(uuvkit, name))
        assert "vehicle" in signature.parameters, name
        for old in (p for p in signature.parameters.values() if "model" in p.name):
            # only the deprecated spellings remain: keyword-only, unset, documented as such
            assert old.kind is inspect.Parameter.KEYWORD_ONLY and old.default is None, name
            assert f"{old.name}\n        Deprecated name of" in getattr(uuvkit, name).__doc__
