"""The ICA's decade compiled with numba: the same steps as the plain definitions
:func:`uuvkit.optimize.empires.advance_decade` and :func:`~uuvkit.optimize.empires.settle_decade`.

The state lives in four arrays that the kernels update in place: ``positions (n, d)``,
``costs (n,)``, ``empire (n,)`` (labels ``0 .. k-1``) and ``imperialists (n,)`` (the first
``k`` entries are the imperialists of empires ``0 .. k-1``). The random numbers are those of
:func:`uuvkit.optimize.empires.draw_decades` (drawn by :func:`draw_kernel`, numba's version of
numpy's generator methods, from the same stream) and passed in, and every sum is taken in
numpy's pairwise order, so that a compiled run and a plain one give the same result bit for
bit (with ``normalisation="log"`` the logarithm is numba's, which may differ from numpy's in
the last bit). Between two evaluations the loop makes one call, :func:`step_kernel`.

Imported on first use only (``import uuvkit`` does not load numba).
"""

from __future__ import annotations

import numpy as np

from uuvkit.jit import njit

#: Codes of the normalisations passed to :func:`settle_kernel` (``empires.NORMALISATIONS``).
NORMALISATION_CODES = {"cost": 0, "rank": 1, "log": 2}


@njit(cache=True, inline="always")  # no call (and no reference counting) per sum
def _block_sum(a, lo, n):  # type: ignore[no-untyped-def]
    # numpy's pairwise summation of a block of n <= 128 values (DOUBLE_pairwise_sum)
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    stop = n - n % 8
    while i < stop:
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True, inline="always")
def _pairwise(a, lo, n):  # type: ignore[no-untyped-def]
    """``a[lo:lo + n].sum()`` in numpy's pairwise order, so that sums match numpy's bit for bit.

    A loop that calls this for short sums runs slower for the call to :func:`_pairwise_tree`
    it then contains, even if never taken: :func:`_row_sums` sums many rows at once.
    """
    if n <= 128:
        return _block_sum(a, lo, n)
    return _pairwise_tree(a, lo, n)


@njit(cache=True)
def _row_sums(flat, m, d, out):  # type: ignore[no-untyped-def]
    """``out[j] = flat[j d:(j + 1) d].sum()`` for ``j < m`` in numpy's pairwise order (the rows
    of an ``(m, d)`` array, as ``a.sum(axis=1)``), the length tested once for all rows."""
    if d <= 128:
        for j in range(m):
            out[j] = _block_sum(flat, j * d, d)
    else:
        for j in range(m):
            out[j] = _pairwise_tree(flat, j * d, d)


@njit(cache=True)
def _pairwise_tree(a, lo, n):  # type: ignore[no-untyped-def]
    """:func:`_pairwise` of ``n > 128`` values: numpy splits them at
    ``half = n // 2 - (n // 2) % 8`` and adds the two halves' sums; this walks the same tree
    without recursion (a recursive function does not survive numba's on-disk cache).
    """
    # explicit post-order walk: frames (lo, n, stage), partial sums on a value stack
    f_lo = np.empty(64, dtype=np.int64)
    f_n = np.empty(64, dtype=np.int64)
    f_stage = np.empty(64, dtype=np.int64)
    values = np.empty(64)
    top = 0
    nv = 0
    f_lo[0], f_n[0], f_stage[0] = lo, n, 0
    while top >= 0:
        c_lo, c_n, stage = f_lo[top], f_n[top], f_stage[top]
        if c_n <= 128:
            values[nv] = _block_sum(a, c_lo, c_n)
            nv += 1
            top -= 1
            continue
        half = c_n // 2
        half -= half % 8
        if stage == 0:
            f_stage[top] = 1
            top += 1
            f_lo[top], f_n[top], f_stage[top] = c_lo, half, 0
        elif stage == 1:
            f_stage[top] = 2
            top += 1
            f_lo[top], f_n[top], f_stage[top] = c_lo + half, c_n - half, 0
        else:
            right = values[nv - 1]
            left = values[nv - 2]
            nv -= 2
            values[nv] = left + right
            nv += 1
            top -= 1
    return values[0]


