"""The no-path proof from one view alone (``mission.no_path.prove_no_path_in_view``), judged on
the true walls by GEOS (a box less the walls grown by rho: is the target in the UAV's piece?).

The view is made here, not by the camera: the true walls' outline, moved by one rigid motion
(a turn about the UAV and a shift, each up to its 3-sigma bound, at the bound in most draws)
and each point off by up to its own error, in a random direction. That is everything the
proof assumes of a view, and nothing more favourable.
"""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

from uavplan.mission.no_path import prove_no_path, prove_no_path_in_view, prove_no_path_with_view

RHO = 10.0
SHIFT = 1.5  # 3 sigma of GNSS (m)
TURN = math.radians(3.0)  # 3 sigma of the heading


def ring(gap: float, side: int) -> shapely.Geometry:
    """Four walls 2 m thick round (0, 0), 80 m across, one of them parted by ``gap`` (m)."""
    walls = shapely.box(-41, -41, 41, 41).difference(shapely.box(-39, -39, 39, 39))
    cut = shapely.box(-gap / 2, 30, gap / 2, 50)  # across the north wall
    turned = shapely.affinity.rotate(cut, 90 * side, origin=(0, 0))
    return walls.difference(turned)


def outline_points(walls: shapely.Geometry) -> np.ndarray:
    """Points of ``walls``' outline every 0.5 m (m)."""
    outline = walls.boundary
    return np.vstack(
        [
            shapely.get_coordinates(shapely.line_interpolate_point(line, np.arange(0, line.length, 0.5)))
            for line in getattr(outline, "geoms", [outline])
        ]
    )


