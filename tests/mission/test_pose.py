"""The pose estimate's error: seeded, bounded at 3 sigma, of the stated spread; and the
mission gives the extractor and the planner the estimate, not the truth."""

import math

import numpy as np
import pytest

from uavplan.mission.pose import BOUND_SIGMAS, pose_error


def test_errors_are_seeded_bounded_and_of_the_stated_spread():
    draws = np.array([pose_error(seed, 0.5, 1.0) for seed in range(3000)])
    assert pose_error(11, 0.5, 1.0) == pose_error(11, 0.5, 1.0)
    assert np.hypot(draws[:, 0], draws[:, 1]).max() <= BOUND_SIGMAS * 0.5
    assert np.abs(draws[:, 2]).max() <= BOUND_SIGMAS * math.radians(1.0)
    # truncation at 3 sigma barely narrows a normal: the spread is the stated one within 5 %
    assert draws[:, 0].std() == pytest.approx(0.5, rel=0.05) and draws[:, 1].std() == pytest.approx(0.5, rel=0.05)
    assert draws[:, 2].std() == pytest.approx(math.radians(1.0), rel=0.05)
    assert abs(draws[:, 0].mean()) < 0.03 and abs(draws[:, 1].mean()) < 0.03
    assert pose_error(3, 0.0, 0.0) == (0.0, 0.0, 0.0)
