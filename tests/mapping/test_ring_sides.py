"""Every polygon ring's sides made in one pass (``rings_sides``) are each ring's own, worked out
one ring at a time by a loop of the test's own: closing points optional, zero-length sides
dropped."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from uavplan.mapping.obstacle_map import ObstacleMap, PolygonObstacle, rings_sides


def ring_sides(ring: np.ndarray) -> np.ndarray:
    """One ring's sides by hand: corner k to corner k + 1, the last to the first."""
    corners = [tuple(c) for c in ring]
    if len(corners) > 1 and corners[0] == corners[-1]:
        corners = corners[:-1]
    sides = [(*a, *b) for a, b in zip(corners, corners[1:] + corners[:1]) if a != b]
    return np.array(sides, dtype=float).reshape(-1, 4)


corner = st.tuples(st.integers(-4, 4).map(float), st.integers(-4, 4).map(float))  # repeats are likely
ring = st.lists(corner, min_size=1, max_size=9).flatmap(lambda r: st.sampled_from([r, [*r, r[0]]]))


@given(st.lists(ring, max_size=6))
def test_all_rings_at_once_are_each_ring_alone(rings):
    sides, counts = rings_sides(rings)
    alone = [ring_sides(np.asarray(r, dtype=float)) for r in rings]
    assert counts.tolist() == [len(s) for s in alone]
    assert np.array_equal(sides, np.vstack([np.zeros((0, 4)), *alone]))


@given(st.lists(st.tuples(ring, st.lists(ring, max_size=2)), max_size=4))
def test_a_maps_sides_owners_and_spans_follow_its_rings(shapes):
    polygons = tuple(PolygonObstacle(tuple(e), tuple(tuple(h) for h in holes)) for e, holes in shapes)
    m = ObstacleMap((), polygons)
    want, owners, spans, first = [], [], [], 0
    for j, p in enumerate(polygons):
        for k, r in enumerate(p.rings()):
            s = ring_sides(np.asarray(r, dtype=float))
            want.append(s)
            owners += [j] * len(s)
            spans.append((first, len(s), int(k == 0)))
            first += len(s)
    assert np.array_equal(m.segments(), np.vstack([np.zeros((0, 4)), *want]))
    assert m.side_owners().tolist() == owners
    assert m.polygon_rings().tolist() == [list(t) for t in spans]