@njit(cache=True)
def _power_values(values, code):  # type: ignore[no-untyped-def]
    # empires.power_values: the costs, their average ranks, or sign(c) log(1 + |c|)
    k = values.size
    out = np.empty(k)
    if code == 0:
        for j in range(k):  # not out[:] = values: that compiles numba's shape-mismatch error
            out[j] = values[j]  # formatting (3 s CPU on a first run)
    elif code == 1:
        order = np.argsort(values, kind="mergesort")
        start = 0
        while start < k:
            stop = start + 1
            while stop < k and values[order[stop]] == values[order[start]]:
                stop += 1
            mean = start + 0.5 * (stop - start - 1)
            for j in range(start, stop):
                out[order[j]] = mean
            start = stop
    else:
        for j in range(k):
            out[j] = np.sign(values[j]) * np.log1p(abs(values[j]))
    return out


@njit(cache=True)
def _round_half_up(value):  # type: ignore[no-untyped-def]
    return np.int64(np.floor(value + 0.5))


@njit(cache=True, ahead_of_time=True)
def draw_kernel(rng, decades, width, n, d):  # type: ignore[no-untyped-def]
    """``rng.random((decades, width))`` then ``rng.standard_normal((decades, n, d))``.

    numba's Generator methods are numpy's algorithms (the same ziggurat) drawing from the same
    bit generator, so the numbers and the stream's state afterwards are numpy's bit for bit
    (a test checks it); compiled, the standard normals cost about a third of numpy's time.
    """
    uniform = rng.random((decades, width))
    side = rng.standard_normal((decades, n, d))
    return uniform, side


def draw_decades(rng, decades, n, d, settings):  # type: ignore[no-untyped-def]
    """:func:`uuvkit.optimize.empires.draw_decades`, the same numbers, drawn by
    :func:`draw_kernel`."""
    from uuvkit.optimize import empires as ops

    if d == 1:  # no Gaussian part
        return ops.draw_decades(rng, decades, n, d, settings)
    uniform, side = draw_kernel(rng, decades, ops.draw_width(n, d, settings.revolution), n, d)
    return uniform, ops.tan_angles(uniform, n, settings.gamma), side


