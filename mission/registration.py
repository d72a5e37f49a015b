"""Registration: a capture's wall points aligned to walls already seen, with a worst-case bound
on what the alignment can get wrong (issue 32, item 2; docs/navigation.md, "The band: what no
sensor with these margins can decide").

A capture's pose error moves all of its points together: a shift and a turn about where it was
taken. Matched to walls the map already holds, the points say that shift and turn back, up to
their own errors. ``align_to_walls`` finds it by point-to-line least squares (Gauss-Newton on a
shift (dx, dy) and a turn dtheta about ``centre``, each point matched once, in the capture's own
frame, to the one wall within a gate of it), and bounds the error of the corrected position of
any point within ``reach_m`` of the centre. The bound is derived, not assumed:

- The least-squares step is linear in the residuals: delta = A e with A = (J^T J)^-1 J^T (3 x N),
  J's row i being (n_x, n_y, n . perp(p_i - centre)) for point i's wall normal n. If each
  residual's error |e_i| (the true point's distance from its wall line, in the map's frame) is at
  most eps_i, then |delta_k| <= sum_i |A_ki| eps_i, attained by e_i = eps_i sign(A_ki). This is
  the worst case: it does not average down with more points unless their signs may differ.
- A point p within reach R of the centre is corrected by the shift and the turn; an error
  (delta_t, phi) in them moves it by delta_t + (R(phi) - I) R(dtheta) (p - centre), at most
  hypot(Tx, Ty) + Theta R (|R(phi) v - v| <= phi |v|), with Tx, Ty, Theta the three bounds above.
- The turn is linearised about the solution: a turn phi moves a point at distance r by
  phi r perp, off the true arc by at most (phi^2 / 2 + phi^3 / 6) r (the sine's and the
  cosine's remainders). That much is added to each eps_i, for phi first the prior on the turn
  plus the turn found (the truth lies within the prior), then the turn's bound so found, and so
  on (each holds given the one before). Steps that stop short of the minimum leave A r, which is
  added too. So x* - x = A (e - r - q) holds exactly, and the bound with it.

What the bound assumes, and the caller must make true: the pose error is within the priors
(``shift_prior_m``, ``turn_prior_rad``: then a point's true wall lies within its gate, and a
point with one wall alone within the gate, and none within ``AMBIGUITY_M`` beyond, belongs to
that wall; a solution the priors cannot explain is refused), and
``point_error_m`` covers both the point's own error apart from the pose (pixels, range) and how
far the map's wall line may be from the true face. Walls of one direction only leave the shift
along them unknown: ``None`` then (``MIN_SPREAD``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavplan.planning.geometry.segment_distance import point_segment_distances

MIN_SPREAD = 1e-3
"""The smallest eigenvalue of J^T J over its largest (dimensionless after scaling the turn by
the reach) that counts as two wall directions: below it the shift along the walls is unknown."""
AMBIGUITY_M = 0.5
"""A point is matched only when its second-nearest wall lies this much (m) beyond the gate:
otherwise it could belong to either, and the bound would not hold."""
ITERATIONS = 20  # Gauss-Newton steps at most
STEP_TOL = 1e-10  # m (and rad times the reach): a step this small has converged


@dataclass(frozen=True)
class Alignment:
    """A capture's correction and its bound. A point p of the capture is corrected to
    ``centre + R(dtheta) (p - centre) + (dx, dy)``; any point within ``reach_m`` of the centre,
    so corrected, is within ``bound_m`` (m) of where it truly is in the map's frame."""

    dx: float
    dy: float
    dtheta: float  # rad, counter-clockwise
    centre: tuple[float, float]
    reach_m: float
    bound_m: float
    shift_bound_m: float  # hypot(Tx, Ty): the worst error of the shift alone (m)
    turn_bound_rad: float  # Theta: the worst error of the turn (rad)
    matched: int  # points used
    residual_rms_m: float  # of the matched points after the correction

    def apply(self, points: np.ndarray) -> np.ndarray:
        """The points corrected.

        Parameters
        ----------
        points : ndarray, shape (N, 2)
            Points of the capture (m), in the frame its own pose estimate gives.

        Returns
        -------
        ndarray, shape (N, 2)
            The same points in the map's frame (m).
        """
        return _moved(
            np.asarray(points, dtype=float).reshape(-1, 2),
            np.asarray(self.centre, dtype=float),
            np.array([self.dx, self.dy, self.dtheta]),
        )


def _match(points: np.ndarray, walls: np.ndarray, gate_m: np.ndarray) -> np.ndarray:
    """The index of each point's wall, or -1: the nearest wall segment within the point's gate
    (m), when no other lies within the gate plus ``AMBIGUITY_M``."""
    d = point_segment_distances(points, walls)
    order = np.argsort(d, axis=1)
    nearest = order[:, 0]
    first = d[np.arange(len(points)), nearest]
    ok = first <= gate_m
    if walls.shape[0] > 1:
        second = d[np.arange(len(points)), order[:, 1]]
        ok &= second > gate_m + AMBIGUITY_M
    return np.where(ok, nearest, -1)


