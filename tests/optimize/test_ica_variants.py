"""ICA under a huge penalty: the normalisations of eq. 72-74 / 77-78, the empires' history,
the named variants, and the compiled decade against its plain definition."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from optimize_helpers import Recorder

from uuvkit.errors import ParameterError
from uuvkit.optimize import BEST_ICA_VARIANT, ICA_VARIANTS, Budget, ICAOptions, ica
from uuvkit.optimize import empires as ops
from uuvkit.optimize.imperialist import _run
from uuvkit.optimize.task import Task
from uuvkit.optimize.testfunctions import rastrigin, sphere

PENALTY = 1e10
#: ten imperialists as under the paper's cost: one collision-free path, nine colliding ones
#: (penalty + a few colliding samples + their length)
PENALISED = np.array([10.3] + [PENALTY + 10.0 + c for c in (3, 5, 8, 12, 20, 25, 31, 40, 52)])


# ---------------------------------------------------------------- shares under the penalty
def test_paper_shares_hand_every_colony_to_the_collision_free_imperialist():
    # the finding, reproduced: C = c - max c is -1e10 for the free one, ~0 otherwise
    shares = ops.colony_shares(PENALISED, 90)
    assert shares.tolist() == [90] + [0] * 9


def test_original_margin_with_every_imperialist_colliding_gives_uniform_shares():
    # 1.3 max c - c: all ~0.3e10, the differences of a few samples vanish: 9 each
    colliding = PENALISED[1:]
    shares = ops.colony_shares(colliding, 81, power_margin=0.3)
    assert shares.tolist() == [9] * 9


def test_rank_shares_are_the_hand_computed_ones_whatever_the_penalty():
    # ranks r = 0..9, C = r - 9 = [-9, ..., 0], P = (9 - r) / 45, 90 P = [18, 16, ..., 2, 0]
    shares = ops.colony_shares(PENALISED, 90, normalisation="rank")
    assert shares.tolist() == [18, 16, 14, 12, 10, 8, 6, 4, 2, 0]
    # the same shares for any increasing costs: only the order counts
    assert ops.colony_shares(np.arange(10.0), 90, normalisation="rank").tolist() == shares.tolist()


def test_log_shares_with_margin_are_not_degenerate():
    shares = ops.colony_shares(PENALISED, 90, normalisation="log", power_margin=0.3)
    # g = log(1 + c): free 2.42, colliding 23.03; C = g - 1.3 max g: [-27.52, -6.91 x 9]
    g = np.log1p(PENALISED)
    power = np.abs(g - g.max() - 0.3 * g.max())
    expected = np.floor(power / power.sum() * 90 + 0.5).astype(int)
    surplus = int(expected.sum()) - 90  # rounding up 9 x 6.9 gives one colony too many ...
    assert surplus == 1 and shares.sum() == 90
    assert shares[1:-1].tolist() == expected[1:-1].tolist()
    assert shares[-1] == expected[-1] - surplus  # ... taken from the weakest
    assert 0 < shares[0] < 90 and (shares[1:] > 0).all()
    assert shares[0] == shares.max()  # the collision-free imperialist is still the strongest


def test_average_ranks_share_ties():
    np.testing.assert_array_equal(
        ops.average_ranks(np.array([5.0, 1.0, 5.0, 3.0, 5.0])), [3.0, 0.0, 3.0, 1.0, 3.0]
    )


@given(st.lists(st.floats(-1e12, 1e12), min_size=1, max_size=15))
def test_rank_probabilities_depend_only_on_the_order(values):
    total = np.array(values)
    p = ops.possession_probabilities(total, "rank")
    assert p.sum() == pytest.approx(1.0)
    # brute force: rank = number smaller + half the number of equal others
    ranks = np.array([(total < v).sum() + 0.5 * ((total == v).sum() - 1) for v in total])
    normalised = ranks - ranks.max()
    expected = (
        np.full(total.size, 1 / total.size)
        if normalised.sum() == 0
        else np.abs(normalised / normalised.sum())
    )
    np.testing.assert_allclose(p, expected)


def test_rank_possession_hand_example_under_the_penalty():
    # the paper's eq. 77-78 give the free empire all the probability; ranks give (k-1-r)/sum
    total = np.array([10.5, PENALTY + 40.0, PENALTY + 11.0])
    np.testing.assert_allclose(ops.possession_probabilities(total), [1.0, 0.0, 0.0], atol=1e-8)
    np.testing.assert_allclose(ops.possession_probabilities(total, "rank"), [2 / 3, 0, 1 / 3])


# ---------------------------------------------------------------- the empires' history
def penalised_sphere(x):
    """Sphere plus the paper's 1e10 penalty outside a ball: most random points 'collide'."""
    f = (x**2).sum(axis=1)
    return f + np.where(f > 12.0, PENALTY + np.floor(f), 0.0)


BOX = (np.full(4, -5.0), np.full(4, 5.0))


