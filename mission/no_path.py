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
that view's own frame every wall it saw is off by its own error only (the range and the pixel:
the evidence radius less 3 sigma of GNSS and the heading's arc at the point's range), and the
UAV stands exactly at the fix. The true world maps onto that frame by one rigid motion (the
shift and the turn about the UAV), which keeps distances, so a rho-safe way there would be a
rho-safe way in the frame. Only the target, given in true coordinates, is uncertain in the
frame: by the GNSS shift plus the heading's turn at its distance. The proof holds if the disks
part the UAV from every place the target can be.

The last view and the map together (``prove_no_path_with_view``): the map's walls are placed in
the true frame with their whole uncertainty, and the view's walls there by the view's rigid
motion, unknown but bounded. Separation is topological, so it survives any homeomorphism of
the plane. The motions are covered cell by cell (a square of shifts and an interval of turns).
Within a cell, the true motion differs from the cell's centre motion by a small rigid motion
M'; a homeomorphism that is M' round the view and blends to the identity beyond it carries
the true world onto one where the view's walls stand where the centre motion puts them,
whole, and every other point has moved by at most the cell's reach d (its shift's
half-diagonal, plus its turn's arc out to the blend's edge). So the cell is proven when the
view's disks, placed by the centre motion at their full radius ``rho - own``, and the map's
disks shrunk by d part the UAV (at the fix less the centre shift, where the homeomorphism
takes it) from every place within d of the target. The view's own chain across a gate never
breaks, whatever the motion: the motion only moves it against the map's wide disks. A cell
that fails is split (its shifts in four or its turns in two, whichever reach is larger), to a
budget; a cell that fails with no shrinking at all ends the search, since no split can do
better than that.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
import shapely.ops
from shapely.geometry.base import BaseGeometry

from uavplan.mapping.codec import Codec
from uavplan.mapping.known_map import evidence_array
from uavplan.perception.evidence import less_pose_share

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


def prove_no_path(
    evidence: np.ndarray,
    position,
    target,
    rho: float,
    target_within_m: float = 0.0,
    forbidden: BaseGeometry | None = None,
) -> Proof:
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
    forbidden : shapely.Geometry, optional
        ``forbidden_region(evidence, rho)``, when made already.

    Returns
    -------
    Proof
        ``separated`` (True only when proven), how many evidence points it rests on, and
        the reason.
    """
    ev = evidence_array(evidence)
    forbidden = forbidden_region(ev, rho) if forbidden is None else forbidden
    n = int(np.sum(ev[:, 2] < rho))
    goal = _disk(target, target_within_m)  # circumscribed: both tests err towards "open"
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
    pose's share (``shift_m`` and the turn's arc at its range), the UAV at ``position`` (the
    view's fix), the target anywhere within ``shift_m`` plus the turn's chord at its distance.

    Parameters
    ----------
    evidence : numpy.ndarray
        (K, 3) rows ``x, y, u`` (m) of one capture, ``u`` with ``shift_m`` and the heading's arc
        at the far range in it (``perception.evidence.column_evidence``).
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

    Examples
    --------
    A ring of wall round the target with a gate 17 m wide facing the UAV, seen with 0.2 m of
    own error (the radii add 1.5 m and 3 degrees' arc for the pose):

    >>> a = np.radians(np.arange(0.0, 360.0, 1.0))
    >>> ring = np.column_stack([45 + 25 * np.cos(a), 25 * np.sin(a)])
    >>> ring = ring[(ring[:, 0] > 45) | (np.abs(ring[:, 1]) > 8.5)]
    >>> wall = np.column_stack([ring, 0.2 + 1.5 + 0.052 * np.hypot(ring[:, 0], ring[:, 1])])
    >>> prove_no_path_in_view(wall, (0.0, 0.0), (45.0, 0.0), 10.0, 1.5, 0.052).separated
    True
    >>> prove_no_path(wall, (0.0, 0.0), (45.0, 0.0), 10.0).separated  # the pose in every radius
    False
    """
    ev = evidence_array(evidence).copy()
    ev[:, 2] = less_pose_share(ev, position, shift_m, turn_rad)
    reach = float(np.hypot(target[0] - position[0], target[1] - position[1])) + shift_m  # at most, to the UAV
    proof = prove_no_path(ev, position, target, rho, shift_m + reach * turn_rad)
    if not proof.separated:
        return proof
    return Proof(True, proof.evidence_points, f"{proof.reason}, in the frame of the last view alone")


