"""The ICA's operators one by one (paper eq. 72-81), against hand results and brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uuvkit.optimize import empires as ops


def _state(costs, labels, imperialists, dim=2, seed=0):
    rng = np.random.default_rng(seed)
    costs = np.asarray(costs, dtype=float)
    return ops.Empires(
        positions=rng.normal(size=(costs.size, dim)),
        costs=costs,
        empire=np.asarray(labels, dtype=np.int64),
        imperialists=np.asarray(imperialists, dtype=np.int64),
    )


@st.composite
def random_states(draw):
    """A valid population: k empires, each with an imperialist and 0+ colonies."""
    k = draw(st.integers(1, 6))
    n = draw(st.integers(k + 1, 30))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    labels = np.concatenate([np.arange(k), rng.integers(0, k, n - k)])
    order = rng.permutation(n)
    empire = labels[order]
    imperialists = np.array([np.flatnonzero(order == e)[0] for e in range(k)])
    # few distinct values so that ties occur
    costs = rng.integers(0, 6, n).astype(float) if draw(st.booleans()) else rng.normal(size=n)
    return ops.Empires(
        positions=rng.normal(size=(n, 3)), costs=costs, empire=empire, imperialists=imperialists
    )


# ---------------------------------------------------------------- eq. 72-74: shares
def test_shares_hand_example():
    # C = c - max c = [-4, -3, -2, 0]; P = [4, 3, 2, 0] / 9; 10 P = [4.44, 3.33, 2.22, 0]
    # rounds to [4, 3, 2, 0] = 9: the missing colony goes to the strongest
    shares = ops.colony_shares(np.array([1.0, 2.0, 3.0, 5.0]), 10)
    assert shares.tolist() == [5, 3, 2, 0]


def test_shares_excess_taken_from_weakest():
    # C = [-1.5, -1.5, 0] -> P = [0.5, 0.5, 0]; with 5 colonies round(2.5) = 3 each (half up)
    # = 6: one too many, taken from the weakest empire that has colonies (one of the tied two)
    shares = ops.colony_shares(np.array([1.0, 1.0, 2.5]), 5)
    assert shares.sum() == 5 and shares[2] == 0 and sorted(shares[:2].tolist()) == [2, 3]


def test_shares_equal_costs_share_evenly():
    assert ops.colony_shares(np.array([2.0, 2.0, 2.0, 2.0]), 8).tolist() == [2, 2, 2, 2]


@pytest.mark.parametrize("worst", [5.0, -5.0])
def test_power_margin_is_the_original_normalisation(worst):
    costs = np.array([worst - 4.0, worst - 1.0, worst])
    # Atashpaz-Gargari: power = 1.3 max - c if max > 0 else 0.7 max - c
    power = (1.3 if worst > 0 else 0.7) * worst - costs
    expected = np.floor(power / power.sum() * 40 + 0.5).astype(int)
    shares = ops.colony_shares(costs, 40, power_margin=0.3)
    assert shares[1:].tolist() == expected[1:].tolist()  # the remainder only moves the first
    assert shares.sum() == 40 and shares[2] > 0  # the weakest is no longer left empty


@given(
    costs=st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=12),
    n_colonies=st.integers(0, 500),
    margin=st.sampled_from([0.0, 0.3]),
)
def test_shares_always_sum_to_the_colonies(costs, n_colonies, margin):
    shares = ops.colony_shares(np.array(costs), n_colonies, power_margin=margin)
    assert shares.sum() == n_colonies
    assert (shares >= 0).all()


def test_create_empires():
    rng = np.random.default_rng(1)
    costs = rng.permutation(20).astype(float)
    positions = rng.normal(size=(20, 3))
    state = ops.create_empires(positions, costs, 4, rng)
    assert sorted(costs[state.imperialists].tolist()) == [0.0, 1.0, 2.0, 3.0]
    assert np.array_equal(state.empire[state.imperialists], np.arange(4))
    counts = state.colony_counts()
    assert counts.tolist() == ops.colony_shares(costs[state.imperialists], 16).tolist()
    assert np.array_equal(state.positions, positions) and state.positions is not positions


# ---------------------------------------------------------------- eq. 75: assimilation
def test_assimilation_geometry():
    rng = np.random.default_rng(2)
    n, d, k = 400, 5, 4
    state = ops.create_empires(rng.normal(size=(n, d)), rng.random(n), k, rng)
    beta, gamma = 2.0, math.pi / 4
    wide = np.full(d, 1e9)
    index, moved = ops.assimilate(state, rng, beta=beta, gamma=gamma, lower=-wide, upper=wide)
    assert np.array_equal(index, np.flatnonzero(~np.isin(np.arange(n), state.imperialists)))
    here = state.positions[index]
    line = state.positions[state.imperialists[state.empire[index]]] - here
    dist = np.linalg.norm(line, axis=1)
    unit = line / dist[:, None]
    step = moved - here
    advance = np.einsum("ij,ij->i", step, unit)  # x, the progress along the line
    sideways = np.linalg.norm(step - advance[:, None] * unit, axis=1)
    assert (advance >= 0).all() and (advance <= beta * dist + 1e-12).all()
    angle = np.arctan2(sideways, advance)
    assert (angle <= gamma + 1e-9).all()
    # x / d ~ U(0, beta): mean beta/2; |theta| ~ U(0, gamma): mean gamma/2
    assert np.mean(advance / dist) == pytest.approx(beta / 2, abs=0.15)
    assert np.mean(angle) == pytest.approx(gamma / 2, abs=0.06)


def test_assimilation_in_one_dimension_stays_on_the_line():
    rng = np.random.default_rng(3)
    state = ops.create_empires(rng.normal(size=(30, 1)), rng.random(30), 3, rng)
    index, moved = ops.assimilate(
        state, rng, beta=2.0, gamma=1.0, lower=np.array([-50.0]), upper=np.array([50.0])
    )
    target = state.positions[state.imperialists[state.empire[index]], 0]
    ratio = (moved[:, 0] - state.positions[index, 0]) / (target - state.positions[index, 0])
    assert ((ratio >= 0) & (ratio <= 2.0)).all()


def test_assimilation_stays_in_bounds_and_a_colony_on_its_imperialist_stays():
    rng = np.random.default_rng(4)
    positions = rng.uniform(0, 1, (12, 2))
    positions[5] = positions[0]
    state = ops.Empires(
        positions=positions,
        costs=np.arange(12.0),
        empire=np.zeros(12, dtype=np.int64),
        imperialists=np.array([0]),
    )
    lower, upper = np.zeros(2), np.ones(2)
    index, moved = ops.assimilate(state, rng, beta=3.0, gamma=1.5, lower=lower, upper=upper)
    assert ((moved >= lower) & (moved <= upper)).all()
    assert np.array_equal(moved[index == 5][0], positions[0])


# ---------------------------------------------------------------- revolution
def test_revolution_redraws_the_stated_number_per_empire():
    rng = np.random.default_rng(5)
    labels = np.array([0] * 10 + [1] * 7 + [2] * 1)
    positions = np.full((18, 3), 0.5)
    lower, upper = np.zeros(3), np.ones(3)
    out = ops.revolve(labels, positions, 0.3, 3, rng, lower=lower, upper=upper)
    changed = (out != positions).any(axis=1)
    # round(0.3 n) half up: 10 -> 3, 7 -> 2 (2.1), 1 -> 0
    assert [changed[labels == e].sum() for e in range(3)] == [3, 2, 0]
    assert (positions == 0.5).all()  # input untouched
    assert ((out >= 0) & (out <= 1)).all()


# ---------------------------------------------------------------- swap
def test_swap_puts_the_better_country_in_charge():
    # empire 0: imperialist 0 (cost 5) with colonies 2 (cost 1) and 3 (cost 3)
    # empire 1: imperialist 1 (cost 2) with colony 4 (cost 2: a tie, no swap)
    state = _state([5, 2, 1, 3, 2], [0, 1, 0, 0, 1], [0, 1])
    swapped = ops.swap_imperialists(state)
    assert swapped.imperialists.tolist() == [2, 1]
    assert np.array_equal(swapped.positions, state.positions)
    assert np.array_equal(swapped.empire, state.empire)
    assert set(swapped.colonies.tolist()) == {0, 3, 4}


@settings(max_examples=60)
@given(random_states())
def test_swap_matches_brute_force(state):
    swapped = ops.swap_imperialists(state)
    for e in range(state.n_empires):
        members = np.flatnonzero(state.empire == e)
        ruler = state.imperialists[e]
        best = members[np.argmin(state.costs[members])]
        expected = best if state.costs[best] < state.costs[ruler] else ruler
        assert swapped.costs[swapped.imperialists[e]] == state.costs[expected]
        if state.costs[best] >= state.costs[ruler]:
            assert swapped.imperialists[e] == ruler


# ---------------------------------------------------------------- eq. 76-78
@settings(max_examples=60)
@given(random_states(), st.floats(0.0, 0.99))
def test_total_cost_formula(state, zeta):
    total = ops.total_costs(state, zeta)
    for e in range(state.n_empires):
        ruler = state.imperialists[e]
        colonies = [i for i in range(state.costs.size) if state.empire[i] == e and i != ruler]
        mean = np.mean(state.costs[colonies]) if colonies else 0.0
        assert total[e] == pytest.approx(state.costs[ruler] + zeta * mean, rel=1e-12, abs=1e-12)


def test_possession_probabilities_hand_example():
    # NTC = TC - max = [-3, -1, 0]; P = |NTC / sum| = [0.75, 0.25, 0]
    p = ops.possession_probabilities(np.array([1.0, 3.0, 4.0]))
    np.testing.assert_allclose(p, [0.75, 0.25, 0.0])
    np.testing.assert_allclose(ops.possession_probabilities(np.array([2.0, 2.0])), [0.5, 0.5])


# ---------------------------------------------------------------- eq. 79-81: competition
def test_competition_moves_the_weakest_colony_and_does_not_copy_it():
    # empire 2 is the weakest (largest total cost); its weakest colony is country 7 (cost 9)
    costs = [1, 2, 3, 1.5, 2.5, 3.5, 3.2, 9, 1.2]
    labels = [0, 1, 2, 0, 1, 2, 2, 2, 0]
    state = _state(costs, labels, [0, 1, 2])
    total = ops.total_costs(state, 0.1)
    assert int(np.argmax(total)) == 2
    rng = np.random.default_rng(0)
    for _ in range(50):
        after, host = ops.compete(state, total, rng)
        moved = np.flatnonzero(after.empire != state.empire)
        assert moved.tolist() == [7]
        assert host in (0, 1) and after.empire[7] == host
        # moved, not copied: same countries, same positions and costs
        assert after.costs.size == state.costs.size
        assert np.array_equal(after.positions, state.positions)
        assert np.array_equal(after.costs, state.costs)
        assert after.colony_counts().sum() == state.colony_counts().sum()


def test_competition_host_follows_d_equals_p_minus_r():
    # P = [0.75, 0.25, 0] (weakest excluded). Host 0 wins when 0.75 - r0 > 0.25 - r1,
    # i.e. r0 - r1 < 0.5: probability 1 - 0.5^2 / 2 = 0.875 (r0, r1 uniform)
    state = _state([1, 3, 4, 5, 5, 5], [0, 1, 2, 0, 1, 2], [0, 1, 2])
    total = np.array([1.0, 3.0, 4.0])
    rng = np.random.default_rng(11)
    hosts = np.array([ops.compete(state, total, rng)[1] for _ in range(4000)])
    assert set(hosts.tolist()) <= {0, 1}
    assert np.mean(hosts == 0) == pytest.approx(0.875, abs=0.02)


def test_competition_with_one_empire_does_nothing():
    state = _state([1, 2, 3], [0, 0, 0], [0])
    after, host = ops.compete(state, ops.total_costs(state, 0.1), np.random.default_rng(0))
    assert after is state and host == 0


# ---------------------------------------------------------------- elimination, union
def test_empire_without_colony_is_eliminated():
    # empire 1 (imperialist 1) has no colony; the heir is empire 2
    state = _state([1, 2, 3, 4, 5], [0, 1, 2, 0, 2], [0, 1, 2])
    after = ops.eliminate_empty(state, heir=2)
    assert after.n_empires == 2
    assert after.imperialists.tolist() == [0, 2]
    assert after.empire.tolist() == [0, 1, 1, 0, 1]  # country 1 is now a colony of old empire 2
    assert set(after.colonies.tolist()) == {1, 3, 4}
    assert after.costs.size == state.costs.size


def test_competition_then_elimination_collapses_the_last_colony():
    # the weakest empire 1 has one colony left: it moves, then the empire is eliminated
    state = _state([1, 5, 2, 6], [0, 1, 0, 1], [0, 1])
    total = ops.total_costs(state, 0.1)
    after, host = ops.compete(state, total, np.random.default_rng(0))
    assert host == 0
    after = ops.eliminate_empty(after, host)
    assert after.n_empires == 1 and after.imperialists.tolist() == [0]
    assert after.empire.tolist() == [0, 0, 0, 0]
    assert after.colony_counts().tolist() == [3]


@settings(max_examples=60)
@given(random_states(), st.integers(0, 5))
def test_elimination_keeps_every_country(state, heir_seed):
    heir = heir_seed % state.n_empires
    after = ops.eliminate_empty(state, heir)
    assert after.costs.size == state.costs.size
    counts = after.colony_counts()
    assert (counts >= 0).all()
    assert np.array_equal(np.unique(after.empire), np.arange(after.n_empires))
    assert np.array_equal(after.empire[after.imperialists], np.arange(after.n_empires))
    survivors = [e for e in range(state.n_empires) if state.colony_counts()[e] > 0 or e == heir]
    assert after.n_empires == len(survivors)


def test_unite_similar_merges_the_close_pair():
    positions = np.array([[0.0, 0.0], [0.01, 0.0], [5.0, 5.0], [0.3, 0.3], [5.1, 5.0]])
    state = ops.Empires(
        positions=positions,
        costs=np.array([2.0, 1.0, 3.0, 4.0, 5.0]),
        empire=np.array([0, 1, 2, 0, 2]),
        imperialists=np.array([0, 1, 2]),
    )
    after = ops.unite_similar(state, threshold=0.1)
    # empire 0 (cost 2) is weaker than empire 1 (cost 1): it joins empire 1
    assert after.imperialists.tolist() == [1, 2]
    assert after.empire.tolist() == [0, 0, 1, 0, 1]
    assert ops.unite_similar(state, threshold=0.001) is state