@pytest.mark.parametrize("name", ICA_VARIANTS)
def test_empires_history_is_monotone_and_matches_a_brute_force_count(name):
    options = ICAOptions.variant(name)
    plain = _run(Task(penalised_sphere, BOX, algorithm="ica", budget=Budget(max_iterations=150)),
                 options, 3, compiled=False)
    history = plain.empires_history
    assert history.shape == (plain.nit + 1,) and history[0] == options.imperialists
    assert np.all(np.diff(history) <= 0)
    # brute force: replay the plain decades and count the distinct labels
    counts = [np.unique(labels).size for labels in _replay_labels(options, 3, 150)]
    assert history.tolist() == counts
    compiled = ica(penalised_sphere, BOX, options=options, budget=Budget(max_iterations=150),
                   seed=3)
    assert compiled.empires_history.tolist() == counts


def _replay_labels(options, seed, decades):
    """Empire labels after each decade, from the plain operators driven step by step."""
    from uuvkit.optimize.task import make_rng

    task = Task(penalised_sphere, BOX, algorithm="ica", budget=Budget(max_iterations=decades))
    rng = make_rng(seed)
    countries = task.random_points(rng, options.countries)
    state = ops.create_empires(countries, task.evaluate(countries), options.imperialists, rng,
                               power_margin=options.power_margin,
                               normalisation=options.normalisation)
    settings_ = ops.DecadeSettings(
        beta=options.beta, gamma=options.gamma, zeta=options.zeta,
        competition_probability=options.competition_probability,
        normalisation=options.normalisation,
        unite_distance=options.uniting_threshold * float(np.linalg.norm(task.span)),
        revolution=options.revolution_rate > 0, lower=task.lower, upper=task.upper)
    labels = [state.empire.copy()]
    rate = options.revolution_rate
    n, d = countries.shape
    for decade in range(decades):
        if decade % ops.DRAW_CHUNK == 0:
            uniform, tan_theta, side = ops.draw_decades(rng, ops.DRAW_CHUNK, n, d, settings_)
        row = decade % ops.DRAW_CHUNK
        if rate > 0:
            rate *= options.revolution_damping
        index, moved = ops.advance_decade(state, uniform[row], tan_theta[row], side[row], rate,
                                          settings_)
        state = ops.settle_decade(state, index, moved, task.evaluate(moved), uniform[row],
                                  settings_)
        labels.append(state.empire.copy())
    return labels


def test_paper_ica_gives_colonies_only_to_collision_free_imperialists():
    # with the penalty, eq. 72-74 give every empire whose imperialist "collides" no colony, so
    # all of them fall in decade 1 (the competition's winner may survive one more decade);
    # on ranks every empire but the weakest gets colonies
    for seed in range(4):
        rng = np.random.default_rng(seed)
        first = penalised_sphere(BOX[0] + rng.random((100, 4)) * 10.0)
        best = np.sort(first)[:10]
        free = int((best < PENALTY).sum())
        paper = ops.colony_shares(best, 90)
        assert ((paper > 0) == (best < PENALTY)).all() if free else (paper > 0).sum() == 9
        assert (ops.colony_shares(best, 90, normalisation="rank")[:9] > 0).all()
        history = ica(penalised_sphere, BOX, budget=Budget(max_iterations=2), seed=seed)
        assert free <= history.empires_history[1] <= free + 1


def test_other_algorithms_have_no_empires_history():
    from uuvkit.optimize import minimize

    assert minimize(sphere, BOX, "pso", budget=Budget(max_iterations=2)).empires_history is None


# ---------------------------------------------------------------- named variants
def test_variants_are_what_their_names_say():
    assert ICAOptions.paper() == ICAOptions()
    assert ICAOptions.rank().normalisation == "rank"
    log = ICAOptions.log()
    assert (log.normalisation, log.power_margin) == ("log", 0.3)
    assert ICAOptions.revolution().revolution_rate == 0.3
    assert ICAOptions.variant("original") == ICAOptions.original()
    assert ICAOptions.best() == ICAOptions.variant(BEST_ICA_VARIANT)
    assert ICAOptions.variant("best", countries=50) == ICAOptions.variant(BEST_ICA_VARIANT,
                                                                            countries=50)
    with pytest.raises(ParameterError) as info:
        ICAOptions.variant("nope")
    assert info.value.field == "ica.variant"
    with pytest.raises(ParameterError) as info:
        ICAOptions(normalisation="sqrt")
    assert info.value.field == "ica.normalisation"


def test_with_population_keeps_the_other_options():
    o = ICAOptions.rank(zeta=0.3).with_population(40)
    assert (o.countries, o.imperialists, o.zeta, o.normalisation) == (40, 4, 0.3, "rank")
    assert ICAOptions().with_population(6).imperialists == 1


# ---------------------------------------------------------------- compiled decade vs plain
def _both(fun, bounds, options, seed, decades):
    def run(compiled):
        return _run(Task(fun, bounds, algorithm="ica", budget=Budget(max_iterations=decades)),
                    options, seed, compiled=compiled)

    return run(True), run(False)


