"""The reference follows a planned ground-speed profile (issue 16)."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.errors import ParameterError
from uuvkit.guidance.path import path_reference, planned_ground_speed
from uuvkit.planning.spline import SplinePath

LINE = SplinePath(np.array([[0.0, 0.0, -5.0], [5.0, 0.0, -5.0], [10.0, 0.0, -5.0]]))


def test_a_constant_profile_is_the_constant_speed_reference() -> None:
    plain = path_reference(LINE, speed=0.5, hold=1.0)
    profiled = path_reference(LINE, speed=0.2, hold=1.0,
                              ground_speed=(np.array([0.0, 10.0]), np.array([0.5, 0.5])))
    assert profiled.t.shape == plain.t.shape
    np.testing.assert_allclose(profiled.position, plain.position, atol=1e-9)
    np.testing.assert_allclose(profiled.velocity, plain.velocity, atol=1e-9)


def test_a_linear_profile_gives_the_exponential_motion() -> None:
    """V_g(s) = a + b s: ds/dt = a + b s, so s(t) = a (e^{bt} - 1) / b and the travel time of
    L is ln((a + b L) / a) / b."""
    a, b, length = 0.2, 0.06, 10.0
    s = np.linspace(0.0, length, 201)
    reference = path_reference(LINE, ground_speed=(s, a + b * s), hold=1.0, sample_time=0.01)
    travel = np.log((a + b * length) / a) / b
    assert reference.duration == pytest.approx(travel + 1.0, abs=0.011)
    t = reference.t[reference.t < travel - 0.05]
    expected = a * (np.exp(b * t) - 1.0) / b
    np.testing.assert_allclose(reference.position[: t.size, 0], expected, atol=2e-4)
    speed = np.linalg.norm(reference.velocity[: t.size], axis=1)
    np.testing.assert_allclose(speed, a + b * expected, atol=2e-4)
    assert np.all(reference.velocity[-1] == 0.0)  # at rest at the goal


def test_a_plan_carries_its_profile_and_bad_profiles_are_refused() -> None:
    from types import SimpleNamespace

    from uuvkit.planning.records import GroundSpeedProfile

    profile = GroundSpeedProfile(arc_length_m=np.array([0.0, 5.0, 10.0]),
                                 ground_speed_m_s=np.array([0.4, 0.6, 0.4]))
    at, v_g = planned_ground_speed(SimpleNamespace(
        travel=SimpleNamespace(ground_speed_profile=profile)))
    np.testing.assert_array_equal(v_g, [0.4, 0.6, 0.4])
    assert planned_ground_speed(object()) is None
    with pytest.raises(ParameterError, match="ground speeds must be > 0"):
        path_reference(LINE, ground_speed=(np.array([0.0, 10.0]), np.array([0.5, 0.0])))
    with pytest.raises(ParameterError, match="arc lengths must increase"):
        path_reference(LINE, ground_speed=(np.array([0.0, 0.0]), np.array([0.5, 0.5])))


def test_only_a_reference_too_long_for_the_loop_is_a_too_long_error() -> None:
    """uuvkit track words TooLongError as "the path is too long to track": a bad profile
    (same field, ground_speed) must not be one, a slow one must (10 m at 1e-6 m/s is 1e9
    samples of 0.01 s, above MAX_SAMPLES)."""
    from uuvkit.errors import TooLongError
    from uuvkit.guidance.reference import MAX_SAMPLES

    with pytest.raises(TooLongError) as slow:
        path_reference(LINE, speed=1e-6)
    assert slow.value.field == "speed" and isinstance(slow.value, ParameterError)
    assert str(MAX_SAMPLES) in str(slow.value)
    at = np.array([0.0, 10.0])
    with pytest.raises(TooLongError) as crawling:
        path_reference(LINE, ground_speed=(at, np.array([1e-6, 1e-6])))
    assert crawling.value.field == "ground_speed"
    for speeds in (np.array([0.5, 0.0]), np.array([0.5, np.nan])):
        with pytest.raises(ParameterError) as bad:
            path_reference(LINE, ground_speed=(at, speeds))
        assert bad.value.field == "ground_speed" and not isinstance(bad.value, TooLongError)
