"""Ground speed in a current (issue 16) against a brute force over headings, and its kernel."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.planning.ground_speed import EXCESS_WEIGHT, FLOOR, ground_speed, slowness


def brute_force(tangent_angle: float, current: np.ndarray, speed: float) -> float:
    """Largest ground speed along the heading ``tangent_angle`` (2-D) over 400k headings.

    The vehicle's velocity through the water is ``V (cos a, sin a)``; its ground velocity
    ``g(a) = V (cos a, sin a) + c`` points along t where its cross-track part changes sign.
    Returns the largest along-track part of such a g that is > 0, or 0 when there is none.
    """
    t = np.array([np.cos(tangent_angle), np.sin(tangent_angle)])
    normal = np.array([-t[1], t[0]])
    a = np.linspace(0.0, 2.0 * np.pi, 400_001)
    g = speed * np.column_stack([np.cos(a), np.sin(a)]) + current
    cross = g @ normal
    along = g @ t
    flips = np.flatnonzero(np.sign(cross[1:]) != np.sign(cross[:-1]))
    best = 0.0
    for i in flips:  # linear interpolation of the root between the two headings
        w = cross[i] / (cross[i] - cross[i + 1])
        value = (1 - w) * along[i] + w * along[i + 1]
        best = max(best, value)
    return best


def test_ground_speed_matches_brute_force_over_headings() -> None:
    rng = np.random.default_rng(3)
    speed = 0.5
    for _ in range(60):
        angle = rng.uniform(-np.pi, np.pi)
        c2 = rng.uniform(-0.9, 0.9, 2)
        t3 = np.array([np.cos(angle), np.sin(angle), 0.0])
        c3 = np.array([c2[0], c2[1], 0.0])
        v_g, excess = ground_speed(t3, c3, speed)
        expected = brute_force(angle, c2, speed)
        assert float(v_g) == pytest.approx(expected, abs=2e-5)
        assert (float(excess) < 0.0) == (expected > 0.0)


def test_ground_speed_is_rotation_invariant_in_3d_and_known_cases() -> None:
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(4)
    t = np.array([[1.0, 0.0, 0.0]] * 5)
    c = np.array([[0.3, 0.0, 0.0], [-0.3, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0, 0.6, 0.0],
                  [-0.6, 0.0, 0.0]])
    v_g, excess = ground_speed(t, c, 0.5)
    np.testing.assert_allclose(v_g, [0.8, 0.2, 0.4, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(excess, [-0.5, -0.2, -0.2, 0.1, 0.1], atol=1e-15)
    rotation = Rotation.random(5, random_state=rng).as_matrix()
    turned = ground_speed(np.einsum("nij,nj->ni", rotation, t),
                          np.einsum("nij,nj->ni", rotation, c), 0.5)
    np.testing.assert_allclose(turned[0], v_g, atol=1e-12)
    np.testing.assert_allclose(turned[1], excess, atol=1e-12)


def test_kernel_matches_numpy_definition() -> None:
    from uuvkit.planning.ground_speed_kernels import chord_slowness

    rng = np.random.default_rng(5)
    points = np.cumsum(rng.normal(size=(4, 30, 3)), axis=1)
    currents = rng.uniform(-0.8, 0.8, (4, 29, 3))
    lengths, sigma, v_g, excess = chord_slowness(points, currents, 0.5, FLOOR, EXCESS_WEIGHT)
    chords = np.diff(points, axis=1)
    np.testing.assert_allclose(lengths, np.linalg.norm(chords, axis=2), rtol=1e-14)
    tangent = chords / lengths[..., None]
    ref_v, ref_e = ground_speed(tangent, currents, 0.5)
    np.testing.assert_allclose(v_g, ref_v, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(excess, ref_e, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(sigma, slowness(tangent, currents, 0.5), rtol=1e-12)
    assert np.any(v_g == 0.0) and np.any(v_g > 0.0)  # both branches exercised


def test_slowness_is_continuous_where_a_head_current_reaches_v() -> None:
    t = np.array([1.0, 0.0, 0.0])
    below = slowness(t, np.array([-0.5 + 1e-9, 0.0, 0.0]), 0.5)
    above = slowness(t, np.array([-0.5 - 1e-9, 0.0, 0.0]), 0.5)
    assert float(below) == pytest.approx(1.0 / FLOOR, rel=1e-6)
    assert float(above) == pytest.approx(1.0 / FLOOR, rel=1e-6)
    deeper = slowness(t, np.array([-0.7, 0.0, 0.0]), 0.5)
    assert float(deeper) > float(above)  # graded: a stronger excess costs more
