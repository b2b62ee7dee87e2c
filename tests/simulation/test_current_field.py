"""The closed loop in a current field: evaluated at the vehicle's position and time."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit import vehicle
from uuvkit.errors import ParameterError
from uuvkit.guidance import Reference
from uuvkit.scene.current.field import CurrentField
from uuvkit.simulation import simulate
from uuvkit.simulation.tracking import track_path
from uuvkit.simulation.tuning import shipped_params


def _line_reference(duration: float = 20.0, dt: float = 0.01, speed: float = 0.3) -> Reference:
    n = int(round(duration / dt)) + 1
    t = np.arange(n) * dt
    position = np.column_stack([speed * t, 0.2 * t, np.full(n, -5.0)])
    velocity = np.tile([speed, 0.2, 0.0], (n, 1))
    zeros = np.zeros((n, 3))
    attitude = np.column_stack([zeros[:, :2], np.full(n, np.arctan2(0.2, speed))])
    return Reference(t=t, position=position, attitude=attitude, velocity=velocity,
                     attitude_rate=zeros)


def _shear_field() -> CurrentField:
    """East velocity growing with y and depth, north velocity changing in time."""
    x = np.linspace(-10.0, 20.0, 4)
    y = np.linspace(-10.0, 20.0, 5)
    depth = np.array([0.0, 4.0, 6.0, 20.0])
    times = np.array([0.0, 10.0, 30.0])
    T, D, Y, X = np.meshgrid(times, depth, y, x, indexing="ij")
    return CurrentField.from_grid(east=0.05 + 0.01 * Y + 0.005 * D, north=-0.1 + 0.01 * T,
                                  up=0.002 * X, time=times, depth=depth, v=y, u=x)


def test_a_uniform_field_equals_the_constant_current():
    model = vehicle.preset()
    params = shipped_params("pid", model)
    reference = _line_reference()
    c = np.array([0.15, -0.05, 0.01])
    table = simulate(model, params, reference, current=c)
    field = simulate(model, params, reference, current_field=CurrentField.constant(c))
    np.testing.assert_array_equal(field.states, table.states)
    still = simulate(model, params, reference)
    assert np.max(np.abs(still.states - table.states)) > 1e-3  # the current does act


def test_the_field_is_sampled_at_the_vehicle_and_held_over_each_step():
    # replaying the run with the field's (numpy) values at the recorded states and times as
    # a table must give the same run: the loop evaluated the field exactly there
    model = vehicle.preset()
    params = shipped_params("it2", model)
    reference = _line_reference()
    field = _shear_field()
    run = simulate(model, params, reference, current_field=field, start_time=4.0)
    table = field.velocity(run.states[:, :3], 4.0 + reference.t)
    replay = simulate(model, params, reference, current=table)
    np.testing.assert_allclose(replay.states, run.states, atol=1e-9)
    assert np.ptp(table[:, 1]) > 0.15 and np.ptp(table[:, 0]) > 0.02  # time and space vary


def test_gauss_markov_table_and_field_add():
    model = vehicle.preset()
    params = shipped_params("pid", model)
    reference = _line_reference(duration=5.0)
    extra = np.random.default_rng(0).normal(scale=0.02, size=(reference.t.size, 3))
    run = simulate(model, params, reference, current=extra + 0.1,
                   current_field=CurrentField.constant([0.0, 0.0, 0.0]))
    both = simulate(model, params, reference, current=extra,
                    current_field=CurrentField.constant([0.1, 0.1, 0.1]))
    np.testing.assert_allclose(both.states, run.states, atol=1e-12)


def test_tracking_a_path_in_a_field_stays_within_5_cm():
    knots = np.array([[0.0, 0.0, -5.0], [6.0, 3.0, -6.0], [12.0, 4.0, -5.0],
                      [18.0, 10.0, -4.0]])
    field = _shear_field()
    run = track_path(knots, "it2", vehicle="BlueROV2", speed=0.5, current=field)
    still = track_path(knots, "it2", vehicle="BlueROV2", speed=0.5)
    moved = run.summary()["rms_position_error_m"]
    assert moved < 0.05
    assert not np.allclose(run.thrusts, still.thrusts)


def test_bad_field_arguments():
    model = vehicle.preset()
    params = shipped_params("pid", model)
    reference = _line_reference(duration=1.0)
    with pytest.raises(ParameterError, match="current_field: must be a CurrentField"):
        simulate(model, params, reference, current_field=np.zeros(3))  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="start_time"):
        simulate(model, params, reference, current_field=_shear_field(), start_time=np.nan)


def test_tracking_a_plan_flies_in_its_scenes_current_unless_told_otherwise():
    """uuvkit.track(plan) uses the plan's scene current and start time like `uuvkit track`;
    current=None is still water, which the same reference flies differently."""
    import uuvkit
    from uuvkit.guidance.path import planned_ground_speed
    from uuvkit.optimize import Budget
    from uuvkit.scene import resolve_scene

    plan = uuvkit.plan("double-gyre", mode="robust", objective="time", speed=0.5, seed=0,
                       budget=Budget.iterations(20))
    scene = resolve_scene("double-gyre")
    default = uuvkit.track(plan, "it2", vehicle="BlueROV2")
    explicit = uuvkit.track(plan.knots, "it2", vehicle="BlueROV2", current=scene.current,
                            ground_speed=planned_ground_speed(plan), start_time=0.0)
    np.testing.assert_array_equal(default.states, explicit.states)
    still = uuvkit.track(plan, "it2", vehicle="BlueROV2", current=None)
    assert np.max(np.abs(still.states - default.states)) > 1e-3
    with pytest.raises(ParameterError) as caught:
        uuvkit.track(plan, "it2", current="sea")
    assert caught.value.field == "current"
