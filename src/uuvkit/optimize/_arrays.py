"""Small array helpers shared by the optimisers."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def clip_into(
    points: NDArray[np.float64], lower: NDArray[np.float64], upper: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``points`` clipped to ``[lower, upper]`` (a new array; faster than ``np.clip``)."""
    return np.minimum(np.maximum(points, lower), upper)


def group_starts(sorted_labels: NDArray[np.int64]) -> NDArray[np.int64]:
    """Positions where a new group starts in an array of sorted labels."""
    flags = np.empty(sorted_labels.size, dtype=bool)
    flags[:1] = True
    np.not_equal(sorted_labels[1:], sorted_labels[:-1], out=flags[1:])
    return np.flatnonzero(flags)
