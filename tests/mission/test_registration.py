"""Registration of a capture's wall points to walls already seen: the pose error found back, and
its worst-case bound held and attained, on hypothesis-drawn wall layouts. The oracle is the
construction itself: the true points are known, the capture's pose error and each point's error
are applied here, and the worst case is built from this file's own sensitivities (numpy's
pseudo-inverse of the true geometry), not the module's."""

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from uavplan.mission.registration import align_to_walls

CENTRE = np.array([0.0, 0.0])
REACH = 40.0


def layout(seed: int, n_walls: int):
    """Walls (S, 4) round the centre, 15-35 m away, at spread directions, and points on them
    (away from their ends, so each is matched to its own wall alone) with each one's wall."""
    rng = np.random.default_rng(seed)
    walls, points, owner = [], [], []
    base = rng.uniform(0, math.pi)
    for k in range(n_walls):
        direction = base + k * math.pi / n_walls + rng.uniform(-0.2, 0.2)
        bearing = 2 * math.pi * k / n_walls + rng.uniform(-0.3, 0.3)  # round the centre
        mid = CENTRE + rng.uniform(15.0, 35.0) * np.array([math.cos(bearing), math.sin(bearing)])
        half = rng.uniform(5.0, 10.0) * np.array([math.cos(direction), math.sin(direction)])
        a, b = mid - half, mid + half
        walls.append([*a, *b])
        t = rng.uniform(0.2, 0.8, int(rng.integers(8, 30)))
        points.append(a + t[:, None] * (b - a))
        owner += [k] * len(t)
    return np.array(walls), np.vstack(points), np.array(owner)


def normals(walls: np.ndarray) -> np.ndarray:
    v = walls[:, 2:] - walls[:, :2]
    return np.column_stack([-v[:, 1], v[:, 0]]) / np.hypot(v[:, 0], v[:, 1])[:, None]


def pose_error(points: np.ndarray, shift, turn: float) -> np.ndarray:
    """Where a capture whose pose is off by (shift, turn) about the centre puts true points."""
    c, s = math.cos(turn), math.sin(turn)
    rel = points - CENTRE
    return CENTRE + np.column_stack([c * rel[:, 0] - s * rel[:, 1], s * rel[:, 0] + c * rel[:, 1]]) + shift


def separated(walls: np.ndarray, points: np.ndarray, owner: np.ndarray, gate: float) -> bool:
    """Whether every point is farther than twice the gate and the ambiguity margin from every other
    wall: the capture's pose error moves it by up to the gate, and it must still see one wall alone."""
    for k, (x1, y1, x2, y2) in enumerate(walls):
        a, b = np.array([x1, y1]), np.array([x2, y2])
        t = np.clip(((points - a) @ (b - a)) / ((b - a) @ (b - a)), 0, 1)
        d = np.hypot(*(points - (a + t[:, None] * (b - a))).T)
        if np.any(d[owner != k] <= 2 * gate + 1.0):  # moved by up to the gate, still unambiguous
            return False
    return True


layouts = st.tuples(st.integers(0, 2**32 - 1), st.integers(3, 6))
shifts = st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
turns = st.floats(-math.radians(1.5), math.radians(1.5))
SHIFT_PRIOR, TURN_PRIOR = math.sqrt(2.0), math.radians(1.5)  # what the pose errors drawn stay within
GATE = 2.6  # m: they move a point 45 m away by at most 1.42 + 1.18 m


@settings(max_examples=60, deadline=None)
@given(layouts, shifts, turns)
def test_exact_points_give_the_pose_error_back(drawn, shift, turn):
    walls, truth, owner = layout(*drawn)
    assume(separated(walls, truth, owner, GATE))
    found = align_to_walls(pose_error(truth, shift, turn), 0.0, walls, (0.0, 0.0), REACH, SHIFT_PRIOR, TURN_PRIOR)
    assert found is not None
    assert np.hypot(*(found.apply(pose_error(truth, shift, turn)) - truth).T).max() < 1e-6
    assert found.bound_m < 1e-9


