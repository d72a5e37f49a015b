"""The exact method's arc test: the exact distance between an arc and a segment, against GEOS
on a finely sampled arc (hypothesis-drawn arcs and segments)."""

import math

import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from planning.tangent_search import arc_segment_distance, arc_sweep, on_arc

coord = st.floats(-30.0, 30.0, allow_nan=False)
SAMPLES = 20000


def sampled_arc(cx, cy, r, a0, sweep, sense):
    """The arc as a polyline of points on it (chords: within r (1 - cos(step / 2)) of it)."""
    k = SAMPLES
    return shapely.LineString([(cx + r * math.cos(a0 + sense * sweep * i / k), cy + r * math.sin(a0 + sense * sweep * i / k))
                               for i in range(k + 1)])


@settings(max_examples=150, deadline=None)
@given(coord, coord, st.floats(0.5, 20.0), st.floats(-math.pi, math.pi), st.floats(0.0, 2 * math.pi - 1e-3),
       st.sampled_from([1.0, -1.0]), coord, coord, coord, coord)
def test_the_arc_segment_distance_equals_geos_on_the_sampled_arc(cx, cy, r, a0, sweep, sense, ax, ay, bx, by):
    exact = arc_segment_distance(cx, cy, r, a0, sweep, sense, ax, ay, bx, by)
    segment = shapely.LineString([(ax, ay), (bx, by)]) if (ax, ay) != (bx, by) else shapely.Point(ax, ay)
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
