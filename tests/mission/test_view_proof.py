"""The no-path proof from one view alone (``mission.no_path.prove_no_path_in_view``), judged on
the true walls by GEOS (a box less the walls grown by rho: is the target in the UAV's piece?).

The view is made here, not by the camera: the true walls' outline, moved by one rigid motion
(a turn about the UAV and a shift, each up to its 3-sigma bound, at the bound in most draws)
and each point off by up to its own error, in a random direction. That is everything the
proof assumes of a view, and nothing more favourable.
"""

import math

import numpy as np
import shapely
from hypothesis import given
from hypothesis import strategies as st

from uavplan.mission.no_path import prove_no_path, prove_no_path_in_view

RHO = 10.0
SHIFT = 1.5  # 3 sigma of GNSS (m)
TURN = math.radians(3.0)  # 3 sigma of the heading


def ring(gap: float, side: int) -> shapely.Geometry:
    """Four walls 2 m thick round (0, 0), 80 m across, one of them parted by ``gap`` (m)."""
    walls = shapely.box(-41, -41, 41, 41).difference(shapely.box(-39, -39, 39, 39))
    cut = shapely.box(-gap / 2, 30, gap / 2, 50)  # across the north wall
    turned = shapely.affinity.rotate(cut, 90 * side, origin=(0, 0))
    return walls.difference(turned)


def view_of(walls: shapely.Geometry, uav, own: float, shift, turn: float, rng) -> np.ndarray:
    """Evidence (x, y, u) of ``walls``' outline every 0.5 m in a frame turned by ``turn`` about the
    UAV and shifted by ``shift``, each point off by up to ``own`` (m); u = own + |shift bound|."""
    outline = walls.boundary
    pts = np.vstack(
        [
            shapely.get_coordinates(shapely.line_interpolate_point(line, np.arange(0, line.length, 0.5)))
            for line in getattr(outline, "geoms", [outline])
        ]
    )
    c, s = math.cos(turn), math.sin(turn)
    rel = pts - uav
    moved = np.asarray(uav) + np.column_stack([c * rel[:, 0] - s * rel[:, 1], s * rel[:, 0] + c * rel[:, 1]]) + shift
    angle = rng.uniform(0, 2 * math.pi, len(pts))
    off = own * rng.uniform(0.9, 1.0, len(pts))
    moved += np.column_stack([off * np.cos(angle), off * np.sin(angle)])
    return np.column_stack([moved, np.full(len(pts), own + SHIFT)])


def way_exists(walls: shapely.Geometry, start, goal) -> bool:
    free = shapely.box(-200, -200, 200, 200).difference(walls.buffer(RHO, quad_segs=32))
    pieces = getattr(free, "geoms", [free])
    here = [p for p in pieces if p.covers(shapely.Point(start))]
    return bool(here) and here[0].covers(shapely.Point(goal))


@given(
    st.floats(14.0, 24.0),
    st.integers(0, 3),
    st.sampled_from(["far", "near_wall", "inside"]),
    st.floats(0.0, 2 * math.pi),
    st.sampled_from([-1.0, 1.0, 0.3]),
    st.floats(0.05, 1.0),
    st.integers(0, 10_000),
)
def test_a_view_alone_proves_no_path_only_where_the_true_walls_leave_none(gap, side, where, towards, sign, own, seed):
    """Whatever the view's shift and turn (within their bounds) and each point's own error: when
    the proof says no rho-safe way joins the UAV to the target, the true walls leave none."""
    rng = np.random.default_rng(seed)
    walls = ring(gap, side)
    uav = (5.0, -12.0)  # inside the ring, the true position
    if where == "far":
        target = (150.0 * math.cos(towards), 150.0 * math.sin(towards))
    elif where == "inside":
        target = (-20.0 * math.cos(towards), 20.0 * math.sin(towards))
    else:  # just outside a wall, from rho to rho + 3 m off it: within the target's uncertainty
        target = (0.0, -(41.0 + RHO + rng.uniform(0.0, 3.0)))
    shift = SHIFT * np.array([math.cos(towards + 1.0), math.sin(towards + 1.0)])
    evidence = view_of(walls, uav, own, shift, sign * TURN, rng)
    fix = (uav[0] + shift[0], uav[1] + shift[1])  # the UAV stands exactly at the view's origin
    proof = prove_no_path_in_view(evidence, fix, target, RHO, SHIFT, TURN)
    if proof.separated:
        assert not way_exists(walls, uav, target), (gap, where, proof.reason)