def view_of(walls: shapely.Geometry, uav, own: float, shift, turn: float, rng, within_m: float = 1e9) -> np.ndarray:
    """Evidence (x, y, u) of ``walls``' outline (the part within ``within_m`` of the UAV) every
    0.5 m in a frame turned by ``turn`` about the UAV and shifted by ``shift``, each point off by
    up to ``own`` (m); u = own + the shift's bound + the turn's bound's arc at the point's range,
    as the camera's evidence holds them."""
    pts = outline_points(walls)
    pts = pts[np.hypot(pts[:, 0] - uav[0], pts[:, 1] - uav[1]) <= within_m]
    c, s = math.cos(turn), math.sin(turn)
    rel = pts - uav
    moved = np.asarray(uav) + np.column_stack([c * rel[:, 0] - s * rel[:, 1], s * rel[:, 0] + c * rel[:, 1]]) + shift
    angle = rng.uniform(0, 2 * math.pi, len(pts))
    off = own * rng.uniform(0.9, 1.0, len(pts))
    moved += np.column_stack([off * np.cos(angle), off * np.sin(angle)])
    fix = np.asarray(uav) + shift
    arc = TURN * np.hypot(moved[:, 0] - fix[0], moved[:, 1] - fix[1])
    return np.column_stack([moved, own + SHIFT + arc])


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
    disks of rho - 0.3 m close it; with the pose's share on every point (the known map's radii:
    3 sigma of GNSS and the heading's arc, 2.4-2.9 m here) they leave a way of 3 m or more. The
    UAV is inside, the target far."""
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


def map_of(walls: shapely.Geometry, u: float, rng, spread: float = 1.0) -> np.ndarray:
    """The known map's evidence of ``walls``: outline points every 0.5 m, each moved up to
    ``spread`` x ``u`` in a random direction, radius ``u`` (m): sound in the true frame."""
    pts = outline_points(walls)
    angle = rng.uniform(0, 2 * math.pi, len(pts))
    off = spread * u * rng.uniform(0.0, 1.0, len(pts))
    return np.column_stack([pts + np.column_stack([off * np.cos(angle), off * np.sin(angle)]), np.full(len(pts), u)])


@given(
    st.floats(14.0, 24.0),
    st.integers(0, 3),
    st.floats(-40.0, 40.0),
    st.floats(0.0, 2 * math.pi),
    st.sampled_from([-1.0, 1.0, 0.4]),
    st.floats(0.05, 1.0),
    st.floats(1.0, 9.0),
    st.floats(15.0, 45.0),
    st.sampled_from([None, (-72.0, 0.0), (0.0, -72.0), (24.0, 60.0)]),
    st.integers(0, 10_000),
)
def test_the_map_and_a_view_prove_no_path_only_where_the_true_walls_leave_none(
    gap, side, along, towards, sign, own, u_map, reach, moved_to, seed
):
    """The map's walls anywhere within their radius (1-9 m), the view's moved by a shift and a
    turn at their bounds and each point by its own error, seen only within ``reach`` of a UAV
    outside the gate's wall, which still stands there or has flown on (its fix now off by up to
    3 sigma of its own): when the proof says no rho-safe way joins the UAV to the target inside,
    the true walls leave none."""
    rng = np.random.default_rng(seed)
    walls = shapely.affinity.rotate(ring(gap, 0), 90 * side, origin=(0, 0))
    uav = tuple(shapely.affinity.rotate(shapely.Point(along, 41.0 + RHO + 3.0), 90 * side, origin=(0, 0)).coords[0])
    target = (0.0, 0.0)
    shift = SHIFT * np.array([math.cos(towards), math.sin(towards)])
    view = view_of(walls, uav, own, shift, sign * TURN, rng, within_m=reach)
    if len(view) == 0:
        return
    known = np.vstack([map_of(walls, u_map, rng), view])
    fix = (uav[0] + shift[0], uav[1] + shift[1])
    now, fix_now = uav, fix
    if moved_to is not None:  # outside the ring, off by a shift of its own
        now = tuple(shapely.affinity.rotate(shapely.Point(moved_to), 90 * side, origin=(0, 0)).coords[0])
        off = SHIFT * np.array([math.cos(2 * towards), math.sin(2 * towards)])
        fix_now = (now[0] + off[0], now[1] + off[1])
    proof = prove_no_path_with_view(known, view, fix, fix_now, target, RHO, SHIFT, TURN)
    if proof.separated:
        assert not way_exists(walls, now, target), (gap, along, moved_to, proof.reason)


def test_the_map_and_a_view_prove_a_gate_closed_that_neither_proves_alone():
    """A 19.2 m gate (2 rho - 0.8 m) seen from 13 m outside with 0.15 m of own error, the view's
    shift and turn at their bounds, the map's walls exact with radius 2.5 m: the map's disks
    leave the gate open, the view sees only the wall beside the gate (no enclosure), and the two
    together close it, also once the UAV has flown on round the ring. A 20.3 m gate (open) is
    not closed."""
    uav, target, shift = (0.0, 41.0 + 13.0), (0.0, 0.0), SHIFT * np.array([0.6, -0.8])
    fix = (uav[0] + shift[0], uav[1] + shift[1])
    for gap, closed in ((19.2, True), (20.3, False)):
        rng = np.random.default_rng(3)
        walls = ring(gap, 0)
        view = view_of(walls, uav, 0.15, shift, TURN, rng, within_m=35.0)
        known = np.vstack([map_of(walls, 2.5, rng, spread=0.0), view])
        assert way_exists(walls, uav, target) is not closed
        assert not prove_no_path(known, fix, target, RHO).separated
        assert not prove_no_path_in_view(view, fix, target, RHO, SHIFT, TURN).separated
        both = prove_no_path_with_view(known, view, fix, fix, target, RHO, SHIFT, TURN)
        assert both.separated is closed, (gap, both.reason)
        later = prove_no_path_with_view(known, view, fix, (-72.0 + SHIFT, 0.0), target, RHO, SHIFT, TURN)
        assert later.separated is closed, (gap, later.reason)  # the UAV flown on, its fix off by 3 sigma


@pytest.mark.parametrize(
    ("shift_m", "gap", "own", "u_map", "nearer"),
    [(SHIFT, 20.5, 0.1, 1.0, 1.9), (0.05, 20.3, 0.01, 0.05, 0.6)],
    ids=["shift", "turn"],
)
def test_a_view_placed_wrongly_against_the_map_does_not_close_an_open_gate(shift_m, gap, own, u_map, nearer):
    """The worst case for placing the view against the map: an open gate whose west end only
    the view sees, shifted east by its bound and turned 3 sigma so that end comes ``nearer`` the
    east end, which only the map holds (exact). Where the view's walls are put by the motion's
    centre, the disks close the gate; the map's disks shrunk by the motion's reach (the shift's,
    or, with GNSS almost exact, the turn's arc) keep it open."""
    uav, target, shift = (-25.0, 41.0 + 12.0), (0.0, 0.0), np.array([shift_m, 0.0])
    walls = ring(gap, 0)
    rng = np.random.default_rng(4)
    view = view_of(walls, uav, own, shift, TURN, rng, within_m=25.0)
    view[:, 2] += shift_m - SHIFT  # the radii hold this pose's GNSS bound
    ends = view[(view[:, 1] > 38.0) & (view[:, 0] > -12.0)]
    assert len(ends) and ends[:, 0].max() > -gap / 2 + nearer  # the west end seen that much east of itself
    known = np.vstack([map_of(walls, u_map, rng, spread=0.0), view])
    fix = (uav[0] + shift[0], uav[1] + shift[1])
    assert way_exists(walls, uav, target)
    placed = shapely.union_all(shapely.buffer(shapely.points(view[:, :2]), RHO - own))
    mapped = shapely.union_all(shapely.buffer(shapely.points(known[:, :2]), RHO - u_map))
    assert placed.distance(mapped) == 0.0  # taken where they are seen, the disks would close it
    assert not prove_no_path_with_view(known, view, fix, fix, target, RHO, shift_m, TURN).separated


def test_the_map_and_a_view_do_not_take_a_target_just_beyond_rho_for_one_the_view_brought_closer():
    """As for the view alone: a target 0.5 m beyond rho off the ring's east wall (open 22 m gate),
    the view shifted 3 sigma towards it and turned so the wall comes nearer. Placed by the motion's
    centre the view's disks cover the target; only the target's disk of the cell's reach keeps
    the proof from saying it is too close to a wall to reach."""
    rng = np.random.default_rng(2)
    walls, uav, target = ring(22.0, 0), (5.0, -12.0), (41.0 + RHO + 0.5, -12.0)
    shift = np.array([SHIFT, 0.0])
    view = view_of(walls, uav, 0.3, shift, TURN, rng)
    known = np.vstack([map_of(walls, 2.5, rng, spread=0.0), view])
    fix = (uav[0] + shift[0], uav[1] + shift[1])
    assert way_exists(walls, uav, target)
    near = view[np.hypot(view[:, 0] - fix[0], view[:, 1] - fix[1]) <= 4 * RHO]
    seen = shapely.union_all(shapely.buffer(shapely.points(near[:, :2]), RHO - 0.3))
    assert seen.covers(shapely.Point(target))  # where it is seen, the wall is within rho - u of it
    assert not prove_no_path_with_view(known, view, fix, fix, target, RHO, SHIFT, TURN).separated
