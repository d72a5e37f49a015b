"""The order of a tour: which destinations, in which order, within an energy budget.

Pure combinatorics over a matrix of leg lengths (m); the legs themselves come from the
planner (``planning.tours.tour``) or, in an unknown town, from lower-bound estimates
(``mission.tour``). Node 0 is where the UAV starts, nodes ``1..n`` the destinations and node
``n + 1`` home (the same place as node 0 for a known map; the mission's home stays where it
took off while node 0 moves with the UAV). ``inf`` marks a leg with no admissible path.

A tour's *length* is its legs from node 0 through the destinations in order, plus the leg to
home when ``return_home`` (the empty tour: just that leg, or nothing). With a budget (m:
battery over energy per metre) a tour *fits* when its length plus, if it does not end at home
anyway, the way home from its last destination is within the budget: the UAV must always be
able to come back (paper step 4).


``best_order``: Held-Karp's dynamic programme over subsets (exact; ``EXACT_MAX`` destinations
at most, 2^n n^2 steps compiled); beyond, nearest neighbour improved by 2-opt and or-opt moves,
its gap stated against Held and Karp's 1-tree lower bound. With a budget the exact programme
picks, among every subset that fits, the largest, then the shortest tour of it; the heuristic
drops the destination whose removal saves most until the tour fits.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from uavplan.mapping.codec import Codec
from uavplan.mapping.jit import njit

EXACT_MAX = 16  # Held-Karp up to here: 2^16 x 16 labels (8 MB), about 17 million steps


@dataclass(frozen=True)
class TourOrder(Codec):
    """Destinations to visit (indices 0..n-1 into the destinations) in order, and how it was found.

    ``length_m`` is the tour's length as defined in the module docstring; ``lower_bound_m`` a
    lower bound of the shortest tour over the same destinations (equal to ``length_m`` when
    ``method`` is exact); ``left_out`` the destinations the budget could not take (indices).
    """

    order: tuple[int, ...]
    length_m: float
    method: str
    lower_bound_m: float
    left_out: tuple[int, ...] = ()

    @property
    def gap(self) -> float:
        """How far above the lower bound the tour may be (0 when exact)."""
        if self.lower_bound_m <= 0:
            return 0.0
        return self.length_m / self.lower_bound_m - 1.0


def tour_length(dist: np.ndarray, order, return_home: bool) -> float:
    """The length (m) of the tour visiting destinations ``order`` (0-based) from node 0.

    Parameters
    ----------
    dist : ndarray, shape (n + 1, n + 1)
        Leg lengths (m): node 0 is the start, node ``i`` destination ``i - 1``.
    order : sequence of int
        Destinations (0-based) in the order visited.
    return_home : bool
        Whether the tour ends back at the start.

    Returns
    -------
    float
        The length (m).
    """
    nodes = [0, *(k + 1 for k in order)]
    if return_home:
        nodes.append(len(dist) - 1)
    return float(sum(dist[a, b] for a, b in zip(nodes, nodes[1:])))


def needed_m(dist: np.ndarray, order, return_home: bool) -> float:
    """What the budget must hold (m): the tour, and the way home after it if it ends elsewhere.

    Parameters
    ----------
    dist : ndarray, shape (n + 1, n + 1)
        Leg lengths (m): node 0 is the start, node ``i`` destination ``i - 1``.
    order : sequence of int
        Destinations (0-based) in the order visited.
    return_home : bool
        Whether the tour ends back at the start.

    Returns
    -------
    float
        The distance to budget for (m).
    """
    length = tour_length(dist, order, return_home)
    if not return_home and order:
        length += float(dist[order[-1] + 1, len(dist) - 1])
    return length


def _check(dist: np.ndarray) -> int:
    d = np.asarray(dist, dtype=float)
    if d.ndim != 2 or d.shape[0] != d.shape[1] or d.shape[0] < 2:
        raise ValueError(f"need a square matrix over start, destinations and home, got shape {d.shape}")
    if np.isnan(d).any() or (d < 0).any():
        raise ValueError("leg lengths must be >= 0 (inf for no path), not NaN")
    return d.shape[0] - 2


@njit(cache=True)
def _held_karp(d, n):
    """Shortest length from node 0 through exactly the destinations of ``mask`` ending at
    destination j (``best[mask, j]``), and the previous destination (``parent``)."""
    full = 1 << n
    best = np.full((full, n), np.inf)
    parent = np.full((full, n), -1, np.int64)
    for j in range(n):
        best[1 << j, j] = d[0, j + 1]
    for mask in range(1, full):
        for j in range(n):
            if not (mask >> j) & 1:
                continue
            c = best[mask, j]
            if c == np.inf:
                continue
            for k in range(n):
                if (mask >> k) & 1:
                    continue
                v = c + d[j + 1, k + 1]
                m2 = mask | (1 << k)
                if v < best[m2, k]:
                    best[m2, k] = v
                    parent[m2, k] = j
    return best, parent


def _popcounts(n: int) -> np.ndarray:
    """How many destinations each subset mask ``0 .. 2^n - 1`` holds."""
    counts = np.zeros(1 << n, dtype=np.int64)
    for j in range(n):
        counts += (np.arange(1 << n) >> j) & 1
    return counts


def exact_order(dist: np.ndarray, *, return_home: bool, budget_m: float | None = None) -> TourOrder:
    """Held-Karp: the shortest tour over every destination, or with ``budget_m`` the largest
    set of destinations that fits, then its shortest tour (exact; ``EXACT_MAX`` at most).

    Parameters
    ----------
    dist : ndarray, shape (n + 1, n + 1)
        Leg lengths (m): node 0 is the start, node ``i`` destination ``i - 1``.
    return_home : bool
        Whether the tour ends back at the start.
    budget_m : float, optional
        The most the tour may fly (m), the way home included; None: no limit.

    Returns
    -------
    TourOrder
        The optimal order.
    """
    d = np.ascontiguousarray(dist, dtype=float)
    n = _check(d)
    if n > EXACT_MAX:
        raise ValueError(f"Held-Karp takes at most {EXACT_MAX} destinations, got {n}")
    if n == 0:
        return TourOrder((), tour_length(d, (), return_home), "exact (Held-Karp)", 0.0)
    best, parent = _held_karp(d, n)
    home = d[1 : n + 1, n + 1]
    length = best + home[None, :] if return_home else best
    needed = best + home[None, :]
    ok = np.isfinite(needed) if budget_m is None else needed <= budget_m
    ok[0, :] = False
    if not ok.any():
        empty = tour_length(d, (), return_home)
        return TourOrder((), empty, "exact (Held-Karp)", empty, tuple(range(n)))
    counts = _popcounts(n)[:, None] * ok
    most = counts.max()
    cand = np.where(counts == most, length, np.inf)
    best_mask, best_last = np.unravel_index(int(np.argmin(cand)), cand.shape)
    j, m = int(best_last), int(best_mask)
    backwards: list[int] = []
    while j >= 0:
        backwards.append(j)
        j, m = int(parent[m, j]), m & ~(1 << j)
    order = tuple(reversed(backwards))
    total = float(cand.min())
    left = tuple(k for k in range(n) if k not in order)
    return TourOrder(order, total, "exact (Held-Karp)", total, left)


def brute_force_order(dist: np.ndarray, *, return_home: bool, budget_m: float | None = None) -> TourOrder:
    """Every order of every subset (the reference for tests and ``uavplan bench tour``; n <= 9).

    Parameters
    ----------
    dist : ndarray, shape (n + 1, n + 1)
        Leg lengths (m): node 0 is the start, node ``i`` destination ``i - 1``.
    return_home : bool
        Whether the tour ends back at the start.
    budget_m : float, optional
        The most the tour may fly (m), the way home included; None: no limit.

    Returns
    -------
    TourOrder
        The optimal order.
    """
    d = np.asarray(dist, dtype=float)
    n = _check(d)
    for size in range(n, -1, -1):
        best, best_len = None, math.inf
        for subset in itertools.combinations(range(n), size):
            for order in itertools.permutations(subset):
                need = needed_m(d, order, return_home)
                if order and (not math.isfinite(need) or (budget_m is not None and need > budget_m)):
                    continue  # (the empty tour is what is left when nothing fits)
                length = tour_length(d, order, return_home)
                if length < best_len:
                    best, best_len = order, length
        if best is not None:
            left = tuple(k for k in range(n) if k not in best)
            return TourOrder(tuple(best), best_len, "brute force", best_len, left)
    raise AssertionError("unreachable: the empty tour always qualifies")


def _mst(w: np.ndarray) -> tuple[float, np.ndarray]:
    """Prim's minimum spanning tree over a full symmetric matrix: (length, degree of each node)."""
    m = len(w)
    inside = np.zeros(m, dtype=bool)
    inside[0] = True
    reach, via = w[0].copy(), np.zeros(m, dtype=np.int64)
    degree = np.zeros(m, dtype=np.int64)
    total = 0.0
    for _ in range(m - 1):
        k = int(np.argmin(np.where(inside, np.inf, reach)))
        total += float(reach[k])
        degree[k] += 1
        degree[via[k]] += 1
        inside[k] = True
        closer = w[k] < reach
        reach, via = np.where(closer, w[k], reach), np.where(closer, k, via)
    return total, degree


