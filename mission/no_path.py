"""The no-path proof: no rho-safe way joins the UAV to the target, from what it has seen.

Assume every place not proven blocked is free (the free-space assumption, the most
optimistic world consistent with the photos). What is proven blocked comes only from the
evidence of walls seen (``perception.evidence``): each point (x, y, u) has a tall obstacle
within u of it, so every point closer than ``rho - u`` to (x, y) is closer than rho to that
obstacle. A rho-safe path avoids the union of those disks (drawn inscribed, so the union is
inside the true forbidden region). If the disks separate the UAV from the target, no rho-safe
path exists in *any* world that agrees with the photos: ``no_path`` is proven.

The check is GEOS (shapely) on the plane (a box around everything, with room to go round),
independent of the interest-point graph and of the free-space strategy's raster.

One view alone (``prove_no_path_in_view``) proves more. Its photos share one pose error, so in
that view's own frame every wall it saw is off by its own error only (the range, the pixel and
the heading's turn about the UAV: the evidence radius less 3 sigma of GNSS), and the UAV stands
exactly at the fix. The true world maps onto that frame by one rigid motion, which keeps
distances, so a rho-safe way there would be a rho-safe way in the frame. Only the target, given
in true coordinates, is uncertain in the frame: by the GNSS shift plus the heading's turn at
its distance. The proof holds if the disks part the UAV from every place the target can be.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
import shapely.ops
from shapely.geometry.base import BaseGeometry

from uavplan.mapping.codec import Codec
from uavplan.mapping.known_map import evidence_array

PROOF_QUAD_SEGS = 4  # 16-gons inscribed in each disk: inside the disk, so the proof stays sound


@dataclass(frozen=True)
class Proof(Codec):
    """Whether the evidence separates the UAV from the target, and what that rests on."""

    separated: bool
    evidence_points: int
    reason: str


def forbidden_region(evidence: np.ndarray, rho: float) -> BaseGeometry:
    """The union of the disks of radius ``rho - u`` round the evidence (points with u >= rho
    forbid nothing), inscribed polygons.

    Parameters
    ----------
    evidence : ndarray, shape (K, 3)
        Walls seen: rows ``x, y, u`` (m): a point of a wall and its position uncertainty.
    rho : float
        The safety distance rho (m).

    Returns
    -------
    shapely.Geometry
        The union (m).
    """
    ev = evidence_array(evidence)
    ev = ev[ev[:, 2] < rho]
    if len(ev) == 0:
        return shapely.Polygon()
    disks = shapely.buffer(shapely.points(ev[:, :2]), rho - ev[:, 2], quad_segs=PROOF_QUAD_SEGS)
    return shapely.union_all(disks)


def prove_no_path(evidence: np.ndarray, position, target, rho: float, target_within_m: float = 0.0) -> Proof:
    """Do the walls seen separate ``position`` from ``target`` for a UAV keeping ``rho`` (m)?

    Parameters
    ----------
    evidence : numpy.ndarray
        (K, 3) rows ``x, y, u`` (m): a tall obstacle lies within ``u`` of (x, y).
    position, target : (float, float)
        Where the UAV is and where it goes (m).
    rho : float
        The safety distance (m).
    target_within_m : float
        How far from ``target`` the target may truly lie in the evidence's frame (m): it must be
        parted from the UAV wherever in that disk it is.

    Returns
    -------
    Proof
        ``separated`` (True only when proven), how many evidence points it rests on, and
        the reason.
    """
    ev = evidence_array(evidence)
    forbidden = forbidden_region(ev, rho)
    n = int(np.sum(ev[:, 2] < rho))
    goal: BaseGeometry = shapely.Point(target)
    if target_within_m > 0:  # a 64-gon round the disk (circumscribed): both tests err towards "open"
        goal = goal.buffer(target_within_m / np.cos(np.pi / 64), quad_segs=16)
    if forbidden.covers(goal):
        return Proof(True, n, f"the target is closer than rho = {rho:g} m to a wall seen")
    mine = _uavs_piece(ev, forbidden, position, target, rho)
    if mine.intersects(goal):
        return Proof(False, n, "the walls seen leave a way open (assuming the unseen free)")
    return Proof(
        True,
        n,
        f"every way from the UAV to the target passes closer than rho = {rho:g} m to the "
        f"walls seen ({n} points of evidence), even assuming every unseen place free",
    )


def prove_no_path_in_view(evidence: np.ndarray, position, target, rho: float, shift_m: float, turn_rad: float) -> Proof:
    """The proof from one view alone, in its own frame (module docstring): each radius less the
    pose's GNSS share ``shift_m``, the UAV at ``position`` (the view's fix), the target anywhere
    within ``shift_m`` plus the turn's chord at its distance.

    Parameters
    ----------
    evidence : numpy.ndarray
        (K, 3) rows ``x, y, u`` (m) of one capture, ``u`` with ``shift_m`` in it.
    position : (float, float)
        The capture's fix, where the UAV still stands (m).
    target : (float, float)
        Where it goes, in true coordinates (m).
    rho : float
        The safety distance (m).
    shift_m : float
        3 sigma of GNSS (m): what the radii hold for the view's shift, and how far it may move
        the target in the view's frame.
    turn_rad : float
        3 sigma of the heading (rad): how far the view may be turned about the UAV.

    Returns
    -------
    Proof
        As ``prove_no_path``, its reason saying it rests on one view.
    """
    ev = evidence_array(evidence).copy()
    ev[:, 2] = np.maximum(ev[:, 2] - shift_m, 0.0)
    reach = float(np.hypot(target[0] - position[0], target[1] - position[1])) + shift_m  # at most, to the UAV
    proof = prove_no_path(ev, position, target, rho, shift_m + reach * turn_rad)
    if not proof.separated:
        return proof
    return Proof(True, proof.evidence_points, f"{proof.reason}, in the frame of the last view alone")


def _uavs_piece(ev: np.ndarray, forbidden, position, target, rho: float) -> BaseGeometry:
    """The piece of the plane outside ``forbidden`` (in a box round everything, with room to go
    round) that the UAV is in, or nearest to it (the UAV may stand a little inside rho)."""
    pts = np.vstack([ev[:, :2], [position, target]])
    lo, hi = pts.min(axis=0) - 4 * rho, pts.max(axis=0) + 4 * rho
    free = shapely.box(*lo, *hi).difference(forbidden)
    pieces = [p for p in getattr(free, "geoms", [free]) if not p.is_empty]
    here = shapely.Point(position)
    return min(pieces, key=lambda p: p.distance(here))


GAP_STEPS = 10  # halvings of the search for the narrowest gap (rho / 2^10: centimetres)


def narrowest_gap(evidence: np.ndarray, position, target, rho: float) -> tuple[tuple[float, float], float] | None:
    """Where the way the proof leaves open is narrowest, and how wide it is there (m): the
    piece of the plane the UAV is in, shrunk by the least d (to ``GAP_STEPS`` halvings of rho)
    that parts the UAV from the target, parts there; the gap is 2 d wide, between the two
    pieces' nearest points. None when the walls seen close the way, or when no shrinking by
    less than rho parts them (a wide way).

    Parameters
    ----------
    evidence : numpy.ndarray
        (K, 3) rows ``x, y, u`` (m).
    position, target : (float, float)
        Where the UAV is and where it goes (m).
    rho : float
        The safety distance (m).

    Returns
    -------
    ((float, float), float) or None
        The gap's centre (m) and its width for a point keeping rho - u from the evidence (m).
    """
    ev = evidence_array(evidence)
    forbidden = forbidden_region(ev, rho)
    mine = _uavs_piece(ev, forbidden, position, target, rho)
    here, goal = shapely.Point(position), shapely.Point(target)
    if not mine.covers(goal):
        return None
    clear = min(float(forbidden.distance(here)), float(forbidden.distance(goal))) if not forbidden.is_empty else rho

    def parted(d: float):
        shrunk = mine.buffer(-d)
        pieces = [p for p in getattr(shrunk, "geoms", [shrunk]) if not p.is_empty]
        if not pieces:
            return None
        a = min(pieces, key=lambda p: p.distance(here))
        b = min(pieces, key=lambda p: p.distance(goal))
        return (a, b) if a is not b else None

    lo, hi = 0.0, min(rho, 0.9 * clear)
    if hi <= 0 or parted(hi) is None:
        return None
    for _ in range(GAP_STEPS):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if parted(mid) is not None else (mid, hi)
    a, b = parted(hi)
    p, q = shapely.ops.nearest_points(a, b)
    return ((p.x + q.x) / 2, (p.y + q.y) / 2), 2 * hi