MAX_VIEW_CELLS = 64  # cells of shift and turn one proof may try (each a union of the map's disks)
VIEW_REACH_RHO = 4.0  # the view's points used lie within this many rho of the fix


@dataclass(frozen=True)
class _Cell:
    """Shifts within ``half_m`` (per axis) of ``(x, y)`` (m), turns within ``half_rad`` of ``turn``."""

    x: float
    y: float
    half_m: float
    turn: float
    half_rad: float

    def split(self, by_shift: bool) -> list[_Cell]:
        """Four by shift or two by turn."""
        if by_shift:
            h = self.half_m / 2
            return [
                _Cell(self.x + a * h, self.y + b * h, h, self.turn, self.half_rad) for a in (-1, 1) for b in (-1, 1)
            ]
        h = self.half_rad / 2
        return [_Cell(self.x, self.y, self.half_m, self.turn + a * h, h) for a in (-1, 1)]


def prove_no_path_with_view(
    evidence: np.ndarray,
    view: np.ndarray,
    view_fix,
    position,
    target,
    rho: float,
    shift_m: float,
    turn_rad: float,
    max_cells: int = MAX_VIEW_CELLS,
    forbidden: BaseGeometry | None = None,
) -> Proof:
    """The proof from the map and the last view together (module docstring): the map's
    ``evidence`` in the true frame, the ``view``'s walls placed by every rigid motion within the
    pose's bounds, cell by cell.

    Parameters
    ----------
    evidence : numpy.ndarray
        (K, 3) rows ``x, y, u`` (m) of the map: a tall obstacle within ``u`` of (x, y).
    view : numpy.ndarray
        (J, 3) rows ``x, y, u`` (m) of the last capture, ``u`` with the pose's share in it (as
        ``prove_no_path_in_view``).
    view_fix : (float, float)
        Where the view was taken: its GNSS fix (m).
    position : (float, float)
        The UAV's fix now (m). Standing at ``view_fix``, it is where the view's motion puts it,
        exactly; elsewhere anywhere within ``shift_m`` of its fix, and the homeomorphism may
        move it by the cell's reach.
    target : (float, float)
        Where it goes, in true coordinates (m).
    rho : float
        The safety distance (m).
    shift_m, turn_rad : float
        3 sigma of GNSS (m) and of the heading (rad): the bounds of the view's motion and of the
        fix now.
    max_cells : int
        How many cells the search may try before it says the proof was not found.
    forbidden : shapely.Geometry, optional
        ``forbidden_region(evidence, rho)``, when made already.

    Returns
    -------
    Proof
        As ``prove_no_path``; ``separated`` only when every cell parts the UAV from the target.
    """
    ev, seen = evidence_array(evidence), evidence_array(view)
    fix = np.asarray(view_fix, float)
    standing = tuple(map(float, view_fix)) == tuple(map(float, position))
    own = less_pose_share(seen, fix, shift_m, turn_rad)
    rel = seen[:, :2] - fix
    keep = (own < rho) & (np.hypot(rel[:, 0], rel[:, 1]) <= VIEW_REACH_RHO * rho)
    rel, own = rel[keep], own[keep]
    n = int(np.sum(ev[:, 2] < rho)) + len(own)
    if len(own) == 0:
        return Proof(False, n, "the view saw no wall near")
    box = _room_round(np.vstack([ev[:, :2], seen[keep, :2], [fix, position, target]]), rho)
    support = float(np.hypot(rel[:, 0], rel[:, 1]).max()) + rho  # the view's disks round the turn's centre

    def reach(cell: _Cell) -> tuple[float, float, float]:
        """The cell's shift reach (m), its turn's arc out to the blend's edge (m): their sum
        bounds how far the homeomorphism moves any point; and the blend's outer radius round
        the turn's centre (m), beyond which it moves nothing."""
        corner = min(cell.half_m * math.sqrt(2), math.hypot(cell.x, cell.y) + shift_m)
        inner = corner + cell.half_rad * (support + corner)
        blend = 2 * inner  # wide enough that the blend stays a homeomorphism while the turn is small
        return corner, cell.half_rad * (support + corner + blend), support + corner + blend

    # nothing beyond the widest blend (the first cell's; the turn's centre, the fix less a cell's
    # centre shift, lies within a square's half-diagonal of the fix) is ever moved: the map's
    # disks there stay whole, made once; those reaching into it are shrunk cell by cell
    outer = reach(_Cell(0.0, 0.0, shift_m, 0.0, turn_rad))[2] + shift_m * math.sqrt(2)
    ev = ev[ev[:, 2] < rho]
    moved = ev[np.hypot(ev[:, 0] - fix[0], ev[:, 1] - fix[1]) - (rho - ev[:, 2]) < outer]
    blend = _disk(fix, outer)
    fixed = (forbidden_region(ev, rho) if forbidden is None else forbidden).difference(blend)

    def moved_by(point, d: float) -> float:
        """How far the homeomorphism may move ``point`` (m): ``d``, or nothing beyond the blend."""
        return 0.0 if math.dist(point, fix) >= outer else d

    def parts(cell: _Cell, d: float) -> bool:
        """Do the view's disks placed by the cell's centre motion and the map's shrunk by ``d``
        part the UAV (at the view's fix less the centre shift, standing there; else within
        ``shift_m + d`` of its fix) from the target's disk of ``d``?"""
        c, s = math.cos(-cell.turn), math.sin(-cell.turn)
        centre = fix - np.array([cell.x, cell.y])
        placed = centre + np.column_stack([c * rel[:, 0] - s * rel[:, 1], s * rel[:, 0] + c * rel[:, 1]])
        shrunk = moved.copy()
        shrunk[:, 2] += d
        disks = shapely.buffer(shapely.points(placed), rho - own, quad_segs=PROOF_QUAD_SEGS)
        closed = shapely.union_all([fixed, forbidden_region(shrunk, rho), *disks])
        aim = _disk(target, moved_by(target, d))  # circumscribed: errs towards "open"
        if closed.covers(aim):
            return True
        free = box.difference(closed)
        pieces = [p for p in getattr(free, "geoms", [free]) if not p.is_empty]
        here = shapely.Point(centre) if standing else _disk(position, shift_m + moved_by(position, d))
        mine = [p for p in pieces if p.intersects(here)] or [min(pieces, key=lambda p: p.distance(here))]
        return not any(p.intersects(aim) for p in mine)

    which = "the view taken here" if standing else f"the view taken at ({fix[0]:.0f}, {fix[1]:.0f}) m"
    cells, tried = [_Cell(0.0, 0.0, shift_m, 0.0, turn_rad)], 0
    while cells:
        cell = cells.pop()
        if math.hypot(max(abs(cell.x) - cell.half_m, 0.0), max(abs(cell.y) - cell.half_m, 0.0)) > shift_m:
            continue  # no shift of this square lies within the bound
        tried += 1
        if tried > max_cells:
            return Proof(False, n, f"the map and {which} were not shown to part them in {max_cells} cells")
        corner, arc, _ = reach(cell)
        if parts(cell, corner + arc):
            continue
        if not parts(cell, 0.0):
            return Proof(False, n, f"the map and {which} leave a way open (assuming the unseen free)")
        cells.extend(cell.split(by_shift=corner >= arc))
    return Proof(
        True,
        n,
        f"every way from the UAV to the target passes closer than rho = {rho:g} m to the walls of the "
        f"map and of {which} ({n} points of evidence; its shift and turn covered in {tried} cells), "
        "even assuming every unseen place free",
    )


def _disk(point, radius: float) -> BaseGeometry:
    """A 64-gon holding the whole disk of ``radius`` (m) round ``point`` (circumscribed: its sides
    touch the circle), or the point itself for a radius of 0."""
    here = shapely.Point(point)
    return here if radius <= 0 else here.buffer(radius / np.cos(np.pi / 64), quad_segs=16)


def _room_round(points: np.ndarray, rho: float) -> BaseGeometry:
    """The box round ``points`` (m) with 4 rho of room on every side: the plane a proof works in,
    wide enough to go round everything seen."""
    return shapely.box(*(points.min(axis=0) - 4 * rho), *(points.max(axis=0) + 4 * rho))


def _uavs_piece(ev: np.ndarray, forbidden, position, target, rho: float) -> BaseGeometry:
    """The piece of the plane outside ``forbidden`` (in a box round everything, with room to go
    round) that the UAV is in, or nearest to it (the UAV may stand a little inside rho)."""
    free = _room_round(np.vstack([ev[:, :2], [position, target]]), rho).difference(forbidden)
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
