"""The exact method's arc test: the exact distance between an arc and a segment, against GEOS
on a finely sampled arc (hypothesis-drawn arcs and segments)."""

import math

import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.planning.exact.tangent_search import arc_segment_distance, arc_sweep, on_arc

coord = st.floats(-30.0, 30.0, allow_nan=False)
SAMPLES = 20000


def sampled_arc(cx, cy, r, a0, sweep, sense):
    """The arc as a polyline of points on it (chords: within r (1 - cos(step / 2)) of it); an
    arc shorter than 1e-12 m as its start (GEOS measures nothing to a line of points that all
    coincide: inf, as for a segment of denormal length)."""
    k = SAMPLES
    if r * sweep <= 1e-12:
        return shapely.Point(cx + r * math.cos(a0), cy + r * math.sin(a0))
    return shapely.LineString(
        [
            (cx + r * math.cos(a0 + sense * sweep * i / k), cy + r * math.sin(a0 + sense * sweep * i / k))
            for i in range(k + 1)
        ]
    )


@settings(max_examples=150, deadline=None)
@given(
    coord,
    coord,
    st.floats(0.5, 20.0),
    st.floats(-math.pi, math.pi),
    st.floats(0.0, 2 * math.pi - 1e-3),
    st.sampled_from([1.0, -1.0]),
    coord,
    coord,
    coord,
    coord,
)
def test_the_arc_segment_distance_equals_geos_on_the_sampled_arc(cx, cy, r, a0, sweep, sense, ax, ay, bx, by):
    exact = arc_segment_distance(cx, cy, r, a0, sweep, sense, ax, ay, bx, by)
    # GEOS measures nothing to a segment of denormal length (inf): shorter than 1e-12 m, the
    # segment is its end (within the 1e-9 allowed below)
    long_enough = math.dist((ax, ay), (bx, by)) > 1e-12
    segment = shapely.LineString([(ax, ay), (bx, by)]) if long_enough else shapely.Point(ax, ay)
    sampled = sampled_arc(cx, cy, r, a0, sweep, sense).distance(segment)
    step = sweep / SAMPLES
    # a chord lies at most its sagitta inside the arc; every point of the arc is within half a
    # step's length of a sample, which lies on the arc
    assert sampled - r * step / 2 - 1e-9 <= exact <= sampled + r * (1 - math.cos(step / 2)) + 1e-9


def test_a_segment_through_the_circle_but_past_the_arc_is_not_on_it():
    # the arc: the upper half of the unit circle, counter-clockwise from east; the segment crosses
    # the lower half only, its nearest point to the arc is the arc's end (1, 0) or (-1, 0)
    d = arc_segment_distance(0.0, 0.0, 1.0, 0.0, math.pi, 1.0, -0.5, -2.0, -0.5, -0.2)
    assert math.isclose(d, math.hypot(0.5, 0.2), rel_tol=1e-12)
    assert arc_segment_distance(0.0, 0.0, 1.0, 0.0, math.pi, 1.0, -0.5, -2.0, -0.5, 2.0) == 0.0


def test_sweeps_and_directions_on_an_arc():
    assert math.isclose(arc_sweep(0.0, math.pi / 2, 1.0), math.pi / 2)
    assert math.isclose(arc_sweep(0.0, math.pi / 2, -1.0), 1.5 * math.pi)
    assert arc_sweep(1.0, 1.0 - 1e-12, 1.0) == 0.0  # a rounding backwards is no turn, not a whole one
    assert on_arc(0.1, 0.0, 0.2, 1.0) and not on_arc(-0.1, 0.0, 0.2, 1.0) and on_arc(-0.1, 0.0, 0.2, -1.0)


side_coord = st.floats(-60.0, 60.0, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(
    st.lists(st.tuples(side_coord, side_coord, side_coord, side_coord), min_size=1, max_size=6),
    st.floats(1.0, 10.0),
    st.sampled_from([1.0, -1.0]),
    st.lists(st.floats(-math.pi, math.pi), min_size=8, max_size=8),
    st.floats(1.0, 150.0),
)
def test_a_tangent_longer_than_its_bound_comes_closer_than_the_floor_to_a_side(sides, r, sense, directions, length):
    """The exact method's visibility bound: where it says a tangent of this direction and
    length is blocked, the segment (from its tangent point on the disc at the origin) really
    comes within the floor of a side (GEOS)."""
    import numpy as np

    from uavplan.planning.exact.tangent_bound import TANGENT_BINS, bound_of, tangent_bound
    from uavplan.planning.interest_points.graph import side_index
    from uavplan.planning.tolerance import BOUND_RTOL, clearance_floor

    segs = np.array(sides, dtype=float)
    floor_d = clearance_floor(r)
    index = side_index(segs, np.array([[-r, -r], [r, r]]), r)
    bound = np.empty(TANGENT_BINS)
    tangent_bound(
        0.0,
        0.0,
        sense,
        r,
        floor_d * (1 - BOUND_RTOL),
        segs,
        index,
        np.zeros(len(segs), np.int64),
        1,
        np.empty(len(segs), np.int64),
        bound,
    )
    walls = shapely.MultiLineString([[(a, b), (c, d)] for a, b, c, d in sides])
    for theta in [*directions, *(-math.pi + (k + 0.5) * 2 * math.pi / TANGENT_BINS for k in range(0, TANGENT_BINS, 7))]:
        ux, uy = math.cos(theta), math.sin(theta)
        limit = bound_of(bound, ux, uy)
        tx, ty = sense * r * uy, -sense * r * ux  # the tangent point: the centre at sense r on the left
        for span in (length, limit * (1 + 1e-9) + 1e-9):  # a drawn length, and just past the bound
            if span <= limit or math.isinf(span):
                continue
            tangent = shapely.LineString([(tx, ty), (tx + span * ux, ty + span * uy)])
            assert tangent.distance(walls) < floor_d, (theta, span, limit)


def test_a_wall_ahead_bounds_the_tangents_that_run_into_it():
    import numpy as np

    from uavplan.planning.exact.tangent_bound import TANGENT_BINS, bound_of, tangent_bound
    from uavplan.planning.interest_points.graph import side_index

    segs = np.array([[40.0, -30.0, 40.0, 30.0]])  # a wall 40 m east, 60 m long
    index = side_index(segs, np.array([[-10.0, -10.0], [10.0, 10.0]]), 10.0)
    for sense in (1.0, -1.0):
        bound = np.empty(TANGENT_BINS)
        tangent_bound(
            0.0,
            0.0,
            sense,
            10.0,
            9.9,
            segs,
            index,
            np.zeros(1, np.int64),
            1,
            np.empty(1, np.int64),
            bound,
        )
        assert bound_of(bound, 1.0, 0.0) <= math.hypot(40.0, 30.0)  # straight at it: blocked by the wall's far end
        assert bound_of(bound, -1.0, 0.0) == math.inf  # away from it: nothing
