"""The extractor's steps one by one, each against a slow, independent reference: the wedges
of step 1 against every run of every row, the polygon of step 3 against the bins' region
drawn with shapely, the rectangles' ranges against sampled directions."""

from __future__ import annotations

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.perception.camera import Camera
from uavplan.perception.extract import (
    _fill_wedges,
    azimuth_range,
    fixed_sector_ranges,
    inside_polygon,
    pixel_geometry,
)

CAMERA = Camera(width=64, height=48)


def reference_wedges(mask, azimuth, wedge_per_m, altitude, turn, width, n):
    """Per bin, the most over all runs of all rows of the least wedge reach overlapping it
    (bins the run covers wholly), with no pruning: plain loops over the half-pixel spokes."""
    out = np.zeros(n)
    for v, row in enumerate(mask):
        edges = np.diff(np.concatenate([[0], row.astype(int), [0]]))  # runs from where ground starts and stops
        for u, stop in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
            j0, j1 = 2 * u, 2 * stop  # the run's spokes: half pixels from u's left edge to its last pixel's right
            first = math.ceil((azimuth[v, j1] + turn) / width)
            last = math.floor((azimuth[v, j0] + turn) / width) - 1
            for q in range(first, last + 1):
                lo_q, hi_q = q * width, (q + 1) * width
                reach = min(
                    altitude * wedge_per_m[v, k]
                    for k in range(j0, j1)
                    if azimuth[v, k + 1] + turn < hi_q and azimuth[v, k] + turn >= lo_q
                )
                out[q % n] = max(out[q % n], reach)
    return out


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 2 * math.pi), st.floats(0.05, 0.6))
def test_wedges_never_exceed_the_unpruned_reference_and_lose_little(seed, turn, ground_share):
    rng = np.random.default_rng(seed)
    mask = rng.random((CAMERA.height, CAMERA.width)) < ground_share
    mask |= np.roll(mask, 1, axis=1)  # runs, not single pixels
    mask[: int(CAMERA.horizon_row()) + 2] = False
    azimuth, wedge = pixel_geometry(CAMERA)
    width = math.radians(0.5 * math.degrees(math.atan(1 / CAMERA.focal)))
    n = int(round(2 * math.pi / width))
    fast = np.zeros(n)
    _fill_wedges(fast, mask, azimuth, wedge, 15.0, turn, width, azimuth_range(CAMERA))
    slow = reference_wedges(mask, azimuth, wedge, 15.0, turn, width, n)
    assert np.all(fast <= slow + 1e-9)  # the first run over a bin: never more than the best one
    assert np.all((fast > 0) == (slow > 0))  # every bin some run covers is filled
    assert fast.sum() >= 0.97 * slow.sum()  # a higher row sees farther: the first is nearly the best


def bins_region(ranges, width):
    """The union of the bins' sectors, each arc drawn with its vertices outside it (so the
    drawn region holds the true one and a polygon inside the truth is inside it)."""
    parts = []
    for k, r in enumerate(ranges):
        if r <= 0:
            continue
        a = np.linspace(k * width, (k + 1) * width, 5)
        rr = r / math.cos(width / 8)
        parts.append(shapely.Polygon([(0, 0), *zip(rr * np.cos(a), rr * np.sin(a))]))
    return shapely.union_all(parts)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(64, 320))
def test_the_polygon_stays_inside_the_bins_and_within_its_budget(seed, budget):
    rng = np.random.default_rng(seed)
    n = 720
    width = 2 * math.pi / n
    # walls: piecewise smooth ranges with steps, some directions open to a 150 m horizon
    steps = np.sort(rng.choice(n, size=rng.integers(1, 12), replace=False))
    ranges = np.full(n, 150.0)
    for a, b in zip(steps, np.append(steps[1:], steps[0] + n)):
        near = rng.uniform(5, 150)
        idx = np.arange(a, b) % n
        ranges[idx] = np.minimum(150.0, near / np.maximum(0.2, np.abs(np.cos((idx - a) * width))))
    polygon, angles, radii = inside_polygon((0.0, 0.0), ranges, width, budget)
    region = bins_region(ranges, width)
    assert polygon.difference(region).area <= 1e-6 * region.area
    assert len(angles) <= max(budget, 3) or len(angles) <= 2 * len(steps) + 24  # only edges that fit
    assert polygon.area >= 0.9 * region.area  # a budget of 64 follows a dozen walls closely


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_fixed_sector_ranges_are_the_polygons_nearest_approach(seed):
    rng = np.random.default_rng(seed)
    count = int(rng.integers(5, 60))
    angles = np.sort(rng.uniform(0, 2 * math.pi, count))
    gaps = np.diff(np.append(angles, angles[0] + 2 * math.pi))
    if gaps.max() >= math.radians(60):
        angles = np.linspace(0, 2 * math.pi, count, endpoint=False) + rng.uniform(0, 0.1)
    radii = rng.uniform(5, 150, count)
    sector_deg = 6.0
    got = fixed_sector_ranges(angles, radii, sector_deg)
    pts = np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])
    ring = shapely.LinearRing(pts)
    for s in range(60):
        theta = np.radians(np.linspace(s * sector_deg, (s + 1) * sector_deg, 61))
        rays = shapely.linestrings(
            np.stack([np.zeros((61, 2)), 1e3 * np.column_stack([np.cos(theta), np.sin(theta)])], 1)
        )
        hits = shapely.intersection(rays, ring)
        sampled = min(float(np.min(np.hypot(*shapely.get_coordinates(h).T))) for h in hits if not h.is_empty)
        inside = (np.degrees(angles) % 360 >= s * sector_deg) & (np.degrees(angles) % 360 <= (s + 1) * sector_deg)
        sampled = min([sampled, *radii[inside]])  # a vertex between two sampled rays
        assert got[s] <= sampled + 1e-6  # never beyond the polygon within its sector
        assert got[s] >= sampled - 0.02 * sampled  # and not much nearer than sampling finds
