"""Compiled (numba) time-dependent Dijkstra on a 3-D lattice (:mod:`uuvkit.planning.time_search`).

The plain definition the tests compare it with is a static Dijkstra (``scipy.sparse.csgraph``)
over the same edges in a steady field, where both must give the same least time; in a
time-varying field the label of a node is the time the vehicle gets there, and each edge is
costed in the current at that time (a FIFO network: leaving later never arrives earlier when
the field changes slowly against the edge times, the condition under which Dijkstra's label
setting is exact for time-dependent edges; Kaufman and Smith 1993). Importing this module
imports numba
(without an ahead-of-time build: :mod:`uuvkit.jit`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.jit import njit
from uuvkit.planning.ground_speed_kernels import ground_speed_one
from uuvkit.scene.current.kernels import current_at, locate


@njit(cache=True)
def node_current(pack: Any, nodes: FloatArray, levels: FloatArray, cache: FloatArray,
                 filled: Any, i: int, l0: int, l1: int, w: float
                 ) -> tuple[float, float, float]:
    """The current (m/s) at lattice node ``i`` at the time between the field times
    ``levels[l0]`` and ``levels[l1]`` of weight ``w`` (:func:`uuvkit.scene.current.kernels.locate`).

    The field is linear in time between its times (:mod:`uuvkit.scene.current.field`), so the value
    at a node is the linear interpolation of its values at the two neighbouring levels, each
    evaluated once (``cache (L, N, 3)``, ``filled (L, N)``) when first needed.
    """
    for level in (l0, l1):
        if not filled[level, i]:
            cx, cy, cz = current_at(pack, nodes[i, 0], nodes[i, 1], nodes[i, 2], levels[level])
            cache[level, i, 0] = cx
            cache[level, i, 1] = cy
            cache[level, i, 2] = cz
            filled[level, i] = True
    return ((1.0 - w) * cache[l0, i, 0] + w * cache[l1, i, 0],
            (1.0 - w) * cache[l0, i, 1] + w * cache[l1, i, 1],
            (1.0 - w) * cache[l0, i, 2] + w * cache[l1, i, 2])


@njit(cache=True)
def _push(heap_key: FloatArray, heap_node: Any, size: int, key: float, node: int
          ) -> tuple[FloatArray, Any, int]:
    """Push onto the binary min-heap (grown by doubling); returns the arrays and the size."""
    if size == heap_key.shape[0]:
        bigger_key = np.empty(2 * size)
        bigger_node = np.empty(2 * size, dtype=np.int64)
        bigger_key[:size] = heap_key
        bigger_node[:size] = heap_node
        heap_key, heap_node = bigger_key, bigger_node
    i = size
    heap_key[i] = key
    heap_node[i] = node
    while i > 0:  # sift up
        parent = (i - 1) // 2
        if heap_key[parent] <= heap_key[i]:
            break
        heap_key[i], heap_key[parent] = heap_key[parent], heap_key[i]
        heap_node[i], heap_node[parent] = heap_node[parent], heap_node[i]
        i = parent
    return heap_key, heap_node, size + 1


@njit(cache=True)
def _pop(heap_key: FloatArray, heap_node: Any, size: int) -> tuple[int, int]:
    """Pop the least key's node; returns it and the new size."""
    top = heap_node[0]
    size -= 1
    heap_key[0] = heap_key[size]
    heap_node[0] = heap_node[size]
    i = 0
    while True:  # sift down
        left = 2 * i + 1
        if left >= size:
            break
        child = left
        if left + 1 < size and heap_key[left + 1] < heap_key[left]:
            child = left + 1
        if heap_key[i] <= heap_key[child]:
            break
        heap_key[i], heap_key[child] = heap_key[child], heap_key[i]
        heap_node[i], heap_node[child] = heap_node[child], heap_node[i]
        i = child
    return top, size


@njit(cache=True)
def time_dijkstra(nodes: FloatArray, counts: Any, offsets: Any, edge_ok: Any,
                  weight: FloatArray, pack: Any, levels: FloatArray, cache: FloatArray,
                  filled: Any, speed: float, source: int, target: int, start_time: float
                  ) -> tuple[FloatArray, FloatArray, Any]:
    """Least (weighted) time from ``source`` to every node up to ``target`` on the lattice.

    Parameters
    ----------
    nodes
        ``(N, 3)`` node positions (m), C order over ``counts (3,)`` nodes per axis.
    offsets, edge_ok
        ``(K, 3)`` lattice offsets (cells) and ``(N, K)`` whether node + offset is an edge.
    weight
        ``(N,)`` cost multiplier of the nodes (>= 1; 1 everywhere for the fastest route, more
        near routes found already when looking for another corridor): an edge costs its time
        times the mean weight of its ends.
    pack, levels, cache, filled
        The current (:class:`~uuvkit.scene.current.field.CurrentPack`), the field times used
        ``(L,)`` (s) and the per-node cache of :func:`node_current`.
    speed
        V through the water, m/s.
    source, target, start_time
        Node indices and the time at the source, s.

    Returns
    -------
    cost, clock, previous
        ``(N,)`` the weighted cost (s), the arrival time (s, field time) and the predecessor
        (-1: none) of every node settled or reached; inf where not reached.
    """
    n = nodes.shape[0]
    ny, nz = counts[1], counts[2]
    cost = np.full(n, np.inf)
    clock = np.full(n, np.inf)
    previous = np.full(n, -1, dtype=np.int64)
    settled = np.zeros(n, dtype=np.bool_)
    heap_key = np.empty(1024)
    heap_node = np.empty(1024, dtype=np.int64)
    cost[source] = 0.0
    clock[source] = start_time
    heap_key, heap_node, size = _push(heap_key, heap_node, 0, 0.0, source)
    while size > 0:
        a, size = _pop(heap_key, heap_node, size)
        if settled[a]:
            continue  # a stale entry (lazy deletion)
        settled[a] = True
        if a == target:
            break
        ia, rest = a // (ny * nz), a % (ny * nz)
        ja, ka = rest // nz, rest % nz
        t_a = clock[a]
        l0, l1, w = locate(levels, t_a)  # the departure time's levels, for every edge
        ax, ay, az = node_current(pack, nodes, levels, cache, filled, a, l0, l1, w)
        for k in range(offsets.shape[0]):
            if not edge_ok[a, k]:
                continue
            b = ((ia + offsets[k, 0]) * ny + ja + offsets[k, 1]) * nz + ka + offsets[k, 2]
            if settled[b]:
                continue
            bx, by, bz = node_current(pack, nodes, levels, cache, filled, b, l0, l1, w)
            dx = nodes[b, 0] - nodes[a, 0]
            dy = nodes[b, 1] - nodes[a, 1]
            dz = nodes[b, 2] - nodes[a, 2]
            length = math.sqrt(dx * dx + dy * dy + dz * dz)
            # the edge's current: the mean of its ends' at the departure time (error O(h^2))
            v_g, _ = ground_speed_one(dx / length, dy / length, dz / length, 0.5 * (ax + bx),
                                      0.5 * (ay + by), 0.5 * (az + bz), speed)
            if v_g <= 0.0:
                continue  # the vehicle cannot hold this edge
            dt = length / v_g
            value = cost[a] + dt * 0.5 * (weight[a] + weight[b])
            if value < cost[b]:
                cost[b] = value
                clock[b] = t_a + dt
                previous[b] = a
                heap_key, heap_node, size = _push(heap_key, heap_node, size, value, b)
    return cost, clock, previous