@settings(max_examples=60, deadline=None)
@given(layouts, shifts, turns, st.floats(0.05, 0.5), st.sampled_from(["x", "y", "turn", "random"]))
def test_the_bound_holds_and_the_worst_errors_attain_it(drawn, shift, turn, eps, worst):
    """Each point moved off its wall's line by up to eps: the corrected points within the reach
    stay within the bound. With the signs that push the shift's x or y component or the turn
    furthest (this file's own least-squares sensitivities of the true geometry), that component's
    error reaches at least 80 % of what the bound allows it (the rest: the module linearises
    about its estimate, this file about the truth), where the turn is held well enough for the
    linear worst case to be the true one."""
    walls, truth, owner = layout(*drawn)
    gate = GATE + eps
    assume(separated(walls, truth, owner, gate))
    n = normals(walls)[owner]
    arm = truth - CENTRE
    jac = np.column_stack([n[:, 0], n[:, 1], -n[:, 0] * arm[:, 1] + n[:, 1] * arm[:, 0]])
    sens = np.linalg.pinv(jac)  # 3 x N: the linear least squares' response to each residual
    rng = np.random.default_rng(drawn[0])
    if worst == "random":
        e = eps * rng.uniform(-1.0, 1.0, len(truth))
    else:
        e = eps * np.sign(sens[{"x": 0, "y": 1, "turn": 2}[worst]])
    seen = truth + e[:, None] * n  # each true point's residual against its wall is e_i
    found = align_to_walls(pose_error(seen, shift, turn), eps, walls, (0.0, 0.0), REACH, SHIFT_PRIOR, TURN_PRIOR)
    # the test's own bounds of the three components: sum_i |A_ki| eps
    allowed = np.abs(sens).sum(axis=1) * eps
    if found is None:  # refused: only where the turn is too loosely held to linearise (metres at the reach)
        assert allowed[2] * REACH > 1.0
        return
    assert found.matched == len(truth)
    # the corrected capture against the truth it came from, at the points and round the reach
    probe = np.vstack([truth, REACH * np.column_stack([np.cos(np.arange(16) / 2.55), np.sin(np.arange(16) / 2.55)])])
    corrected = found.apply(pose_error(probe, shift, turn))
    assert np.hypot(*(corrected - probe).T).max() <= found.bound_m + 1e-9
    # the linear worst case is the true one where the turn's linearisation remainder, at the
    # farthest point and by this file's own turn bound, stays under a quarter of eps (hypothesis
    # found a layout with an 8.6-degree turn bound where the worst signs reached 0.798 of it)
    linear = 0.5 * allowed[2] ** 2 * float(np.hypot(*truth.T).max()) <= 0.25 * eps
    if worst != "random" and linear:
        k = {"x": 0, "y": 1, "turn": 2}[worst]
        # what the found correction leaves of the capture's pose error: the turn, and the shift
        # (the correction's turn applied to the capture's shift, plus the correction's shift)
        c, s = math.cos(found.dtheta), math.sin(found.dtheta)
        left = [
            found.dx + c * shift[0] - s * shift[1],
            found.dy + s * shift[0] + c * shift[1],
            found.dtheta + turn,
        ]
        assert abs(left[k]) >= 0.8 * allowed[k]


def test_walls_of_one_direction_leave_the_shift_along_them_unknown():
    walls = np.array([[-20.0, 10.0, 20.0, 10.0], [-20.0, -10.0, 20.0, -10.0]])
    t = np.linspace(0.1, 0.9, 20)
    pts = np.vstack(
        [
            walls[0, :2] + t[:, None] * (walls[0, 2:] - walls[0, :2]),
            walls[1, :2] + t[:, None] * (walls[1, 2:] - walls[1, :2]),
        ]
    )
    assert align_to_walls(pts + (0.3, 0.2), 0.1, walls, (0.0, 0.0), REACH, 1.0, 0.02) is None


def test_points_near_two_walls_are_left_out():
    """A point within the gate of two walls (a corner) could belong to either: not matched."""
    walls = np.array([[0.0, 0.0, 20.0, 0.0], [0.0, 0.0, 0.0, 20.0], [30.0, -10.0, 30.0, 30.0]])
    t = np.linspace(0.3, 0.9, 10)
    side = [walls[k, :2] + t[:, None] * (walls[k, 2:] - walls[k, :2]) for k in range(3)]
    corner = np.array([[0.5, 0.5], [1.0, 0.2]])
    found = align_to_walls(np.vstack(side + [corner]), 0.05, walls, (10.0, 10.0), REACH, 1.0, 0.02)
    assert found is not None and found.matched == 30
