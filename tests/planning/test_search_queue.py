"""The lazy search's queue: ways come out of a vertex's pairing heap in (f, via) order, the
vertex heap pops in (key, vertex) order, and a released heap frees every way."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from uavplan.planning.search.search_queue import NONE, add_way, pop_vertex, queue_vertex, release_ways, take_best_way


@given(
    st.lists(
        st.tuples(st.integers(0, 5), st.floats(0, 100, allow_nan=False), st.integers(0, 50)), min_size=1, max_size=200
    ),
    st.integers(0, 4),
)
def test_ways_come_out_in_order_and_are_all_freed(ways, releases):
    n_vertices, m = 6, len(ways)
    root = np.full(n_vertices, NONE, np.int64)
    way_f, way_via = np.array([w[1] for w in ways]), np.array([w[2] for w in ways], np.int64)
    child, sibling = np.empty(m, np.int64), np.empty(m, np.int64)
    for w, (v, _, _) in enumerate(ways):
        add_way(root, way_f, way_via, child, sibling, v, w)
    for v in range(n_vertices):
        expected = sorted((f, via, w) for w, (vv, f, via) in enumerate(ways) if vv == v)
        if v == releases:  # take one, then release the rest: each way comes back exactly once
            taken = [take_best_way(root, way_f, way_via, child, sibling, v)[0]] if expected else []
            free = release_ways(root, child, sibling, v, NONE)
            freed = []
            while free != NONE:
                freed.append(free)
                free = sibling[free]
            assert sorted(taken + freed) == sorted(w for _, _, w in expected)
            assert root[v] == NONE
            continue
        got = []
        while True:
            w, next_f = take_best_way(root, way_f, way_via, child, sibling, v)
            if w == NONE:
                break
            got.append((way_f[w], way_via[w]))
            assert next_f == (expected[len(got)][0] if len(got) < len(expected) else np.inf)
        assert got == [(f, via) for f, via, _ in expected]


@given(st.lists(st.tuples(st.integers(0, 30), st.floats(0, 10, allow_nan=False)), min_size=1, max_size=100))
def test_vertices_pop_by_key_then_index_with_lowered_keys(pushes):
    n = 31
    heap, key, slot = np.empty(n, np.int64), np.full(n, np.inf), np.full(n, NONE, np.int64)
    size = 0
    best = {}
    for v, f in pushes:
        size = queue_vertex(heap, key, slot, size, v, f)
        best[v] = min(best.get(v, np.inf), f)
    out = []
    while size > 0:
        v, size = pop_vertex(heap, key, slot, size)
        out.append((key[v], v))
    assert out == sorted((f, v) for v, f in best.items())
    assert np.all(slot == NONE)