@njit(cache=True)
def advance_kernel(positions, empire, imperialists, k, uniform, tan_theta, side, beta,  # type: ignore[no-untyped-def]
                   lower, upper, rate, index, moved):
    """Assimilation (eq. 75) and revolution (``rate > 0``) of every colony, into buffers.

    Writes the ``m = n - k`` colonies in ascending order into ``index[:m]`` and their new
    positions into ``moved[:m]`` (as :func:`uuvkit.optimize.empires.advance_decade` returns
    them; the buffers are reused from decade to decade) and returns ``m``.
    """
    n, d = positions.shape
    is_imperialist = np.zeros(n, dtype=np.bool_)
    for e in range(k):
        is_imperialist[imperialists[e]] = True
    m = n - k
    j = 0
    for i in range(n):
        if not is_imperialist[i]:
            index[j] = i
            j += 1
    # in passes over all colonies, each pass's sums by _row_sums (in one pass per colony the
    # sums called the tree walk and ran a fifth slower); row j of the flat (m, d) buffers
    # belongs to colony j
    towards = np.empty(m * d)
    products = np.empty(m * d)
    squared = np.empty(m)
    for j in range(m):  # the direction to the imperialist
        i = index[j]
        ruler = imperialists[empire[i]]
        for c in range(d):
            t = positions[ruler, c] - positions[i, c]
            towards[j * d + c] = t
            products[j * d + c] = t * t
    _row_sums(products, m, d, squared)  # its squared length
    if d > 1:
        along = np.empty(m)
        for j in range(m):
            for c in range(d):
                products[j * d + c] = side[j, c] * towards[j * d + c]
        _row_sums(products, m, d, along)
        orthogonal = np.empty(m * d)
        for j in range(m):  # the side draw without its component along the direction
            a = along[j] / max(squared[j], 1e-300)
            for c in range(d):
                o = side[j, c] - a * towards[j * d + c]
                orthogonal[j * d + c] = o
                products[j * d + c] = o * o
        side_squared = np.empty(m)
        _row_sums(products, m, d, side_squared)
    for j in range(m):  # (position + step d) + x tan(theta) along the orthogonal, clipped
        i = index[j]
        step = uniform[j] * beta  # eq. 75: x = step * d ~ U(0, beta d)
        if d > 1:
            sideways = step * np.sqrt(squared[j] / max(side_squared[j], 1e-300)) * tan_theta[j]
            for c in range(d):
                value = positions[i, c] + step * towards[j * d + c]
                value += sideways * orthogonal[j * d + c]  # x tan(theta)
                moved[j, c] = min(max(value, lower[c]), upper[c])
        else:
            for c in range(d):
                value = positions[i, c] + step * towards[j * d + c]
                moved[j, c] = min(max(value, lower[c]), upper[c])
    if rate > 0.0 and m > 0:
        start = 3 * n + 1
        labels = np.empty(m, dtype=np.int64)
        keys = np.empty(m)
        for j in range(m):
            labels[j] = empire[index[j]]
            keys[j] = uniform[start + j]
        # lexsort((keys, labels)): by empire, then by key (both sorts stable)
        by_key = np.argsort(keys, kind="mergesort")
        order = by_key[np.argsort(labels[by_key], kind="mergesort")]
        counts = np.zeros(k, dtype=np.int64)
        for j in range(m):
            counts[labels[j]] += 1
        rank = 0
        for t in range(m):
            j = order[t]
            if t > 0 and labels[order[t - 1]] != labels[j]:
                rank = 0
            if rank < _round_half_up(rate * counts[labels[j]]):
                for c in range(d):
                    value = lower[c] + uniform[start + n + j * d + c] * (upper[c] - lower[c])
                    moved[j, c] = min(max(value, lower[c]), upper[c])
            rank += 1
    return m


@njit(cache=True)
def _total_costs(costs, empire, imperialists, k, zeta):  # type: ignore[no-untyped-def]
    # eq. 76, summed as np.bincount does (index order), the imperialist's cost then removed
    n = costs.size
    sums = np.zeros(k)
    counts = np.zeros(k, dtype=np.int64)
    for i in range(n):
        sums[empire[i]] += costs[i]
        counts[empire[i]] += 1
    total = np.empty(k)
    for e in range(k):
        ruler_cost = costs[imperialists[e]]
        colonies = counts[e] - 1
        mean = (sums[e] - ruler_cost) / colonies if colonies > 0 else 0.0
        total[e] = ruler_cost + zeta * mean
    return total


@njit(cache=True)
def _merge(empire, imperialists, k, absorbed, into):  # type: ignore[no-untyped-def]
    # empires._merge: dissolve the absorbed empires into `into`, renumber, return the new k
    renumber = np.empty(k, dtype=np.int64)
    kept = 0
    for e in range(k):
        renumber[e] = kept
        if not absorbed[e]:
            imperialists[kept] = imperialists[e]
            kept += 1
    for i in range(empire.size):
        e = empire[i]
        empire[i] = renumber[into[e]] if absorbed[e] else renumber[e]
    return kept