def _cycle_weights(dist: np.ndarray, nodes, return_home: bool) -> np.ndarray:
    """The tour as a cycle problem over ``nodes`` (node 0 first; home last when
    ``return_home``). A tour home to the place it started is already a cycle; otherwise a
    dummy node joined by 0 to node 0 and to wherever the tour may end (home, or any
    destination) makes every tour a cycle of the same length, so the shortest cycle (and any
    bound on it) is no longer than the shortest tour."""
    d = np.asarray(dist, dtype=float)
    nodes = list(nodes)
    w = d[np.ix_(nodes, nodes)]
    w = np.minimum(w, w.T)
    finite = w[np.isfinite(w)]
    big = 10.0 * (float(finite.sum()) + 1.0)
    w = np.where(np.isfinite(w), w, big)
    m = len(nodes)
    if return_home and m > 2 and w[0, m - 1] == 0 and np.array_equal(w[0, 1 : m - 1], w[m - 1, 1 : m - 1]):
        return w[: m - 1, : m - 1]  # home is the start: the cycle over start and destinations
    out = np.full((m + 1, m + 1), big)
    out[:m, :m] = w
    ends = [0, m - 1] if return_home else list(range(m))
    out[m, ends] = out[ends, m] = 0.0
    np.fill_diagonal(out, 0.0)
    return out


