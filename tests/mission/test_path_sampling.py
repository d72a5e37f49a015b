"""Free-space's reading of the optimistic way (``leave_point``, ``exit_point``) is the same
whether the way ends near or 1000 km off: it reads only as far as the way can be in the region.

The oracle reads the whole way every metre with shapely alone (what the strategy did before it
stopped early) and never calls the clipping it checks."""

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.mission.strategies.free_space import SAMPLE_M, exit_point, last_along_in_box, leave_point

coordinate = st.floats(-300, 300, allow_nan=False)
points = st.lists(st.tuples(coordinate, coordinate), min_size=2, max_size=6)


def read_whole(path, region):
    line = shapely.LineString(path)
    s = np.append(np.arange(0.0, line.length, SAMPLE_M), line.length)
    pts = shapely.get_coordinates(shapely.line_interpolate_point(line, s))
    return s, pts, shapely.contains_xy(region, pts[:, 0], pts[:, 1])


def whole_leave(path, region):
    s, pts, inside = read_whole(path, region)
    if not inside.any():
        return pts[0], 0.0, pts[min(1, len(pts) - 1)]
    last = int(np.flatnonzero(inside)[-1])
    return pts[last], float(s[last]), pts[last + 1] if last + 1 < len(pts) else None


def whole_exit(path, region):
    _, pts, inside = read_whole(path, region)
    outside = np.flatnonzero(~inside)
    return None if len(outside) == 0 or outside[0] == 0 else pts[outside[0] - 1]


def same(a, b) -> bool:
    return (a is None and b is None) or (a is not None and b is not None and np.allclose(a, b, atol=1e-9))


@settings(max_examples=150, deadline=None)
@given(points, st.tuples(coordinate, coordinate, st.floats(5, 200), st.floats(5, 200)), st.sampled_from([1, 30, 300]))
def test_the_way_is_read_as_if_whole(path, box, far):
    x, y, w, h = box
    region = shapely.box(x, y, x + w, y + h).union(shapely.Point(x, y).buffer(w / 3))
    path = [*path[:-1], (path[-1][0] * far, path[-1][1] * far)]  # the last vertex up to 90 km off
    got, want = leave_point(np.array(path), region), whole_leave(path, region)
    assert same(got[0], want[0]) and math.isclose(got[1], want[1], abs_tol=1e-9) and same(got[2], want[2])
    assert same(exit_point(np.array(path), region), whole_exit(path, region))


@settings(max_examples=100, deadline=None)
@given(points, st.tuples(coordinate, coordinate, st.floats(1, 200), st.floats(1, 200)))
def test_the_last_distance_in_the_box_is_where_a_fine_reading_last_finds_the_way_in_it(path, box):
    x, y, w, h = box
    line = shapely.LineString(path)
    s = np.linspace(0.0, line.length, 20001)
    pts = shapely.get_coordinates(shapely.line_interpolate_point(line, s))
    tol = 0.0  # strict: a sample on the box counts, one a hair outside does not
    inside = (pts[:, 0] >= x - tol) & (pts[:, 0] <= x + w + tol) & (pts[:, 1] >= y - tol) & (pts[:, 1] <= y + h + tol)
    got = last_along_in_box(np.array(path, float), (x, y, x + w, y + h))
    if not inside.any():
        assert got == -math.inf or shapely.distance(line, shapely.box(x, y, x + w, y + h)) < 1e-6
        return
    assert got >= s[inside].max() - 1e-6  # never short of the last reading in the box
    assert line.interpolate(got).distance(shapely.box(x, y, x + w, y + h)) < 1e-6  # and there, in it


def test_an_empty_region_and_a_way_that_stays_inside():
    path = np.array([(0.0, 0.0), (1e6, 0.0)])
    assert last_along_in_box(path, shapely.Polygon().bounds) == -math.inf
    point, along, after = leave_point(path, shapely.Polygon())
    assert along == 0.0 and same(point, (0, 0)) and same(after, (SAMPLE_M, 0))
    short = np.array([(0.0, 0.0), (10.0, 0.0)])
    assert (
        leave_point(short, shapely.box(-1, -1, 20, 1))[2] is None
        and exit_point(short, shapely.box(-1, -1, 20, 1)) is None
    )