CASES = {
    "paper": ICAOptions(),
    "original": ICAOptions.original(),  # revolution, uniting, competition probability
    "rank": ICAOptions.rank(),
    "log": ICAOptions.log(),
    "small": ICAOptions(countries=12, imperialists=5, beta=3.0, gamma=1.2),
    "one-empire": ICAOptions(imperialists=1),
}


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("problem", ["penalised", "rastrigin", "one-dimension"])
def test_compiled_decade_gives_the_plain_result_bit_for_bit(name, problem):
    fun, bounds = {
        "penalised": (penalised_sphere, BOX),
        "rastrigin": (rastrigin, (np.full(6, -5.12), np.full(6, 5.12))),
        "one-dimension": (rastrigin, (np.array([-5.12]), np.array([5.12]))),
    }[problem]
    for seed in (0, 7):
        compiled, plain = _both(fun, bounds, CASES[name], seed, 120)
        assert np.array_equal(compiled.x, plain.x)
        assert np.array_equal(compiled.history, plain.history)
        assert np.array_equal(compiled.nfev_history, plain.nfev_history)
        assert np.array_equal(compiled.empires_history, plain.empires_history)


def test_compiled_run_evaluates_the_same_points_as_the_plain_one():
    a, b = Recorder(penalised_sphere), Recorder(penalised_sphere)
    for recorder, compiled in ((a, True), (b, False)):
        _run(Task(recorder, BOX, algorithm="ica", budget=Budget(max_evaluations=100 + 90 * 5 + 7)),
             ICAOptions.original(), 5, compiled=compiled)
    assert [x.shape for x in a.batches] == [x.shape for x in b.batches]
    assert all(np.array_equal(x, y) for x, y in zip(a.batches, b.batches, strict=True))
    assert a.rows == 100 + 90 * 5 + 7  # exactly the budget ...
    assert a.batches[-1].shape[0] < a.batches[-2].shape[0]  # ... with a truncated last decade


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 400), st.integers(0, 2**32 - 1))
def test_pairwise_sum_matches_numpy(n, seed):
    from uuvkit.optimize._ica_kernels import _pairwise

    rng = np.random.default_rng(seed)
    a = rng.normal(size=n + 3) * 10.0 ** rng.integers(-8, 8, n + 3)
    assert _pairwise(a, 3, n) == a[3:].sum()


def test_compiled_and_plain_agree_when_settle_sees_a_truncated_batch():
    rng = np.random.default_rng(2)
    state = ops.create_empires(rng.normal(size=(30, 3)), rng.random(30), 4, rng)
    settings_ = ops.DecadeSettings(beta=2.0, gamma=0.5, zeta=0.1, competition_probability=1.0,
                                   normalisation="cost", unite_distance=0.0, revolution=False,
                                   lower=np.full(3, -9.0), upper=np.full(3, 9.0))
    uniform, tan_theta, side = ops.draw_decades(rng, 1, 30, 3, settings_)
    index, moved = ops.advance_decade(state, uniform[0], tan_theta[0], side[0], 0.0, settings_)
    new_costs = rng.random(10) - 1.0  # only 10 of 26 colonies evaluated, all better
    plain = ops.settle_decade(state, index, moved, new_costs, uniform[0], settings_)
    from uuvkit.optimize import _ica_kernels as kern

    positions, costs, empire = state.positions.copy(), state.costs.copy(), state.empire.copy()
    rulers = np.zeros(30, dtype=np.int64)
    rulers[:4] = state.imperialists
    k = kern.settle_kernel(positions, costs, empire, rulers, 4, index, moved, new_costs,
                           uniform[0], 0.1, 0.0, 1.0, 0)
    assert k == plain.n_empires
    assert np.array_equal(positions, plain.positions) and np.array_equal(costs, plain.costs)
    assert np.array_equal(empire, plain.empire)
    assert np.array_equal(rulers[:k], plain.imperialists)
    assert np.array_equal(costs[index[10:]], state.costs[index[10:]])  # not evaluated: unmoved


@pytest.mark.parametrize(("n", "d", "revolution"), [(100, 15, False), (30, 4, True), (12, 1, True)])
def test_compiled_draws_are_numpys_numbers_and_leave_the_stream_where_numpy_does(n, d, revolution):
    from uuvkit.optimize import _ica_kernels as kern

    settings_ = ops.DecadeSettings(beta=2.0, gamma=0.7, zeta=0.1, competition_probability=1.0,
                                   normalisation="cost", unite_distance=0.0,
                                   revolution=revolution, lower=np.zeros(d), upper=np.ones(d))
    plain_rng, compiled_rng = np.random.default_rng(11), np.random.default_rng(11)
    for _ in range(3):  # 3 x 32 decades: about 0.7 % of the normals take the ziggurat's slow path
        plain = ops.draw_decades(plain_rng, ops.DRAW_CHUNK, n, d, settings_)
        compiled = kern.draw_decades(compiled_rng, ops.DRAW_CHUNK, n, d, settings_)
        for a, b in zip(plain, compiled, strict=True):
            assert a.shape == b.shape and np.array_equal(a, b)
    assert plain_rng.bit_generator.state == compiled_rng.bit_generator.state
    assert plain_rng.standard_normal() == compiled_rng.standard_normal()
