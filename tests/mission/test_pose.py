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


def _chain(seed0: int, steps: int, dt: float, tau: float = 60.0):
    from uavplan.mission.pose import gauss_markov_error

    e, out = None, []
    for k in range(steps):
        e = gauss_markov_error(e, dt, seed0 * 100_000 + k, (0.5, 1.0), (tau, tau))
        out.append(e)
    return np.array(out)


def test_the_gauss_markov_error_keeps_the_stated_spread_and_the_bound():
    chain = np.vstack([_chain(s, 400, 20.0) for s in range(8)])
    assert np.hypot(chain[:, 0], chain[:, 1]).max() <= BOUND_SIGMAS * 0.5
    assert np.abs(chain[:, 2]).max() <= BOUND_SIGMAS * math.radians(1.0)
    assert chain[:, 0].std() == pytest.approx(0.5, rel=0.1) and chain[:, 1].std() == pytest.approx(0.5, rel=0.1)
    assert chain[:, 2].std() == pytest.approx(math.radians(1.0), rel=0.1)


@pytest.mark.parametrize("dt", [15.0, 60.0, 180.0])
def test_the_gauss_markov_error_decorrelates_as_exp_of_minus_elapsed_over_tau(dt):
    """Across many independent pairs, corr(e(t), e(t + dt)) = exp(-dt / tau), the definition of a
    first-order Gauss-Markov process (tau 60 s)."""
    from uavplan.mission.pose import gauss_markov_error, pose_error

    first = np.array([pose_error(s, 0.5, 1.0) for s in range(4000)])
    second = np.array(
        [gauss_markov_error(tuple(e), dt, 10**6 + s, (0.5, 1.0), (60.0, 60.0)) for s, e in enumerate(first)]
    )
    for axis in range(3):
        r = np.corrcoef(first[:, axis], second[:, axis])[0, 1]
        assert r == pytest.approx(math.exp(-dt / 60.0), abs=0.05), (axis, r)


def test_no_time_no_change_and_no_previous_is_the_stationary_draw():
    from uavplan.mission.pose import gauss_markov_error, pose_error

    assert gauss_markov_error((0.3, -0.1, 0.002), 0.0, 5, (0.5, 1.0), (60.0, 60.0)) == (0.3, -0.1, 0.002)
    assert gauss_markov_error(None, 40.0, 5, (0.5, 1.0), (60.0, 60.0)) == pose_error(5, 0.5, 1.0)


def test_a_recorded_photo_opencv_cannot_read_is_named():
    import base64

    from uavplan.mission.stages import photos_from_records

    good = {"png_base64": base64.b64encode(b"not a png").decode(), "position": [0.0, 0.0, 15.0], "yaw": 0.0}
    with pytest.raises(ValueError, match="photo 1 of the record is not an image OpenCV can read"):
        photos_from_records([good])