def lower_bound_m(dist: np.ndarray, order, return_home: bool, upper_m: float, rounds: int = 300) -> float:
    """Held and Karp's 1-tree bound (subgradient ascent) on the shortest tour over the
    destinations of ``order``: no tour over them is shorter. At least the minimum spanning
    tree's length (the first round); close to the optimum in practice, so the heuristic's
    stated gap means something.

    Parameters
    ----------
    dist : ndarray, shape (n + 1, n + 1)
        Leg lengths (m): node 0 is the start, node ``i`` destination ``i - 1``.
    order : sequence of int
        Destinations (0-based) in the order visited.
    return_home : bool
        Whether the tour ends back at the start.
    upper_m : float
        A known tour length (m): the ascent's step size is scaled by it.
    rounds : int
        Subgradient rounds.

    Returns
    -------
    float
        The bound (m).
    """
    n = len(dist) - 2
    nodes = [0, *(k + 1 for k in order)] + ([n + 1] if return_home else [])
    if len(nodes) < 2:
        return 0.0
    w = _cycle_weights(dist, nodes, return_home)
    m = len(w)
    pi = np.zeros(m)
    best = 0.0
    step, stale = 2.0, 0
    for _ in range(rounds):
        wp = w + pi[:, None] + pi[None, :]
        rest, degree = _mst(wp[1:, 1:])  # the tree over all but node 0 ...
        two = np.argsort(wp[0, 1:])[:2]  # ... and node 0's two shortest edges: a 1-tree
        bound = rest + float(wp[0, 1 + two].sum()) - 2.0 * float(pi.sum())
        full_degree = np.concatenate([[2], degree])
        full_degree[1 + two] += 1
        if bound > best + 1e-9:
            best, stale = bound, 0
        else:
            stale += 1
            if stale >= 10:
                step, stale = step / 2, 0
        g = full_degree - 2  # a cycle has degree 2 everywhere: push the others toward it
        norm = float((g * g).sum())
        if norm == 0 or step < 1e-6:
            break
        pi = pi + step * (upper_m - bound) / norm * g
    return min(best, upper_m)


def _improve(d: np.ndarray, order: list[int], return_home: bool) -> list[int]:
    """2-opt (reverse a stretch) and or-opt (move one destination) until neither shortens."""

    def length(o):
        return tour_length(d, o, return_home)

    current = length(order)
    improved = True
    while improved:
        improved = False
        for i in range(len(order) - 1):
            for j in range(i + 1, len(order)):
                candidate = order[:i] + order[i : j + 1][::-1] + order[j + 1 :]
                c = length(candidate)
                if c < current - 1e-9:
                    order, current, improved = candidate, c, True
        for i in range(len(order)):
            rest = order[:i] + order[i + 1 :]
            for j in range(len(rest) + 1):
                candidate = rest[:j] + [order[i]] + rest[j:]
                c = length(candidate)
                if c < current - 1e-9:
                    order, current, improved = candidate, c, True
                    break
    return order