def _lines(walls: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each wall's unit normal (S, 2) and offset (S,): the line n . x = c."""
    v = walls[:, 2:] - walls[:, :2]
    n = np.column_stack([-v[:, 1], v[:, 0]]) / np.hypot(v[:, 0], v[:, 1])[:, None]
    return n, np.einsum("ij,ij->i", n, walls[:, :2])


def _moved(points: np.ndarray, centre: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``points`` (N, 2) turned by ``x[2]`` (rad) about ``centre`` and shifted by ``x[:2]`` (m)."""
    c, s = math.cos(x[2]), math.sin(x[2])
    rel = points - centre
    return np.column_stack(
        [centre[0] + c * rel[:, 0] - s * rel[:, 1] + x[0], centre[1] + s * rel[:, 0] + c * rel[:, 1] + x[1]]
    )


def align_to_walls(
    points: np.ndarray,
    point_error_m: np.ndarray | float,
    walls: np.ndarray,
    centre: tuple[float, float],
    reach_m: float,
    shift_prior_m: float,
    turn_prior_rad: float,
) -> Alignment | None:
    """The shift and turn about ``centre`` that lay ``points`` best on ``walls`` (point-to-line
    least squares), with the worst-case bound of the module's docstring.

    Parameters
    ----------
    points : ndarray, shape (N, 2)
        The capture's wall points (m), in the frame its own pose estimate gives.
    point_error_m : float or ndarray, shape (N,)
        Each point's bound (m) on its true distance from its wall's line in the map's frame,
        leaving out the capture's pose error (which the alignment finds).
    walls : ndarray, shape (S, 4)
        The walls already seen, as segments ``x1, y1, x2, y2`` (m), in the map's frame.
    centre : tuple of float
        Where the capture was taken (m): the turn is about it.
    reach_m : float
        The bound holds for corrected points within this distance of the centre (m).
    shift_prior_m, turn_prior_rad : float
        The most the capture's pose can be off before the alignment (m, rad: 3 sigma of GNSS
        and of heading). A point's gate is what they and its own error can move it
        (``shift_prior_m + turn_prior_rad |p - centre| + eps``); an alignment that lands
        further from them than its own bound allows contradicts them, and is refused.

    Returns
    -------
    Alignment or None
        None when fewer than 3 points match, the matched walls run in one direction only, or
        the solution lies outside what the priors and its bound allow.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    segs = np.asarray(walls, dtype=float).reshape(-1, 4)
    eps_all = np.broadcast_to(np.asarray(point_error_m, dtype=float), (len(pts),))
    if len(pts) < 3 or len(segs) == 0:
        return None
    c0 = np.asarray(centre, dtype=float)
    normals, offsets = _lines(segs)
    # matched once, in the capture's own frame: the true wall of a point lies within its gate
    # there, so a point with one wall alone within the gate has found its wall. Matching again
    # in a frame the steps moved would lose that (a wrong wall can come nearer than the true one)
    arm_all = np.hypot(*(pts - c0).T)
    wall = _match(pts, segs, shift_prior_m + turn_prior_rad * arm_all + eps_all)
    use = wall >= 0
    if use.sum() < 3:
        return None
    n_use, c_use = normals[wall[use]], offsets[wall[use]]
    x = np.zeros(3)
    for _ in range(ITERATIONS):
        jac, res = _system(pts[use], c0, x, n_use, c_use)
        step = np.linalg.lstsq(jac, -res, rcond=None)[0]
        x = x + step
        if math.hypot(step[0], step[1]) + abs(step[2]) * reach_m < STEP_TOL:
            break
    jac, res = _system(pts[use], c0, x, n_use, c_use)
    scaled = jac * np.array([1.0, 1.0, 1.0 / reach_m])  # the turn in metres at the reach
    eig = np.linalg.eigvalsh(scaled.T @ scaled)
    if eig[0] <= MIN_SPREAD * eig[-1]:
        return None
    a = np.linalg.solve(jac.T @ jac, jac.T)  # A, 3 x M
    sens = np.abs(a)
    left = np.abs(a @ res)  # what the steps left unsolved (0 at the least-squares minimum)
    eps, arm = eps_all[use], arm_all[use]
    # the truth's turn lies within the prior, so the turn's error is at most the prior plus the
    # turn found; each bound below holds given the one before (the bound is monotone in phi)
    phi = turn_prior_rad + abs(x[2])
    for _ in range(4):
        bounds = left + sens @ (eps + (0.5 * phi**2 + phi**3 / 6.0) * arm)
        phi = min(phi, bounds[2])
    bounds = left + sens @ (eps + (0.5 * phi**2 + phi**3 / 6.0) * arm)
    spare = 1.0 + 1e-9  # rounding: a pose error exactly at a prior is within it
    if (
        abs(x[2]) > spare * (turn_prior_rad + bounds[2]) + 1e-15
        or math.hypot(x[0], x[1]) > spare * (shift_prior_m + math.hypot(*bounds[:2])) + 1e-12
    ):
        return None  # no pose error within the priors is this close to the solution: a wrong fit
    shift = math.hypot(bounds[0], bounds[1])
    return Alignment(
        float(x[0]),
        float(x[1]),
        float(x[2]),
        (float(c0[0]), float(c0[1])),
        float(reach_m),
        float(shift + bounds[2] * reach_m),  # |R(phi) v - v| <= phi |v|
        float(shift),
        float(bounds[2]),
        int(use.sum()),
        float(math.sqrt(np.mean(res * res))),
    )


def _system(pts: np.ndarray, centre: np.ndarray, x: np.ndarray, n: np.ndarray, c: np.ndarray):
    """The Gauss-Newton Jacobian (M, 3) and residuals (M,) of points moved by x against their
    wall lines n . p = c."""
    moved = _moved(pts, centre, x)
    rel = moved - centre - x[:2]  # R(theta) (p - centre)
    jac = np.column_stack([n[:, 0], n[:, 1], n[:, 0] * -rel[:, 1] + n[:, 1] * rel[:, 0]])
    return jac, np.einsum("ij,ij->i", n, moved) - c
