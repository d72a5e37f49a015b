"""The distance kernels: compiled scalar, plain-Python scalar, numpy-vectorised and GEOS agree."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st

from uavplan.planning.geometry.segment_distance import (
    min_distance_to_segments,
    point_segment_distances,
    segment_distance,
    segment_distances,
)

# no coordinates within 1e-100 of zero: GEOS measures a line shorter than about 1e-160 m as
# infinitely far (its squared length underflows; found by hypothesis: (0, 0)-(0, 1) against
# (0, 0)-(0, 3.6e-281) is inf in GEOS, 0 here, which is right)
coord = st.floats(-100.0, 100.0, allow_nan=False).filter(lambda x: x == 0.0 or abs(x) >= 1e-100)
segment = st.tuples(coord, coord, coord, coord)


def geos(a, b):
    return shapely.LineString([a[:2], a[2:]]).distance(shapely.LineString([b[:2], b[2:]]))


@given(segment, segment)
def test_scalar_matches_geos(a, b):
    assume(a[:2] != a[2:] and b[:2] != b[2:])  # zero-length segments: GEOS lines need two points (cases below)
    ref = geos(a, b)
    assert segment_distance(*a, *b) == pytest.approx(ref, abs=1e-9)
    assert segment_distance.py_func(*a, *b) == pytest.approx(ref, abs=1e-9)


@given(st.lists(segment, min_size=1, max_size=8), st.lists(segment, min_size=1, max_size=8))
def test_vectorised_matches_scalar(first, second):
    got = segment_distances(np.array(first), np.array(second))
    for i, a in enumerate(first):
        for j, b in enumerate(second):
            assert got[i, j] == pytest.approx(segment_distance(*a, *b), abs=1e-9)
    assert min_distance_to_segments(np.array(first), np.array(second), chunk=3) == pytest.approx(got.min(), abs=1e-12)


@pytest.mark.parametrize(
    "a, b, expected",
    [
        ((0, 0, 10, 0), (5, -1, 5, 1), 0.0),  # crossing
        ((0, 0, 10, 0), (10, 0, 20, 5), 0.0),  # touching at an end
        ((0, 0, 10, 0), (2, 3, 8, 3), 3.0),  # parallel, overlapping in x
        ((0, 0, 10, 0), (13, 4, 20, 4), 5.0),  # parallel, apart: end to end
        ((0, 0, 10, 0), (12, 0, 20, 0), 2.0),  # collinear, apart
        ((0, 0, 10, 0), (5, 0, 20, 0), 0.0),  # collinear, overlapping
        ((3, 4, 3, 4), (0, 0, 10, 0), 4.0),  # a point
        ((3, 4, 3, 4), (6, 8, 6, 8), 5.0),  # two points
    ],
)
def test_special_cases(a, b, expected):
    assert segment_distance(*map(float, a), *map(float, b)) == pytest.approx(expected, abs=1e-12)
    assert segment_distances(np.array([a], float), np.array([b], float))[0, 0] == pytest.approx(expected, abs=1e-12)


def test_point_distances_match_geos():
    rng = np.random.default_rng(1)
    pts, segs = rng.uniform(-10, 10, (20, 2)), rng.uniform(-10, 10, (15, 4))
    got = point_segment_distances(pts, segs)
    for i, p in enumerate(pts):
        for j, s in enumerate(segs):
            assert got[i, j] == pytest.approx(shapely.Point(p).distance(shapely.LineString([s[:2], s[2:]])), abs=1e-9)


def test_empty_inputs():
    assert min_distance_to_segments(np.zeros((0, 4)), np.ones((3, 4))) == math.inf
