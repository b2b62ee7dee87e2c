"""Shared helpers for the optimiser tests (imported by name: the tests folder is no package)."""

from __future__ import annotations

import importlib.util

import numpy as np

#: Algorithms always available; cmaes joins when the optional ``cma`` package is installed.
ALGORITHMS = ["ica", "pso", "abc", "de"]
if importlib.util.find_spec("cma") is not None:
    ALGORITHMS.append("cmaes")


class Recorder:
    """A vectorised objective that remembers every batch it was given."""

    def __init__(self, fun=None):
        self.fun = fun if fun is not None else (lambda x: np.einsum("ij,ij->i", x, x))
        self.batches: list[np.ndarray] = []

    def __call__(self, points: np.ndarray) -> np.ndarray:
        self.batches.append(np.array(points, copy=True))
        return self.fun(points)

    @property
    def rows(self) -> int:
        return sum(b.shape[0] for b in self.batches)

    @property
    def points(self) -> np.ndarray:
        return np.concatenate(self.batches)
