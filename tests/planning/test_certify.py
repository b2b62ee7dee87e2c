"""The certified collision check: proofs that hold, and grazes between samples caught."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from uuvkit.planning.certify import certify_curve


def spheres(centers, radii):
    centers, radii = np.asarray(centers, float), np.asarray(radii, float)

    def distance(points):
        d = np.linalg.norm(points[:, None, :] - centers[None], axis=2) - radii[None]
        return d.min(axis=1)

    return distance


LINE = np.column_stack([np.linspace(0, 10, 7), np.zeros(7), np.zeros(7)])


def test_a_graze_between_samples_is_caught():
    spacing = 10.0 / 512
    # a tiny sphere on the line, centred between two initial samples: no sample sees it
    distance = spheres([[5.0 + spacing / 2, 0.0, 0.0]], [0.001])
    samples = CubicSpline(np.linspace(0, 1, 7), LINE, axis=0)(np.linspace(0, 1, 513))
    assert distance(samples).min() > 0.005
    cert = certify_curve(LINE, distance, initial_pieces=512)
    assert not cert.clear
    assert cert.min_sampled < 0


@pytest.mark.parametrize("gap", [0.05, 0.01, 1e-4])
def test_clearance_by_the_margin_passes_and_less_fails(gap):
    distance = spheres([[5.0, 0.3 + gap, 0.0]], [0.3])  # the line passes `gap` from the surface
    assert certify_curve(LINE, distance, margin=0.0).clear
    assert certify_curve(LINE, distance, margin=0.5 * gap).clear
    assert not certify_curve(LINE, distance, margin=1.5 * gap).clear


def test_lower_bound_is_a_true_bound_on_random_curves():
    rng = np.random.default_rng(5)
    for _ in range(20):
        knots = np.cumsum(rng.normal(size=(7, 3)), axis=0)
        distance = spheres(rng.uniform(-3, 3, size=(4, 3)) + knots.mean(0),
                           rng.uniform(0.1, 1.0, size=4))
        cert = certify_curve(knots, distance, margin=0.0)
        dense = distance(CubicSpline(np.linspace(0, 1, 7), knots, axis=0)(
            np.linspace(0, 1, 200_001)))
        if cert.clear:
            assert dense.min() > 0
            assert cert.lower_bound <= dense.min() + 1e-12
        else:
            # not clear is either a counter-example or a touch too close to decide
            assert dense.min() <= 1e-3
        assert cert.min_sampled >= dense.min() - 1e-9
