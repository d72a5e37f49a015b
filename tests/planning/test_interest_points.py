"""Eq. (13) positions by hand, and theorem 3 on random points."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from uavplan.mapping import Rectangle
from uavplan.planning.geometry.segment_distance import segment_distance
from uavplan.planning.interest_points.points import interest_points


def test_horizontal_side_by_hand():
    # C = (0, 0), D = (10, 0), rho = 2: the points sit at rho*sqrt(2), 45 degrees off the side
    pts = interest_points(np.array([[0.0, 0.0, 10.0, 0.0]]), 2.0)
    assert pts.tolist() == [[-2.0, -2.0], [-2.0, 2.0], [12.0, -2.0], [12.0, 2.0]]
    assert np.allclose(np.hypot(*(pts[:2] - [0, 0]).T), 2 * math.sqrt(2))


def test_angles_match_eq_13():
    c, d, rho = np.array([1.0, 2.0]), np.array([4.0, 6.0]), 0.5
    cm, cp, dm, dp = interest_points(np.array([[*c, *d]]), rho)

    def angle(u, v):  # signed angle from u to v
        return math.atan2(u[0] * v[1] - u[1] * v[0], u @ v)

    assert angle(c - d, cm - c) == pytest.approx(math.pi / 4)
    assert angle(c - d, cp - c) == pytest.approx(-math.pi / 4)
    assert angle(d - c, dm - d) == pytest.approx(-math.pi / 4)
    assert angle(d - c, dp - d) == pytest.approx(math.pi / 4)
    for p, end in ((cm, c), (cp, c), (dm, d), (dp, d)):
        assert np.hypot(*(p - end)) == pytest.approx(rho * math.sqrt(2))


def test_rotated_square_gives_mitre_corners():
    # a 20 x 20 square turned 30 degrees: its rho offset with square corners has its corners
    # among the interest points
    r = Rectangle((5.0, -3.0), 20.0, 20.0, math.radians(30))
    pts = interest_points(r.sides(), 4.0)
    grown = Rectangle(r.center, 28.0, 28.0, r.angle).corners()
    for corner in grown:
        assert np.min(np.hypot(*(pts - corner).T)) < 1e-9


def test_zero_length_side_gives_no_points():
    assert interest_points(np.array([[3.0, 3.0, 3.0, 3.0]]), 1.0).shape == (0, 2)


@given(
    st.floats(0.1, 50.0),
    st.floats(0.1, 5.0),
    st.floats(0.0, 2 * math.pi),
    st.floats(0.01, 100.0),
    st.integers(0, 3),
)
def test_theorem_3(length, rho, theta, reach, which):
    """Theorem 3: from each interest point, every direction in its 3pi/2 range keeps rho."""
    c, d = np.array([0.0, 0.0]), np.array([length, 0.0])
    point = interest_points(np.array([[*c, *d]]), rho)[which]
    # admissible angle ranges of eq. (14), measured from CD; C-, C+, D-, D+
    lo, hi = [(math.pi / 2, 2 * math.pi), (0.0, 3 * math.pi / 2), (-math.pi, math.pi / 2), (-math.pi / 2, math.pi)][
        which
    ]
    angle = lo + (hi - lo) * theta / (2 * math.pi)
    m = point + reach * np.array([math.cos(angle), math.sin(angle)])
    dist = segment_distance(*c, *d, *point, *m)
    assert dist >= rho * (1 - 1e-9)