@njit(cache=True)
def settle_kernel(positions, costs, empire, imperialists, k, index, moved, new_costs,  # type: ignore[no-untyped-def]
                  uniform, zeta, unite_distance, competition_probability, code):
    """Move the evaluated colonies, swap, total cost, union, competition and elimination, in
    place; returns the new number of empires (as :func:`uuvkit.optimize.empires.settle_decade`).
    """
    n, d = positions.shape
    for j in range(new_costs.size):
        i = index[j]
        for c in range(d):
            positions[i, c] = moved[j, c]
        costs[i] = new_costs[j]
    # swap: the best country of each empire rules (ties keep the ruler, then the lowest index)
    for i in range(n):
        e = empire[i]
        if costs[i] < costs[imperialists[e]]:
            imperialists[e] = i
    total = _total_costs(costs, empire, imperialists, k, zeta)
    if unite_distance > 0.0 and k >= 2:
        buffer = np.empty(d)
        best_gap = np.inf
        bi, bj = 0, 0
        for a in range(k):
            for b in range(a + 1, k):
                for c in range(d):
                    diff = positions[imperialists[a], c] - positions[imperialists[b], c]
                    buffer[c] = diff * diff
                gap = np.sqrt(_pairwise(buffer, 0, d))
                if gap < best_gap:
                    best_gap, bi, bj = gap, a, b
        if best_gap < unite_distance:
            if costs[imperialists[bi]] <= costs[imperialists[bj]]:
                strong, weak = bi, bj
            else:
                strong, weak = bj, bi
            absorbed = np.zeros(k, dtype=np.bool_)
            absorbed[weak] = True
            into = np.full(k, strong, dtype=np.int64)
            k = _merge(empire, imperialists, k, absorbed, into)
            total = _total_costs(costs, empire, imperialists, k, zeta)
    p = competition_probability
    if p >= 1.0 or uniform[3 * n] < p:
        if k == 1:
            heir = 0
        else:
            weakest = np.argmax(total)
            values = _power_values(total, code)
            top = values.max()
            normalised = values - top  # eq. 77
            s = _pairwise(normalised, 0, k)
            gap = np.empty(k)
            for e in range(k):
                power = 1.0 / k if s == 0.0 else abs(normalised[e] / s)  # eq. 78
                gap[e] = power - uniform[2 * n + e]  # eq. 79-81: D = P - R
            gap[weakest] = -np.inf
            heir = int(np.argmax(gap))
            loser = -1
            for i in range(n):
                if empire[i] == weakest and imperialists[weakest] != i:
                    if loser < 0 or costs[i] > costs[loser]:
                        loser = i
            if loser >= 0:
                empire[loser] = heir
    else:
        heir = int(np.argmin(total))
    # elimination: an empire without colony joins the heir
    members = np.zeros(k, dtype=np.int64)
    for i in range(n):
        members[empire[i]] += 1
    absorbed = np.zeros(k, dtype=np.bool_)
    any_empty = False
    for e in range(k):
        if members[e] == 1 and e != heir:
            absorbed[e] = True
            any_empty = True
    if any_empty:
        into = np.full(k, heir, dtype=np.int64)
        k = _merge(empire, imperialists, k, absorbed, into)
    return k


@njit(cache=True, ahead_of_time=True)
def step_kernel(positions, costs, empire, imperialists, k, index, moved, new_costs,  # type: ignore[no-untyped-def]
                settle_uniform, uniform, tan_theta, side, row, beta, lower, upper, rate, zeta,
                unite_distance, competition_probability, code, stop_at_one, settle, advance):
    """One call between two evaluations: :func:`settle_kernel` for the decade just evaluated
    (random numbers ``settle_uniform``; with ``settle``), then :func:`advance_kernel` for the
    next one (row ``row`` of the drawn ``uniform``, ``tan_theta`` and ``side``; with
    ``advance``), unless ``stop_at_one`` and the settling left a single empire. Returns the
    number of empires.

    The first decade's advance (``settle`` False) and the last decade's settling (``advance``
    False) are calls of this kernel too: a command then loads one cached kernel for the
    decades instead of three (each cache load costs milliseconds of a CLI start-up).
    """
    if settle:
        k = settle_kernel(positions, costs, empire, imperialists, k, index, moved, new_costs,
                          settle_uniform, zeta, unite_distance, competition_probability, code)
    if advance and not (settle and stop_at_one and k == 1):
        advance_kernel(positions, empire, imperialists, k, uniform[row], tan_theta[row],
                       side[row], beta, lower, upper, rate, index, moved)
    return k
