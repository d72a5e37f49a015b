"""The tour's order: Held-Karp against every order of every subset, the heuristic against its bound."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.planning.tours.tour_order import (
    EXACT_MAX,
    best_order,
    brute_force_order,
    exact_order,
    given_order,
    heuristic_order,
    lower_bound_m,
    needed_m,
    tour_length,
)


def euclidean(points, home=None) -> np.ndarray:
    """Legs between start (points[0]), destinations (points[1:]) and home (default: the start)."""
    p = np.vstack([points, [points[0] if home is None else home]])
    return np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])


@st.composite
def matrices(draw, max_destinations=6):
    n = draw(st.integers(0, max_destinations))
    pts = np.array(draw(st.lists(st.tuples(st.floats(0, 1000), st.floats(0, 1000)), min_size=n + 1, max_size=n + 1)))
    home = None if draw(st.booleans()) else np.array(draw(st.tuples(st.floats(0, 1000), st.floats(0, 1000))))
    d = euclidean(pts, home)
    if draw(st.booleans()):  # detours: legs longer than straight (still symmetric), as planned legs are
        stretch = np.array(draw(st.lists(st.floats(1.0, 3.0), min_size=d.size, max_size=d.size))).reshape(d.shape)
        stretch = np.maximum(stretch, stretch.T)
        d = d * stretch
    return d


def by_hand(d, return_home, budget):
    """Every subset, largest first, every order: the shortest tour of the largest subset that fits."""
    n = len(d) - 2
    for size in range(n, -1, -1):
        fits = [
            o
            for s in itertools.combinations(range(n), size)
            for o in itertools.permutations(s)
            if budget is None or needed_m(d, o, return_home) <= budget or not o
        ]
        if fits:
            return size, min(tour_length(d, o, return_home) for o in fits)


@settings(max_examples=150, deadline=None)
@given(matrices(), st.booleans(), st.one_of(st.none(), st.floats(0.0, 1.5)))
def test_held_karp_is_the_best_of_every_order(d, return_home, budget_share):
    full = needed_m(d, tuple(range(len(d) - 2)), return_home)
    budget = None if budget_share is None else budget_share * full
    exact = exact_order(d, return_home=return_home, budget_m=budget)
    size, shortest = by_hand(d, return_home, budget)
    assert len(exact.order) == size
    assert exact.length_m == pytest.approx(shortest, rel=1e-9, abs=1e-9)
    assert exact.length_m == pytest.approx(tour_length(d, exact.order, return_home), rel=1e-12, abs=1e-12)
    if budget is not None and exact.order:
        assert needed_m(d, exact.order, return_home) <= budget + 1e-9
    assert sorted(exact.order + exact.left_out) == list(range(len(d) - 2))
    ref = brute_force_order(d, return_home=return_home, budget_m=budget)
    assert ref.length_m == pytest.approx(exact.length_m, rel=1e-9, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(matrices(max_destinations=7), st.booleans())
def test_the_heuristic_is_never_better_than_exact_nor_its_bound_above_the_optimum(d, return_home):
    exact = exact_order(d, return_home=return_home)
    h = heuristic_order(d, return_home=return_home)
    assert sorted(h.order) == list(range(len(d) - 2))
    assert h.length_m >= exact.length_m - 1e-9
    assert h.lower_bound_m <= exact.length_m + 1e-6
    assert lower_bound_m(d, exact.order, return_home, exact.length_m) <= exact.length_m + 1e-6


def test_the_heuristic_is_close_beyond_the_exact_limit():
    rng = np.random.default_rng(7)
    n = EXACT_MAX + 14
    d = euclidean(rng.uniform(0, 2000, (n + 1, 2)))
    order = best_order(d, return_home=True)
    assert order.method.startswith("heuristic") and sorted(order.order) == list(range(n))
    assert order.lower_bound_m > 0.9 * order.length_m  # the 1-tree bound is tight enough to mean something
    assert order.gap == pytest.approx(order.length_m / order.lower_bound_m - 1)


def test_exact_at_its_limit_is_no_longer_than_the_heuristic():
    rng = np.random.default_rng(3)
    d = euclidean(rng.uniform(0, 2000, (EXACT_MAX + 1, 2)))
    exact = best_order(d, return_home=False)
    assert exact.method.startswith("exact") and exact.gap == 0
    assert exact.length_m <= heuristic_order(d, return_home=False).length_m + 1e-9


def test_given_order_keeps_the_order_and_the_longest_prefix_that_fits():
    d = euclidean(np.array([[0, 0], [100, 0], [0, 100], [100, 100]]))
    assert given_order(d, return_home=False).order == (0, 1, 2)
    budget = needed_m(d, (0, 1), False) + 1.0
    g = given_order(d, return_home=False, budget_m=budget)
    assert g.order == (0, 1) and g.left_out == (2,)


def test_unreachable_destinations_are_left_out():
    d = euclidean(np.array([[0, 0], [100, 0], [200, 0]]))
    d[0, 2] = d[2, 0] = d[1, 2] = d[2, 1] = d[3, 2] = d[2, 3] = math.inf
    for choose in (exact_order, heuristic_order, given_order):
        o = choose(d, return_home=True)
        assert o.order == (0,) and o.left_out == (1,)


def test_bad_matrices_are_refused():
    with pytest.raises(ValueError, match="square"):
        exact_order(np.zeros((3, 2)), return_home=False)
    with pytest.raises(ValueError, match="NaN"):
        exact_order(np.full((3, 3), np.nan), return_home=False)
    with pytest.raises(ValueError, match="at most"):
        exact_order(np.zeros((EXACT_MAX + 3, EXACT_MAX + 3)), return_home=False)
