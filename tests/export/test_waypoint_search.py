"""The compiled tolerance search of the waypoint choice against the numpy definition."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.export.reach_kernels import reach
from uuvkit.export.waypoints import PUSH_FRACTIONS, _tolerant_ends
from uuvkit.planning.spline import SplinePath


def _wavy(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Dense samples of a random smooth curve and random unit normals."""
    rng = np.random.default_rng(seed)
    knots = np.cumsum(rng.normal(scale=3.0, size=(12, 3)), axis=0)
    samples = SplinePath(knots).resample(0.1)
    normals = rng.normal(size=samples.shape)
    return samples, normals / np.linalg.norm(normals, axis=1, keepdims=True)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("tolerance", [0.05, 0.5, 2.0])
def test_reach_is_the_end_of_the_run_of_tolerant_legs(seed, tolerance):
    samples, normals = _wavy(seed)
    last = len(samples) - 1
    for i in (0, last // 3, last - 5):
        start = samples[i] + 0.3 * tolerance * normals[i]  # a pushed waypoint
        high = min(last, i + 200)
        tolerant = [bool(_tolerant_ends(start, samples, normals, i, j, last, tolerance))
                    for j in range(i + 1, high + 1)]
        found = reach(samples, normals, start, i, high, last, tolerance, PUSH_FRACTIONS)
        run = next((n for n, ok in enumerate(tolerant) if not ok), len(tolerant))
        if run == 0:
            assert found is None
            continue
        assert found is not None and tolerant[found - i - 1]  # what it finds is tolerant
        if all(not ok for ok in tolerant[run:]):  # monotone: exactly the end of the run
            assert found == i + run
