"""center_of_sets (eq. 45) against brute force over the firing box and against classic KM."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uuvkit.control import center_of_sets
from uuvkit.errors import ParameterError


def brute_force(y_left, y_right, f_lower, f_upper):
    """Extremes of sum(y f) / sum(f) over every vertex of the box [f_lower, f_upper]."""
    n = len(y_left)
    masks = ((np.arange(2**n)[:, None] >> np.arange(n)[None, :]) & 1).astype(bool)
    f = np.where(masks, f_upper, f_lower)
    den = f.sum(axis=1)
    valid = den > 0
    return (float(np.min((f @ y_left)[valid] / den[valid])),
            float(np.max((f @ y_right)[valid] / den[valid])))


def karnik_mendel(y, f_lower, f_upper, left):
    """The classic iterative KM algorithm (Karnik and Mendel 1998) for one end."""
    order = np.argsort(y)
    y, lo, up = y[order], f_lower[order], f_upper[order]
    f = 0.5 * (lo + up)
    c = f @ y / f.sum()
    for _ in range(100):
        k = np.searchsorted(y, c, side="right") - 1  # y[k] <= c < y[k + 1]
        below = np.arange(y.size) <= k
        f = np.where(below, up, lo) if left else np.where(below, lo, up)
        c_new = f @ y / f.sum()
        if abs(c_new - c) <= 1e-15:
            return c_new
        c = c_new
    raise AssertionError("KM did not converge")


# Zero or normal-sized firing: a subnormal strength alone (5e-324) has no relative precision,
# so no ratio of it, brute force included, is meaningful.
firing_value = st.one_of(st.just(0.0), st.floats(1e-150, 1.0))


@st.composite
def rule_bases(draw, max_rules=12):
    n = draw(st.integers(1, max_rules))
    centre = np.array(draw(st.lists(st.floats(-1, 1), min_size=n, max_size=n)))
    spread = np.array(draw(st.lists(st.floats(0, 0.5), min_size=n, max_size=n)))
    lower = np.array(draw(st.lists(firing_value, min_size=n, max_size=n)))
    extra = np.array(draw(st.lists(firing_value, min_size=n, max_size=n)))
    return centre - spread, centre + spread, lower, lower + extra


@settings(max_examples=300, deadline=None)
@given(rule_bases())
def test_matches_brute_force_over_every_vertex(base):
    y_left, y_right, f_lower, f_upper = base
    if not np.any(f_upper > 0):
        return  # the all-zero case has its own test
    u_left, u_right = center_of_sets(y_left, y_right, f_lower, f_upper)
    b_left, b_right = brute_force(y_left, y_right, f_lower, f_upper)
    assert abs(u_left - b_left) <= 1e-12
    assert abs(u_right - b_right) <= 1e-12
    assert u_left <= u_right + 1e-15


@settings(max_examples=100, deadline=None)
@given(rule_bases(max_rules=8), st.randoms(use_true_random=False))
def test_rule_order_does_not_matter(base, random):
    permutation = list(range(len(base[0])))
    random.shuffle(permutation)
    if not np.any(base[3] > 0):
        return
    shuffled = [a[permutation] for a in base]
    assert center_of_sets(*shuffled) == pytest.approx(center_of_sets(*base), abs=1e-14)


def test_matches_iterative_km_on_the_49_rules():
    rng = np.random.default_rng(49)
    for _ in range(200):
        t = np.sort(rng.uniform(0, 1, 5))
        levels = np.concatenate((-t[::-1], [0.0], t))
        levels = np.concatenate(([-1.0], levels, [1.0]))
        index = np.arange(7)
        y = levels[index[:, None] + index[None, :]].ravel()  # Table 1
        alpha = rng.uniform(0, 0.2)
        f_upper = np.outer(rng.uniform(0, 1, 7), rng.uniform(0, 1, 7)).ravel()
        f_lower = f_upper * rng.uniform(0, 1, 49)
        u_left, u_right = center_of_sets(y - alpha, y + alpha, f_lower, f_upper)
        assert u_left == pytest.approx(karnik_mendel(y - alpha, f_lower, f_upper, True), abs=1e-12)
        assert u_right == pytest.approx(karnik_mendel(y + alpha, f_lower, f_upper, False),
                                        abs=1e-12)


def test_point_firing_reduces_to_weighted_average():
    rng = np.random.default_rng(3)
    y = rng.uniform(-1, 1, 20)
    f = rng.uniform(0, 1, 20)
    u_left, u_right = center_of_sets(y, y, f, f)
    assert u_left == pytest.approx(f @ y / f.sum(), abs=1e-14)
    assert u_right == pytest.approx(f @ y / f.sum(), abs=1e-14)


def test_all_zero_firing_is_defined_as_the_equal_weight_mean():
    y_left = np.array([-0.9, 0.1, 0.5])
    y_right = np.array([-0.5, 0.3, 0.9])
    zeros = np.zeros(3)
    assert center_of_sets(y_left, y_right, zeros, zeros) == pytest.approx(
        (np.mean(y_left), np.mean(y_right)), abs=1e-15)
    # ... which is the limit of every rule firing equally and weakly.
    tiny = np.full(3, 1e-300)
    assert center_of_sets(y_left, y_right, tiny, tiny) == pytest.approx(
        center_of_sets(y_left, y_right, zeros, zeros), abs=1e-15)


def test_zero_lower_firing_skips_the_undefined_switch_point():
    # All lower firing zero: the all-lower vertex is 0/0; the answer is the extreme consequent
    # among the rules that can fire.
    y = np.array([-1.0, -0.2, 0.4, 2.0])
    upper = np.array([0.0, 1.0, 0.5, 0.0])
    assert center_of_sets(y, y, np.zeros(4), upper) == pytest.approx((-0.2, 0.4), abs=1e-15)


@pytest.mark.parametrize(
    ("arrays", "field"),
    [
        (([0.0, 1.0], [0.0, 1.0], [0.1], [0.2]), "f_lower"),
        (([0.0], [1.0], [0.5], [0.2]), "f_lower"),
        (([0.0], [1.0], [-0.1], [0.2]), "f_lower"),
        (([1.0], [0.0], [0.1], [0.2]), "y_left"),
        (([np.nan], [0.0], [0.1], [0.2]), "y_left"),
        (([0.0], [0.0], [0.1], [np.inf]), "f_upper"),
        (([], [], [], []), "y_left"),
        (([[0.0]], [[0.0]], [[0.1]], [[0.2]]), "y_left"),
    ],
)
def test_invalid_inputs_raise_parameter_error_naming_the_array(arrays, field):
    with pytest.raises(ParameterError) as caught:
        center_of_sets(*arrays)
    assert caught.value.field == field
