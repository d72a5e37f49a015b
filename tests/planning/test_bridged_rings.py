"""Bridging a ring's narrow pockets for the visibility bound (``planning.geometry.bridged_rings``)."""

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.planning.geometry.bridged_rings import BRIDGE_WINDOW, bridge_ring


def lids(corners, keep):
    n = len(corners)
    after = np.roll(keep, -1)
    return [(int(a), int(b)) for a, b in zip(keep, after) if (b - a) % n != 1]


def test_a_convex_ring_keeps_every_corner():
    ang = np.linspace(0, 2 * math.pi, 12, endpoint=False)
    ring = np.column_stack([np.cos(ang), np.sin(ang)])
    for ccw, left in ((ring, True), (ring[::-1].copy(), False)):
        assert len(bridge_ring(ccw, left, 10.0, BRIDGE_WINDOW)) == 12


def test_a_small_ring_is_never_bridged_round_to_itself():
    """A ring shorter than a lid (12 corners within 2 m, lids up to 5 m) keeps its convex
    corners: the first corner's lid never goes all the way round back to it."""
    ang = np.linspace(0, 2 * math.pi, 12, endpoint=False)
    radius = np.where(np.arange(12) % 2 == 0, 1.0, 0.6)  # a little star: pockets between the tips
    ring = np.column_stack([radius * np.cos(ang), radius * np.sin(ang)])
    keep = bridge_ring(ring, True, 5.0, BRIDGE_WINDOW)
    assert len(keep) >= 3
    assert shapely.Polygon(ring[keep]).area > 0.5 * shapely.Polygon(ring).convex_hull.area


def test_a_narrow_notch_gets_one_lid_a_wide_one_none():
    """A square of 100 m with a notch 2 m wide and 30 m deep: one lid of 2 m across its mouth
    (lids up to 5 m); a notch 8 m wide keeps its sides."""
    for width, want in ((2.0, 1), (8.0, 0)):
        a, b = 50.0 - width / 2, 50.0 + width / 2
        ring = np.array([(0, 0), (100, 0), (100, 100), (b, 100), (b, 70), (a, 70), (a, 100), (0, 100)], float)
        keep = bridge_ring(ring, True, 5.0, BRIDGE_WINDOW)
        found = lids(ring, keep)
        assert len(found) == want
        for i, j in found:
            assert math.isclose(np.hypot(*(ring[j] - ring[i])), width)


@settings(max_examples=60, deadline=None)
@given(st.integers(8, 80), st.floats(0.2, 0.95), st.floats(0.5, 20.0), st.integers(0, 2**32 - 1), st.booleans())
def test_every_lid_is_short_and_bridges_material_side_corners(k, inner, lid_max, seed, ccw):
    """On random star-shaped rings, either orientation: every lid is at most ``lid_max`` long,
    has length, skips no more than the window and only corners on the obstacle's side of it
    (or on it); the lowest corner (a hull corner) and at least one more stay."""
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * math.pi, k))
    radius = rng.uniform(inner * 30.0, 30.0, k)
    ring = np.column_stack([radius * np.cos(ang), radius * np.sin(ang)])
    if not ccw:
        ring = ring[::-1].copy()
    keep = bridge_ring(ring, ccw, lid_max, BRIDGE_WINDOW)
    assert len(keep) >= 2 and len(set(keep.tolist())) == len(keep)
    assert keep[0] == np.lexsort((ring[:, 1], ring[:, 0]))[0]
    n = len(ring)
    for i, j in lids(ring, keep):
        e = ring[j] - ring[i]
        assert 0.0 < np.hypot(*e) <= lid_max
        gap = (j - i) % n
        assert gap <= BRIDGE_WINDOW
        for t in range(1, gap):
            p = ring[(i + t) % n] - ring[i]
            cross = e[0] * p[1] - e[1] * p[0]
            assert (cross if ccw else -cross) >= 0.0
