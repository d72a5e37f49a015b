"""Faster ways to the same answer: the optimistic raster and the flight's noise recursion,
each against the plain loop it replaced (written here, sharing nothing with the code)."""

import math

import cv2
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.mission import flight
from uavplan.mission.strategies import free_space


def plain_raster(ev: np.ndarray, lo: np.ndarray, cell: float, shape, rho: float, keep_m):
    """Every evidence point's disk drawn one by one (radius rounded down to whole cells)."""
    blocked = np.zeros(shape, np.uint8)
    for x, y, u in ev[ev[:, 2] < rho]:
        r = int(((rho - u) if keep_m is None else keep_m) / cell - 0.5)
        cv2.circle(blocked, (int((x - lo[0]) / cell), int((y - lo[1]) / cell)), max(r, 0), 1, -1)
    return blocked.astype(bool)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000), count=st.integers(1, 600), keep=st.one_of(st.none(), st.floats(2.0, 25.0)))
def test_the_optimistic_raster_is_every_disk_drawn(seed, count, keep):
    rng = np.random.default_rng(seed)
    ev = np.column_stack([rng.uniform(-150, 150, (count, 2)), rng.uniform(0.0, 12.0, count)])
    ev[: count // 2, :2] = np.round(ev[: count // 2, :2] * 2) / 2  # many points in one cell
    blocked, x0, y0, cell = free_space._raster(ev, [], [(0.0, 0.0), (40.0, 30.0)], 10.0, keep)
    expected = plain_raster(ev, np.array([x0, y0]), cell, blocked.shape, 10.0, keep)
    assert np.array_equal(blocked, expected)


def test_the_flight_noise_is_the_ornstein_uhlenbeck_recursion_draw_for_draw():
    for n, sigma, tau, dt in ((1, 0.5, 5.0, 0.05), (2, 0.5, 5.0, 0.05), (4000, 1.3, 2.0, 0.02)):
        got = flight._ou(np.random.default_rng(7), n, sigma, tau, dt)
        noise = np.random.default_rng(7).standard_normal((n, 2))
        decay = math.exp(-dt / tau)
        want = np.zeros((n, 2))
        want[0] = sigma * noise[0]
        for k in range(1, n):
            want[k] = decay * want[k - 1] + sigma * math.sqrt(1 - decay * decay) * noise[k]
        assert np.array_equal(got, want)
    assert not flight._ou(np.random.default_rng(7), 10, 0.0, 5.0, 0.05).any()
