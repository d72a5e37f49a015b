"""fast_atan2 within its stated error everywhere (the visibility bound's margins rest on it)."""

import math

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st

from uavplan.planning.geometry.angles import FAST_ATAN2_ERROR, fast_atan2


def angle_error(a: float, b: float) -> float:
    d = abs(a - b) % (2 * math.pi)
    return min(d, 2 * math.pi - d)  # -pi and pi are one direction


def test_error_over_four_million_directions_and_scales():
    ang = np.linspace(-math.pi, math.pi, 4_000_001)
    worst = 0.0
    for scale in (1e-300, 1e-3, 1.0, 7e4, 1e300):
        x, y = scale * np.cos(ang), scale * np.sin(ang)
        ours = np.array([fast_atan2(float(b), float(a)) for a, b in zip(x[::97], y[::97])])
        worst = max(worst, max(angle_error(o, t) for o, t in zip(ours, np.arctan2(y[::97], x[::97]))))
    # the polynomial itself on the reduced argument, densely (the loop above samples every 97th)
    t = np.linspace(0.0, 1.0, 4_000_001)
    ours = np.array([fast_atan2(float(v), 1.0) for v in t[::7]])
    worst = max(worst, np.abs(ours - np.arctan(t[::7])).max())
    assert worst < FAST_ATAN2_ERROR / 3, worst


@given(st.floats(-1e12, 1e12), st.floats(-1e12, 1e12))
def test_any_vector(y, x):
    assume(x != 0.0 or y != 0.0)  # the zero vector has no direction (libm's sign-of-zero answers aside)
    assert angle_error(fast_atan2(y, x), math.atan2(y, x)) < FAST_ATAN2_ERROR
    assert -math.pi <= fast_atan2(y, x) <= math.pi


def test_axes_and_origin():
    assert fast_atan2(0.0, 0.0) == 0.0
    assert fast_atan2(0.0, 2.0) == 0.0
    assert math.isclose(fast_atan2(3.0, 0.0), math.pi / 2, abs_tol=1e-15)
    assert math.isclose(fast_atan2(-3.0, 0.0), -math.pi / 2, abs_tol=1e-15)
    assert math.isclose(abs(fast_atan2(0.0, -1.0)), math.pi, abs_tol=1e-15)
