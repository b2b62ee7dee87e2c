"""The registry of controllers (issue 26): a new controller is its class plus one registry line;
tuning finds it by name and runs it in the compiled loop; an unknown name raises."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import toy_controller

from uuvkit import control, vehicle
from uuvkit.errors import ParameterError
from uuvkit.guidance import TuningReferenceSpec, tuning_reference
from uuvkit.simulation import simulate
from uuvkit.simulation.tuning import TuningSetup, channel_coordinates, params_type, tune


@pytest.fixture
def toy():
    control.register_controller(toy_controller.NAME, control.ControllerKind(
        params=toy_controller.SoftPIDParams, first_gain=0))  # the one line
    yield
    control.CONTROLLERS.unregister(toy_controller.NAME)


def test_the_shipped_controllers_are_registered() -> None:
    assert control.CONTROLLERS.names() == ("pid", "t1", "it2")
    assert [params_type(n) for n in ("pid", "t1", "it2")] == [
        control.PIDParams, control.T1Params, control.IT2Params]
    # channel c's gains: PID 3c.., the fuzzy controllers after their 11 rule-base reals
    assert channel_coordinates("pid", 2) == [6, 7, 8]
    assert channel_coordinates("it2", 1) == [14, 15, 16]
    for name in control.CONTROLLERS:
        assert params_type(name).hand_tuned().kind == name


def test_a_toy_controller_is_tuned_and_run_by_name(toy) -> None:
    model = vehicle.preset()
    soft = params_type(toy_controller.NAME).hand_tuned(model)
    pid = control.PIDParams.hand_tuned(model)
    assert soft.surge.kp == pytest.approx(0.5 * pid.surge.kp)
    reference = tuning_reference(TuningReferenceSpec(duration=2.0, seed=5))
    # the compiled loop runs it: the PID kernel on its own gains
    ours = simulate(model, soft, reference)
    same = simulate(model, dataclasses.replace(pid, **{a: getattr(soft, a) for a in (
        "surge", "sway", "heave", "roll", "pitch", "yaw")}), reference)
    np.testing.assert_array_equal(ours.states, same.states)
    assert not np.array_equal(ours.states, simulate(model, pid, reference).states)
    # tuning finds it by name and keeps its class
    result = tune(toy_controller.NAME, vehicle=model,
                  setup=TuningSetup(reference=TuningReferenceSpec(duration=2.0, seed=5),
                                    evaluations=12))
    assert type(result.params) is toy_controller.SoftPIDParams
    assert result.initial == soft and result.J <= result.initial_J


def test_an_unknown_controller_raises_naming_the_known_ones() -> None:
    with pytest.raises(ParameterError, match=r"controller: unknown controller 'mpc'; "
                                             r"known: pid, t1, it2"):
        params_type("mpc")
    with pytest.raises(ParameterError, match="unknown controller 'mpc'"):
        tune("mpc")
