"""PSO: personal bests, schedules and options."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from uuvkit.errors import ParameterError
from uuvkit.optimize import PSOOptions
from uuvkit.optimize.particle_swarm import CLERC_CHI, inertia_schedule, update_personal_best


@given(st.integers(0, 2**32 - 1), st.integers(0, 6))
def test_personal_bests_only_improve(seed, truncate):
    rng = np.random.default_rng(seed)
    n = 6
    best_x, best_f = rng.normal(size=(n, 2)), rng.normal(size=n)
    x, f = rng.normal(size=(n, 2)), rng.normal(size=n)[: n - truncate]
    saved = best_x.copy(), best_f.copy()
    new_x, new_f = update_personal_best(best_x, best_f, x, f)
    assert np.array_equal(best_x, saved[0]) and np.array_equal(best_f, saved[1])
    assert (new_f <= best_f).all()
    for i in range(n):
        if i < f.size and f[i] < best_f[i]:  # moved to the better new position
            assert new_f[i] == f[i] and np.array_equal(new_x[i], x[i])
        else:  # kept, even though the particle itself moved elsewhere
            assert new_f[i] == best_f[i] and np.array_equal(new_x[i], best_x[i])


def test_inertia_schedule_runs_from_start_to_end():
    w = inertia_schedule(PSOOptions(), 1000)
    assert w[0] == 0.9 and w[-1] == pytest.approx(0.4) and np.all(np.diff(w) < 0)
    assert inertia_schedule(PSOOptions(), 1).tolist() == [0.9]


def test_coefficients_defaults():
    assert PSOOptions().coefficients() == (2.0, 2.0)
    assert PSOOptions(variant="constriction").coefficients() == (2.05, 2.05)
    assert PSOOptions(cognitive=1.5, social=1.0).coefficients() == (1.5, 1.0)
    # Clerc's chi for phi = c1 + c2 = 4.1
    phi = 4.1
    assert CLERC_CHI == pytest.approx(2 / abs(2 - phi - np.sqrt(phi**2 - 4 * phi)), abs=1e-4)


@pytest.mark.parametrize(
    ("field", "value"),
    [("particles", 1), ("variant", "ring"), ("velocity_clamp", 0.0), ("cognitive", -1.0),
     ("constriction", 1.5), ("inertia_start", 2.0)],
)
def test_bad_options_name_their_field(field, value):
    with pytest.raises(ParameterError) as info:
        PSOOptions(**{field: value})
    assert info.value.field == f"pso.{field}"
