"""The order the cells are flown in: a travelling-salesman heuristic over (cell, variant).

Each cell can be entered at either end of its first or its last line (four variants of
:meth:`~uuvkit.planning.survey.lines.Cell.traversal`). A tour is built by nearest neighbour from
a few (cell, variant) starts and improved by 2-opt (reversing a stretch of the tour reverses
each of its cells' traversals: entry and exit swap); the shortest tour of straight transition
lengths is kept. This is the usual near-optimal heuristic of coverage planners (Fields2Cover
orders its swaths the same way).
"""

from __future__ import annotations

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.planning.survey.lines import Cell

#: Most first cells the nearest-neighbour tour is started from (each with its four variants).
MAX_STARTS = 4
#: A (cell index, variant) per visited cell, in flying order.
Tour = list[tuple[int, int]]


def _ends(cells: list[Cell]) -> tuple[FloatArray, FloatArray]:
    """Entry and exit points ``(cells, 4, 2)`` of every cell's four variants, m."""
    entries = np.zeros((len(cells), 4, 2))
    exits = np.zeros((len(cells), 4, 2))
    for c, cell in enumerate(cells):
        for v in range(4):
            lines = cell.traversal(v)
            entries[c, v], exits[c, v] = lines[0, 0], lines[-1, 1]
    return entries, exits


def reversed_variant(lines: int, variant: int) -> int:
    """The variant flying ``variant``'s lines backwards (entry <-> exit) in a cell of
    ``lines`` lines: it starts at the other end (bit 0 flips) and its first line is the last
    line of ``variant`` flown the other way (:meth:`Cell.traversal`: line i of a traversal is
    reversed when ``i % 2 == 0`` for bit 1 set, ``== 1`` otherwise)."""
    start_last, first_back = variant & 1, (variant >> 1) & 1
    last_back = first_back ^ ((lines - 1) % 2)
    return (1 - start_last) | ((1 - last_back) << 1)


def _reverse(cells: list[Cell]) -> np.ndarray:
    """``(cells, 4)`` :func:`reversed_variant` of each cell's variants."""
    return np.array([[reversed_variant(c.lines.shape[0], v) for v in range(4)] for c in cells],
                    dtype=np.int64)


def tour_length(cells: list[Cell], tour: Tour) -> float:
    """Sum of the straight transitions between consecutive cells of ``tour``, m."""
    entries, exits = _ends(cells)
    return _length(entries, exits, tour)


def _length(entries: FloatArray, exits: FloatArray, tour: Tour) -> float:
    c, v = np.array(tour).T
    return float(np.sum(np.linalg.norm(entries[c[1:], v[1:]] - exits[c[:-1], v[:-1]], axis=1)))


def _nearest_neighbour(entries: FloatArray, exits: FloatArray, first: tuple[int, int]) -> Tour:
    tour = [first]
    left = np.ones(entries.shape[0], dtype=bool)
    left[first[0]] = False
    while left.any():
        here = exits[tour[-1]]
        gaps = np.linalg.norm(entries - here, axis=2)
        gaps[~left] = np.inf
        c, v = np.unravel_index(int(np.argmin(gaps)), gaps.shape)
        tour.append((int(c), int(v)))
        left[c] = False
    return tour


def _two_opt(entries: FloatArray, exits: FloatArray, reverse: np.ndarray, tour: Tour) -> Tour:
    n_variants = entries.shape[1]
    flat_in = entries.reshape(-1, 2)
    flat_out = exits.reshape(-1, 2)
    # gap[a, b]: from the exit of (cell, variant) a to the entry of b, flattened c * 4 + v
    gap = np.linalg.norm(flat_in[None, :, :] - flat_out[:, None, :], axis=2)
    nodes = [c * n_variants + v for c, v in tour]
    flip = (np.arange(reverse.shape[0])[:, None] * n_variants + reverse).reshape(-1)
    improved = True
    while improved:
        improved = False
        for i in range(len(nodes)):
            for j in range(i + 1, len(nodes)):
                first, last = flip[nodes[j]], flip[nodes[i]]  # the reversed stretch's ends
                before = after = 0.0
                if i > 0:
                    before += gap[nodes[i - 1], nodes[i]]
                    after += gap[nodes[i - 1], first]
                if j + 1 < len(nodes):
                    before += gap[nodes[j], nodes[j + 1]]
                    after += gap[last, nodes[j + 1]]
                if after < before - 1e-9:
                    nodes[i:j + 1] = [int(flip[k]) for k in nodes[i:j + 1][::-1]]
                    improved = True
    return [(k // n_variants, k % n_variants) for k in nodes]


def order_cells(cells: list[Cell], starts: int = MAX_STARTS) -> Tour:
    """The (cell index, variant) tour of least transition length the heuristic finds, from
    ``starts`` first cells (spread over the list) with their four variants each."""
    entries, exits = _ends(cells)
    reverse = _reverse(cells)
    firsts = np.unique(np.linspace(0, len(cells) - 1, min(len(cells), starts)).astype(int))
    tours = [_two_opt(entries, exits, reverse, _nearest_neighbour(entries, exits, (int(c), v)))
             for c in firsts for v in range(4)]
    return min(tours, key=lambda t: _length(entries, exits, t))
