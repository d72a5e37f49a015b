"""Bug1's obstacles (``walls_seen``): the union of the wall points' disks, to within the disk
polygons' own error, checked against plain distances (numpy) and shapely's point tests."""

from __future__ import annotations

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.mission.strategies.bug1 import WALL_QUAD_SEGS, walls_seen


def wall_bands(seed: int, walls: int, width_m: float) -> np.ndarray:
    """Evidence as a mission makes it: points every 0.5 m along straight walls, spread across
    a band ``width_m`` wide (each capture places a wall a little differently), u = 2 m."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(walls):
        a = rng.uniform(0.0, 300.0, 2)
        angle = rng.uniform(0.0, 2 * math.pi)
        along = np.array([math.cos(angle), math.sin(angle)])
        across = np.array([-along[1], along[0]])
        s = np.arange(0.0, rng.uniform(5.0, 90.0), 0.5)
        for w in np.linspace(-width_m / 2, width_m / 2, 3):
            pts = a + s[:, None] * along + w * across + rng.normal(0.0, 0.2, (len(s), 2))
            rows.append(np.column_stack([pts, np.full(len(s), 2.0)]))
    return np.vstack(rows)


def scattered(seed: int, count: int) -> np.ndarray:
    """Evidence seen in bits: ``count`` points anywhere in a 60 m square (hulls of points far
    apart are where growing a hull could add most)."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0.0, 60.0, (count, 2)), np.full(count, 2.0)])


def nearest_distance(points: np.ndarray, to: np.ndarray) -> np.ndarray:
    """Per row of ``points``, the distance (m) to the nearest row of ``to``."""
    d = np.hypot(points[:, None, 0] - to[None, :, 0], points[:, None, 1] - to[None, :, 1])
    return d.min(axis=1)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    walls=st.integers(1, 8),
    width_m=st.floats(0.0, 4.0),
    keep_m=st.floats(3.0, 25.0),
    bits=st.booleans(),
)
def test_the_walls_are_the_union_of_the_points_disks_to_within_the_polygons_error(seed, walls, width_m, keep_m, bits):
    ev = scattered(seed, 40 * walls) if bits else wall_bands(seed, walls, width_m)
    pieces = walls_seen(ev, keep_m)
    union = shapely.union_all(pieces)
    chord = keep_m * (1.0 - math.cos(math.pi / (4 * WALL_QUAD_SEGS)))  # a disk polygon's own error
    # every point's disk as a polygon of WALL_QUAD_SEGS a quarter holds it is inside (its rim sampled)
    inner = keep_m - chord - 1e-6
    angles = np.linspace(0.0, 2 * math.pi, 24, endpoint=False)
    rim = (ev[::7, None, :2] + inner * np.stack([np.cos(angles), np.sin(angles)], axis=1)[None]).reshape(-1, 2)
    assert shapely.contains_xy(union.buffer(1e-9), rim[:, 0], rim[:, 1]).all()
    # and nothing reaches farther than the disks and one polygon error (the outline read every 0.5 m)
    outline = shapely.get_coordinates(shapely.segmentize(union.boundary, 0.5))[::2]
    assert nearest_distance(outline, ev[:, :2]).max() <= keep_m + chord + 1e-6
    # two points whose disks overlap well lie on one piece
    a, b = ev[0, :2], ev[-1, :2]
    if math.dist(a, b) < 2 * inner:
        holding = [k for k, p in enumerate(pieces) if p.buffer(1e-9).contains(shapely.Point(a))]
        assert holding and pieces[holding[0]].buffer(1e-9).contains(shapely.Point(b))


def test_walls_far_apart_are_separate_pieces_and_no_evidence_is_no_wall():
    far = np.array([[0.0, 0.0, 1.0], [0.5, 0.0, 1.0], [100.0, 0.0, 1.0]])
    assert len(walls_seen(far, 10.0)) == 2
    assert walls_seen(np.zeros((0, 3)), 10.0) == []