def heuristic_order(dist: np.ndarray, *, return_home: bool, budget_m: float | None = None) -> TourOrder:
    """Nearest neighbour, then 2-opt and or-opt; with a budget, drop the destination whose
    removal saves most until the tour fits. Not exact: ``lower_bound_m`` states the gap.

    Parameters
    ----------
    dist : ndarray, shape (n + 1, n + 1)
        Leg lengths (m): node 0 is the start, node ``i`` destination ``i - 1``.
    return_home : bool
        Whether the tour ends back at the start.
    budget_m : float, optional
        The most the tour may fly (m), the way home included; None: no limit.

    Returns
    -------
    TourOrder
        The order found, with its 1-tree bound.
    """
    d = np.asarray(dist, dtype=float)
    n = _check(d)
    todo = [k for k in range(n) if math.isfinite(d[0, k + 1])]
    order, here = [], 0
    while todo:
        k = min(todo, key=lambda t: d[here, t + 1])
        order.append(k)
        todo.remove(k)
        here = k + 1
    order = _improve(d, order, return_home)
    if budget_m is not None:
        while order and needed_m(d, order, return_home) > budget_m:
            drop = min(range(len(order)), key=lambda i: needed_m(d, order[:i] + order[i + 1 :], return_home))
            order = _improve(d, order[:drop] + order[drop + 1 :], return_home)
    length = tour_length(d, order, return_home)
    left = tuple(k for k in range(n) if k not in order)
    return TourOrder(
        tuple(order),
        length,
        "heuristic (nearest neighbour, 2-opt, or-opt)",
        lower_bound_m(d, order, return_home, length),
        left,
    )


def best_order(dist: np.ndarray, *, return_home: bool, budget_m: float | None = None) -> TourOrder:
    """The shortest tour (exact up to ``EXACT_MAX`` destinations, then the heuristic).

    Parameters
    ----------
    dist : numpy.ndarray
        (n + 2, n + 2) leg lengths (m): node 0 the start, 1..n the destinations, n + 1 home;
        ``inf`` where no admissible path joins two nodes.
    return_home : bool
        The tour ends at home (its last leg counts in its length).
    budget_m : float, optional
        What the battery allows (m): the tour plus the way home from its last destination
        must fit; then the most destinations that fit, and the shortest tour of them.

    Returns
    -------
    TourOrder
        ``order`` (0-based destination indices in visiting order), ``length_m``, ``method``,
        ``lower_bound_m`` (= ``length_m`` when exact) and ``left_out``.

    Raises
    ------
    ValueError
        ``dist`` is not square, is smaller than 2 x 2, or holds NaN or negative lengths.

    Examples
    --------
    >>> import numpy as np
    >>> p = np.array([[0, 0], [30, 0], [0, 10], [10, 10], [0, 0]], dtype=float)  # start, 3 places, home
    >>> d = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])
    >>> tour = best_order(d, return_home=False)
    >>> tour.order, round(tour.length_m, 2), tour.method
    ((1, 2, 0), 42.36, 'exact (Held-Karp)')
    """
    n = _check(dist)
    if n <= EXACT_MAX:
        return exact_order(dist, return_home=return_home, budget_m=budget_m)
    return heuristic_order(dist, return_home=return_home, budget_m=budget_m)


def given_order(dist: np.ndarray, *, return_home: bool, budget_m: float | None = None) -> TourOrder:
    """The destinations in the order given; with a budget, the longest prefix that fits.

    Parameters
    ----------
    dist : ndarray, shape (n + 1, n + 1)
        Leg lengths (m): node 0 is the start, node ``i`` destination ``i - 1``.
    return_home : bool
        Whether the tour ends back at the start.
    budget_m : float, optional
        The most the tour may fly (m), the way home included; None: no limit.

    Returns
    -------
    TourOrder
        The destinations in the given order (a prefix with a budget).
    """
    d = np.asarray(dist, dtype=float)
    n = _check(d)
    order = [k for k in range(n) if math.isfinite(d[0, k + 1])]
    if budget_m is not None:
        while order and needed_m(d, order, return_home) > budget_m:
            order.pop()
    length = tour_length(d, order, return_home)
    left = tuple(k for k in range(n) if k not in order)
    return TourOrder(tuple(order), length, "given", length, left)
