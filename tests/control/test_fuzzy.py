"""The plain fuzzy inference (eq. 40-46): MFs, Table 1, symmetry, limits and the IT2 -> T1 case."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from uuvkit.control import (
    IT2Params,
    PIDParams,
    T1Params,
    controller_output,
    it2_inference,
    memberships,
    t1_inference,
)

inputs = st.floats(-1.0, 1.0)


def vectors(n, bound):
    return arrays(np.float64, n, elements=st.floats(-bound, bound))


def with_shape(params: T1Params, width: float) -> T1Params:
    values = params.__dict__ | {"width_0": width, "width_1": width, "width_2": width,
                                "slope": width}
    return T1Params(**values)


def test_memberships_follow_eq40():
    p = T1Params.hand_tuned()
    o = 0.37
    mu = memberships(o, p.centres(), p.widths())
    assert mu[0] == pytest.approx(1 / (1 + math.exp(p.slope * (o + 1))), rel=1e-15)
    assert mu[6] == pytest.approx(1 / (1 + math.exp(-p.slope * (o - 1))), rel=1e-15)
    assert mu[4] == pytest.approx(math.exp(-p.width_1 * (o - p.centre_1) ** 2), rel=1e-15)
    assert mu[1] == pytest.approx(math.exp(-p.width_2 * (o + p.centre_2) ** 2), rel=1e-15)
    # Gaussians peak at their centres; the end sigmoids pass 1/2 at -1 and +1.
    for i, b in enumerate(p.centres()[1:-1], start=1):
        assert memberships(b, p.centres(), p.widths())[i] == 1.0
    assert memberships(-1.0, p.centres(), p.widths())[0] == 0.5
    assert memberships(1.0, p.centres(), p.widths())[6] == 0.5


@settings(max_examples=300, deadline=None)
@given(vectors(31, 30.0), inputs)
def test_lower_mf_never_exceeds_upper_mf_on_the_unit_interval(vector, o):
    p = IT2Params.from_vector(vector)
    centres = p.type1.centres()
    upper = memberships(o, centres, p.type1.widths())
    lower = memberships(o, centres, p.lower_widths())
    assert np.all(lower <= upper)


def test_lower_mf_below_upper_on_a_dense_grid_for_random_parameters():
    rng = np.random.default_rng(43)
    grid = np.linspace(-1.0, 1.0, 2001)
    for _ in range(50):
        p = IT2Params.from_vector(rng.uniform(-5, 5, 31))
        centres = p.type1.centres()
        lower = memberships(grid, centres, p.lower_widths())
        assert lower.shape == (grid.size, 7)
        assert np.all(lower <= memberships(grid, centres, p.type1.widths()))


@pytest.mark.parametrize(("i", "j"), [(-3, -3), (-2, 1), (0, 0), (1, 2), (2, 2), (3, -1), (3, 3)])
def test_rule_i_j_gives_t_i_plus_j(i, j):
    # Very narrow MFs: only rule (i, j) fires at (b_i, b_j), so the output is its consequent.
    p = with_shape(T1Params.hand_tuned(), 1e4)
    b, levels = p.centres(), p.levels()
    assert t1_inference(p, b[i + 3], b[j + 3]) == pytest.approx(levels[i + j + 6], abs=1e-12)
    it2 = IT2Params(type1=p, bg=1.3, alpha=0.04)
    assert it2_inference(it2, b[i + 3], b[j + 3]) == pytest.approx(levels[i + j + 6], abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(vectors(31, 5.0), inputs, inputs)
def test_odd_symmetry(vector, o, o_rate):
    it2 = IT2Params.from_vector(vector)
    t1 = it2.type1
    assert t1_inference(t1, -o, -o_rate) == pytest.approx(-t1_inference(t1, o, o_rate), abs=1e-12)
    assert it2_inference(it2, -o, -o_rate) == pytest.approx(-it2_inference(it2, o, o_rate),
                                                            abs=1e-12)
    assert t1_inference(t1, 0.0, 0.0) == pytest.approx(0.0, abs=1e-15)


@settings(max_examples=200, deadline=None)
@given(vectors(29, 5.0), inputs, inputs)
def test_it2_with_alpha_zero_and_bg_to_one_is_the_t1(vector, o, o_rate):
    t1 = T1Params.from_vector(vector)
    it2 = IT2Params(type1=t1, bg=1.0 + 1e-12, alpha=0.0)
    assert it2_inference(it2, o, o_rate) == pytest.approx(t1_inference(t1, o, o_rate), abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(vectors(31, 5.0), inputs, inputs)
def test_outputs_stay_within_the_consequents(vector, o, o_rate):
    it2 = IT2Params.from_vector(vector)
    assert -1.0 <= t1_inference(it2.type1, o, o_rate) <= 1.0
    bound = 1.0 + it2.alpha
    assert -bound <= it2_inference(it2, o, o_rate) <= bound


def test_hand_tuned_outputs_are_monotone_in_the_error():
    grid = np.linspace(-1, 1, 201)
    t1, it2 = T1Params.hand_tuned(), IT2Params.hand_tuned()
    for o_rate in np.linspace(-1, 1, 11):
        assert np.all(np.diff([t1_inference(t1, o, o_rate) for o in grid]) >= 0)
        assert np.all(np.diff([it2_inference(it2, o, o_rate) for o in grid]) >= 0)


def test_monotonicity_does_not_hold_for_every_valid_rule_base():
    # Increasing T alone does not make the T1 output monotone: a wide Gaussian at +-b_2 among
    # narrow ones pulls the weighted average back (found by random search, kept as a fact).
    p = T1Params(
        width_0=30.55, width_1=42.24, width_2=0.0206, slope=18.34, centre_1=0.5415,
        centre_2=0.9885, consequents=(0.000738, 0.5383, 0.8157, 0.9773, 0.9877),
        **{c: getattr(T1Params.hand_tuned(), c)
           for c in ("surge", "sway", "heave", "roll", "pitch", "yaw")},
    )
    u = np.array([t1_inference(p, o, -0.8666) for o in np.linspace(-1, 1, 401)])
    assert np.min(np.diff(u)) < -1e-3


def test_zero_firing_gives_zero_output():
    # Huge widths and an input between centres: every MF underflows to 0.
    p = with_shape(T1Params.hand_tuned(), 1e6)
    o = 0.5 * (p.centre_1 + p.centre_2)
    assert np.all(memberships(o, p.centres(), p.widths()) == 0.0)
    assert t1_inference(p, o, o) == pytest.approx(0.0, abs=1e-15)
    assert it2_inference(IT2Params(type1=p, bg=2.0, alpha=0.1), o, o) == pytest.approx(
        0.0, abs=1e-15)


@pytest.mark.parametrize("params", [T1Params.hand_tuned(), IT2Params.hand_tuned()])
def test_fuzzy_commands_saturate_and_scale(params):
    t1 = params if isinstance(params, T1Params) else params.type1
    inference = t1_inference if isinstance(params, T1Params) else it2_inference
    gains = t1.scalings()
    error = np.array([10.0, -10.0, 0.1, 0.2, -0.05, 3.0])
    rate = np.array([0.05, 0.0, 10.0, -0.1, -20.0, 0.2])
    tau = controller_output(params, error, rate, np.zeros(6))
    o = np.clip(gains[:, 0] * error, -1, 1)
    o_rate = np.clip(gains[:, 1] * rate, -1, 1)
    expected = [g * inference(params, a, b)  # type: ignore[arg-type]
                for g, a, b in zip(gains[:, 2], o, o_rate, strict=True)]
    np.testing.assert_allclose(tau, expected, rtol=1e-15)
    # Beyond saturation the command no longer changes.
    error = np.array([10.0, -10.0, 5.0, 3.0, -4.0, 3.0])
    rate = np.array([-5.0, 9.0, 10.0, -3.0, -20.0, 4.0])
    tau = controller_output(params, error, rate, np.zeros(6))
    np.testing.assert_array_equal(tau, controller_output(params, 10 * error, 7 * rate,
                                                         np.zeros(6)))
    assert tau[0] == pytest.approx(gains[0, 2] * inference(params, 1.0, -1.0), rel=1e-15)


def test_pid_command_is_the_parallel_form():
    pid = PIDParams.hand_tuned()
    rng = np.random.default_rng(7)
    error, rate, integral = rng.normal(size=(3, 6))
    tau = controller_output(pid, error, rate, integral)
    for c, name in enumerate(("surge", "sway", "heave", "roll", "pitch", "yaw")):
        g = getattr(pid, name)
        assert tau[c] == pytest.approx(g.kp * error[c] + g.ki * integral[c] + g.kd * rate[c],
                                       rel=1e-14)
