"""The no-path proof never claims a way closed that the true walls leave open, at the edge of
what the evidence's uncertainty allows; and Bug1 leaves from the closest point of its lap.

Oracle: GEOS on the true walls (``mapping.scenes.labels.joined``: grow them by rho, ask whether
start and target share a piece), which shares nothing with the proof's disks."""

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.mapping.scenes.labels import joined
from uavplan.mission.no_path import prove_no_path
from uavplan.mission.strategies.bug1 import Bug1State, Walk, after_walk, hit_state

RHO = 10.0


def _courtyard(gate: float):
    """The true walls: a 120 m courtyard (walls 8 m thick) with a gate of ``gate`` m in its west
    wall; the target inside, the UAV outside to the west. Returns the walls and the inner faces
    as (point on the face, inward normal into the free space) samples every 0.5 m."""
    x0, x1, y0, y1, t = 0.0, 120.0, -60.0, 60.0, 8.0
    g = gate / 2
    walls = shapely.union_all(
        [
            shapely.box(x0 - t, y0 - t, x1 + t, y0),
            shapely.box(x0 - t, y1, x1 + t, y1 + t),  # south, north
            shapely.box(x1, y0, x1 + t, y1),  # east
            shapely.box(x0 - t, y0, x0, -g),
            shapely.box(x0 - t, g, x0, y1),  # west, either side of the gate
        ]
    )
    faces = []
    for y in np.arange(y0, y1, 0.5):
        if abs(y) >= g:
            faces.append(((x0, y), (1.0, 0.0)))  # the west wall's inner face
            faces.append(((x0 - t, y), (-1.0, 0.0)))  # and its outer face
        faces.append(((x1, y), (-1.0, 0.0)))
    for x in np.arange(x0, x1, 0.5):
        faces.append(((x, y0), (0.0, 1.0)))
        faces.append(((x, y1), (0.0, -1.0)))
    for y in (-g, g):  # the gate's jambs: the wall ends facing the gate
        for x in np.arange(x0 - t, x0 + 0.01, 0.5):
            faces.append(((x, y), (0.0, -1.0 if y > 0 else 1.0)))  # facing into the gate
    return walls, faces


def _evidence(faces, u: float, inside: float) -> np.ndarray:
    """Evidence as the camera could give it: each point ``inside`` (<= u) metres off the true
    face into the free space, with uncertainty u (a true wall lies within u of it)."""
    return np.array([[p[0] + n[0] * inside, p[1] + n[1] * inside, u] for p, n in faces])


START, TARGET = (-60.0, 0.0), (60.0, 0.0)


def test_a_gate_just_wider_than_2_rho_is_never_proven_closed():
    """The gate 2 rho + 1 m, evidence 1 m inside it with u = 1 m: the disks of rho - u leave the
    way open; disks of rho (or rho - u / 2) would close it."""
    walls, faces = _courtyard(2 * RHO + 1.0)
    assert joined(walls, START, TARGET, RHO)
    proof = prove_no_path(_evidence(faces, 1.0, 1.0), START, TARGET, RHO)
    assert not proof.separated, proof.reason


def test_the_same_courtyard_closed_is_proven_closed():
    walls, faces = _courtyard(2 * RHO - 2 * 1.5 - 1.0)  # narrower than 2 (rho - u)
    assert not joined(walls, START, TARGET, RHO)
    assert prove_no_path(_evidence(faces, 1.5, 1.5), START, TARGET, RHO).separated


@settings(max_examples=25, deadline=None, derandomize=True)
@given(gate=st.floats(2 * RHO - 4.0, 2 * RHO + 4.0), u=st.floats(0.3, 3.0), share=st.floats(0.0, 1.0))
def test_the_proof_never_contradicts_the_true_walls(gate, u, share):
    walls, faces = _courtyard(gate)
    proof = prove_no_path(_evidence(faces, u, share * u), START, TARGET, RHO)
    if proof.separated:
        assert not joined(walls, START, TARGET, RHO), (gate, u, share)


def test_bug1_leaves_from_the_closest_point_of_its_lap_not_the_hit_point():
    target = (100.0, 0.0)
    state = hit_state(Bug1State(), (0.0, -40.0), target)
    assert state.closest == (0.0, -40.0)
    nearer = Walk(
        stop=(30.0, 35.0),
        walked_m=120.0,
        closest=(40.0, 30.0),
        closest_distance_m=math.dist((40, 30), target),
        lap_done=False,
        why="walked",
    )
    after = after_walk(state, nearer)
    assert after.closest == (40.0, 30.0) and after.closest_distance_m < state.closest_distance_m
    farther = Walk(
        stop=(0.0, -40.0),
        walked_m=150.0,
        closest=(-10.0, 0.0),
        closest_distance_m=110.0,
        lap_done=True,
        why="back at the hit point: lap done",
    )
    done = after_walk(after, farther)
    assert done.closest == (40.0, 30.0)  # a farther point met later does not replace it
    assert done.travelled_m == 270.0 and done.laps == 1


def test_the_way_the_proof_leaves_open_is_found_where_it_is_narrowest():
    """The gate 2 (rho - u) + 1 m wide as the evidence sees it (evidence on the true faces, u =
    1 m): the proof leaves a way about 1 m wide for a point keeping rho - u, at the gate
    (west wall, y = 0). A gate wide open is no narrow way at all; a closed one has none."""
    from uavplan.mission.no_path import narrowest_gap

    u = 1.0
    walls, faces = _courtyard(2 * (RHO - u) + 1.0)
    gap = narrowest_gap(_evidence(faces, u, 0.0), START, TARGET, RHO)
    assert gap is not None
    (x, y), width = gap
    assert -8.5 <= x <= 0.5 and abs(y) < 1.0, (x, y)  # in the gate (the wall is 8 m thick)
    assert 0.8 <= width <= 1.8, width  # 1 m, the inscribed 16-gons of the disks a little wider
    closed = narrowest_gap(_evidence(*_courtyard(2 * (RHO - u) - 1.0)[1:], u, 0.0), START, TARGET, RHO)
    assert closed is None
    assert narrowest_gap(_evidence(_courtyard(60.0)[1], u, 0.0), START, TARGET, RHO) is None


def test_a_target_within_rho_of_a_wall_seen_is_proven_unreachable_for_that_reason():
    """The UAV and the target on the same open side of a wall, the target 5 m from it (rho 10):
    no way can end there, and the proof says why (not "every way passes closer": there is a way
    to within a few metres of it)."""
    xs = np.arange(-100.0, 100.0, 0.5)
    wall = np.column_stack([xs, np.zeros_like(xs), np.full_like(xs, 1.0)])  # evidence within 1 m
    near = (0.0, 5.0)
    assert min(math.dist(near, p) for p in wall[:, :2]) + 1.0 < 10.0  # within rho - u of a point seen
    proof = prove_no_path(wall, (0.0, 60.0), near, 10.0)
    assert proof.separated and "the target is closer than rho = 10 m to a wall seen" in proof.reason
    open_way = prove_no_path(wall, (0.0, 60.0), (0.0, 30.0), 10.0)
    assert not open_way.separated