def test_one_view_proves_a_gate_closed_that_the_walls_whole_uncertainty_leaves_open():
    """An 18 m gate (2 rho - 2 m) seen in one view with 0.3 m of own error: in the view's frame the
    disks of rho - 0.3 m close it; with 3 sigma of GNSS on every point (the known map's radii,
    1.8 m) the disks of rho - 1.8 m leave a way of about 1.6 m. The UAV is inside, the target far."""
    rng = np.random.default_rng(5)
    walls, uav = ring(18.0, 0), (5.0, -12.0)
    shift = np.array([1.0, -1.1])
    evidence = view_of(walls, uav, 0.3, shift, TURN, rng)
    fix = (uav[0] + shift[0], uav[1] + shift[1])
    assert not way_exists(walls, uav, (0.0, 150.0))  # the label: closed
    assert not prove_no_path(evidence, fix, (0.0, 150.0), RHO).separated
    alone = prove_no_path_in_view(evidence, fix, (0.0, 150.0), RHO, SHIFT, TURN)
    assert alone.separated and "in the frame of the last view alone" in alone.reason
    assert not prove_no_path_in_view(
        view_of(ring(21.0, 0), uav, 0.3, shift, TURN, rng), fix, (0.0, 150.0), RHO, SHIFT, TURN
    ).separated


def test_a_target_just_beyond_rho_of_a_wall_is_not_taken_for_one_the_view_brought_closer():
    """The worst case for the target's own uncertainty: a target 0.5 m beyond rho off the ring's
    east wall, an open 22 m gate, and a view shifted 3 sigma towards the target and turned 3 sigma
    so that the wall comes nearer still (about 4 m in all). In the view's frame the target lies
    within rho - u of the wall seen; only the target's disk (the shift plus the turn's chord at
    its distance) keeps the proof from saying it is too close to a wall to reach."""
    rng = np.random.default_rng(2)
    walls, uav, target = ring(22.0, 0), (5.0, -12.0), (41.0 + RHO + 0.5, 35.0)
    shift = np.array([SHIFT, 0.0])
    evidence = view_of(walls, uav, 0.3, shift, -TURN, rng)
    fix = (uav[0] + shift[0], uav[1] + shift[1])
    assert way_exists(walls, uav, target)
    seen = shapely.union_all(shapely.buffer(shapely.points(evidence[:, :2]), RHO - 0.3))
    assert seen.covers(shapely.Point(target))  # the view alone puts it within rho - u
    assert not prove_no_path_in_view(evidence, fix, target, RHO, SHIFT, TURN).separated


def test_an_open_gate_is_never_proven_closed_however_large_each_points_own_error():
    """A 21 m gate (open: 2 rho = 20 m) seen with 1 m of own error on every point, in the worst
    directions among many draws: the radii keep exactly their own error, so the disks, drawn
    rho - 1 m round points up to 1 m into the gate, reach at most rho from the true faces and
    never close it."""
    walls, uav, shift = ring(21.0, 0), (5.0, -12.0), np.array([0.9, 1.2])
    fix = (uav[0] + shift[0], uav[1] + shift[1])
    assert way_exists(walls, uav, (0.0, 150.0))
    for seed in range(6):
        evidence = view_of(walls, uav, 1.0, shift, TURN, np.random.default_rng(seed))
        assert not prove_no_path_in_view(evidence, fix, (0.0, 150.0), RHO, SHIFT, TURN).separated, seed
