"""The shipped tuned controllers meet issue 4's tracking targets on every environment's path."""

from __future__ import annotations

import numpy as np
import pytest

import uuvkit
from uuvkit.optimize import Budget
from uuvkit.simulation.tracking import track_path
from uuvkit.simulation.tuning import shipped_params


@pytest.fixture(scope="module")
def paths():
    return {env: uuvkit.plan(env, algorithm="ica", budget=Budget.iterations(200), seed=3).knots
            for env in ("open-water", "two-cylinders", "holed-wall")}


@pytest.mark.parametrize("controller", ["pid", "t1", "it2"])
def test_tuned_controllers_track_within_5_cm(paths, controller):
    params = shipped_params(controller)
    assert params != type(params).hand_tuned()  # the shipped ones are really tuned
    for env, knots in paths.items():
        run = track_path(knots, params)
        summary = run.summary(settle_time=5.0)
        assert summary["rms_position_error_m"] <= 0.05, env
        assert summary["final_position_error_m"] <= 0.05, env
        goal = np.asarray(knots[-1])
        assert np.linalg.norm(run.states[-1, :3] - goal) <= 0.05, env
        assert run.t[-1] == pytest.approx(run.reference.duration)


ENVIRONMENTS = ("open-water", "two-cylinders", "holed-wall")


@pytest.fixture(scope="module")
def robust_paths():
    return {env: uuvkit.plan(env, mode="robust", clearance=0.1, seed=1)
            for env in ENVIRONMENTS}


@pytest.mark.slow
@pytest.mark.parametrize("name", ["mUUV-WJ-1", "BlueROV2-Heavy", "BlueROV2"])
@pytest.mark.parametrize("controller", ["pid", "t1", "it2"])
def test_every_preset_tracks_the_robust_paths_at_its_cruise_speed(robust_paths, name,
                                                                    controller):
    from uuvkit import vehicle

    model = vehicle.preset(name)
    params = shipped_params(controller, name)
    assert params != type(params).hand_tuned(model)  # tuned on this vehicle
    for env, planned in robust_paths.items():
        run = track_path(planned, controller, vehicle=model)
        speed = np.linalg.norm(np.diff(run.reference.position, axis=0), axis=1) / run.reference.dt
        assert np.max(speed) == pytest.approx(model.params.cruise_speed, rel=1e-2), env
        assert run.summary(settle_time=5.0)["rms_position_error_m"] <= 0.05, (env, name)
        # (the thrusts the loop applies are clipped to the limits by construction; that the
        # allocation keeps them before any clip is tests/vehicle/test_constrained_allocation.py)


def test_tuning_a_vehicle_without_pitch_authority_leaves_its_pitch_gains_alone():
    """BlueROV2: pitch is off, so J has no pitch term, its reference holds level, and
    Nelder-Mead never moves the pitch channel's gains (they only feed a masked tau)."""
    from uuvkit import vehicle
    from uuvkit.control import PIDParams
    from uuvkit.guidance import TuningReferenceSpec
    from uuvkit.simulation.tuning import (
        AxisWeights,
        TuningSetup,
        tune,
        vehicle_weights,
    )

    model = vehicle.preset("BlueROV2")
    weights = vehicle_weights(model)
    assert isinstance(weights, AxisWeights) and weights.off == (4,)
    assert weights.p_diagonal().tolist() == [1, 1, 1, 1, 0, 1]
    assert weights.thrust == pytest.approx(1e-3 * (3.0 / (5.25 * 9.80665)) ** 2)
    assert vehicle_weights(vehicle.preset()).thrust == 1e-3  # mUUV-WJ-1 unchanged
    setup = TuningSetup(evaluations=40, reference=TuningReferenceSpec(duration=2.0))
    result = tune("pid", setup=setup, vehicle=model)
    start = PIDParams.hand_tuned(model)
    assert result.params.pitch == start.pitch
    assert result.params.surge != start.surge
    assert result.vehicle == "BlueROV2"
