"""The free-space strategy: plan as if the unseen were free, fly only where it is certified.

Koenig, Tovey and Smirnov ("Performance bounds for planning in unknown terrain", Artificial
Intelligence 2003): plan the shortest way to the target on an *optimistic* map, where only
what is known to be blocked is blocked, follow it as far as it is known to be safe, look
again, plan again. Here the optimistic map forbids exactly what the no-path proof forbids
(``mission.no_path``: disks of radius rho - u round the evidence of walls seen) plus the
places given up (below); the flight itself is planned by the interest-point planner in the
certified map (``mission.mission_loop``), so safety never rests on optimism.

The optimistic way is planned twice over if need be: first keeping from each wall seen what
a certified way would keep (rho, the tracking margin and ``SHORTFALL_M``, what the camera's
margins cost next to a wall: ``flyable_keep_m``), so that the way runs where the certified
region can follow it; only where no such way exists, keeping just what the proof forbids
(``rho - u``), so that a narrower gap is still tried before anything is declared.

The temporary target is where the optimistic path leaves the reachable region for the last
time (``leave_point``): the farthest point along the optimistic way that the UAV can reach
through certified space. When that point is closer than rho / 2 to the UAV (``PROGRESS_RHO``), or
lies less than rho / 2 along the way from a UAV inside the reachable region, the
way beyond cannot be certified from here (over a roof just below the flight altitude, or a
gap the camera's margins cannot open): the place just past it is *given up* (a disk of
``GIVE_UP_RADIUS_RHO * rho``, kept in the mission's state) and the optimistic path is planned
again. The optimistic path uses a raster (``OPTIMISTIC_CELL_M`` cells) and the compiled grid
search of ``planning.baselines.grid_search``: the evidence is a cloud of points, and the path is only a
guide, never flown.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import cv2
import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from uavplan.mapping.codec import Codec, json_dataclass, json_field
from uavplan.mapping.known_map import evidence_array
from uavplan.planning.baselines.grid_search import cell_path, entry_cell, grid_search_cells

OPTIMISTIC_CELL_M = 2.0
MAX_CELLS = 4_000_000  # the raster's cell grows past this (very large scenes)
GIVE_UP_RADIUS_RHO = 1.5
SAMPLE_M = 1.0  # the optimistic path is read every metre
SHORTFALL_M = 4.0  # how far short of a wall seen the certified free space ends, typically (m)


def flyable_keep_m(rho: float, margin_m: float) -> float:
    """What a way the certified region can follow keeps from a wall seen (m).

    Parameters
    ----------
    rho : float
        The safety distance rho (m).
    margin_m : float
        What a temporary target keeps beyond rho (m): tracking error and GNSS.

    Returns
    -------
    float
        The distance (m).
    """
    from uavplan.mission.targets import MARGIN

    return rho * MARGIN + margin_m + SHORTFALL_M


def _grid(lo: np.ndarray, hi: np.ndarray) -> tuple[float, int, int]:
    """The raster over the box ``lo .. hi`` (m): its cell (``OPTIMISTIC_CELL_M``, larger when
    the box would need more than ``MAX_CELLS``) and its size (nx, ny)."""
    cell = max(OPTIMISTIC_CELL_M, math.sqrt(float(np.prod(hi - lo)) / MAX_CELLS))
    nx, ny = (np.ceil((hi - lo) / cell)).astype(int)
    return cell, int(nx), int(ny)


def _raster(evidence: np.ndarray, zones, places, rho: float, keep_m: float | None = None):
    """Blocked cells (ny, nx), origin (x0, y0) and cell (m) of the optimistic map round
    ``places`` (the points it must hold): disks of ``keep_m`` round every evidence point, or
    (None) of ``rho - u``, the proof's."""
    ev = evidence_array(evidence)
    ev = ev[ev[:, 2] < rho]
    z = np.asarray(zones, dtype=float).reshape(-1, 2)
    pts = np.vstack([ev[:, :2], z, np.asarray(places, dtype=float).reshape(-1, 2)])
    lo = pts.min(axis=0) - 4 * rho - 4 * OPTIMISTIC_CELL_M
    hi = pts.max(axis=0) + 4 * rho + 4 * OPTIMISTIC_CELL_M
    cell, nx, ny = _grid(lo, hi)
    blocked = np.zeros((ny, nx), np.uint8)
    # radius rounded down: the raster never forbids more than asked; many points fall in one
    # cell (evidence is kept every 0.5 m), and each distinct disk is drawn once
    radius = ((rho - ev[:, 2]) if keep_m is None else np.full(len(ev), keep_m)) / cell - 0.5
    centres = ((ev[:, :2] - lo) / cell).astype(np.int64)
    disks = np.column_stack([centres, radius.astype(np.int64)])
    for cx, cy, r in np.unique(disks, axis=0).tolist():
        cv2.circle(blocked, (cx, cy), max(r, 0), 1, -1)
    for x, y in z:
        cv2.circle(
            blocked,
            (int((x - lo[0]) / cell), int((y - lo[1]) / cell)),
            int(math.ceil(GIVE_UP_RADIUS_RHO * rho / cell)),
            1,
            -1,
        )
    return blocked.astype(bool), float(lo[0]), float(lo[1]), cell


def optimistic_path(
    evidence: np.ndarray, zones, position, target, rho: float, keep_m: float | None = None
) -> np.ndarray | None:
    """The shortest way (K, 2) from ``position`` to ``target`` on the optimistic map keeping
    ``keep_m`` from the walls seen (None: only what the no-path proof forbids), or None.

    Parameters
    ----------
    evidence : ndarray, shape (K, 3)
        Walls seen: rows ``x, y, u`` (m): a point of a wall and its position uncertainty.
    zones : sequence of (x, y)
        Places given up (m): disks of ``GIVE_UP_RADIUS_RHO * rho`` are blocked round them.
    position : tuple of float
        The UAV's position (x, y), m.
    target : tuple of float
        The target point (x, y), m.
    rho : float
        The safety distance rho (m).
    keep_m : float, optional
        What the way keeps from each wall point (m); None: ``rho - u``, the no-path proof's
        disks.

    Returns
    -------
    ndarray, shape (K, 2), or None
        The way (m), or None when the optimistic map has none.
    """
    blocked, x0, y0, cell = _raster(evidence, zones, [position, target], rho, keep_m)
    ny, nx = blocked.shape
    s = entry_cell(blocked, x0, y0, cell, position, 8)
    t = entry_cell(blocked, x0, y0, cell, target, 1)
    if s is None or t is None:
        return None
    g, prev, _, _ = grid_search_cells(blocked, s, t, True)
    if not np.isfinite(g[t]):
        return None
    return np.vstack([position, cell_path(prev, s, t, nx, x0, y0, cell), target])


OCTILE_TO_EUCLID = math.cos(math.pi / 8)  # an 8-connected raster path is at most 1/cos(22.5 deg) longer


def optimistic_lengths(evidence: np.ndarray, points, rho: float) -> np.ndarray:
    """Estimated lengths (m) of the ways between every two of ``points`` (K, 2), symmetric:
    the straight distance, or where that line crosses a wall seen (the no-path proof's disks
    of rho - u), the way on the optimistic map: its raster length times ``OCTILE_TO_EUCLID``
    (so, up to a cell at each end, no longer than the optimistic map's shortest way), never
    below the straight distance. Where the optimistic map holds no way, the straight
    distance (the navigation proves or finds out when the UAV gets there).

    Parameters
    ----------
    evidence : ndarray, shape (K, 3)
        Walls seen: rows ``x, y, u`` (m): a point of a wall and its position uncertainty.
    points : array_like, shape (K, 2)
        The places (m).
    rho : float
        The safety distance rho (m).

    Returns
    -------
    ndarray, shape (K, K)
        The estimated lengths (m), inf where the optimistic map has no way.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    d = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])
    ev = evidence_array(evidence)
    ev = ev[ev[:, 2] < rho]
    if len(ev) == 0 or len(p) < 2:
        return d
    i, j = np.triu_indices(len(p), 1)
    lines = np.asarray(shapely.linestrings(np.stack([p[i], p[j]], axis=1)))
    points = shapely.points(ev[:, :2])
    li, pi = shapely.STRtree(points).query(lines, predicate="dwithin", distance=rho)
    near = shapely.distance(lines[li], points[pi]) < rho - ev[pi, 2]  # the line enters a proof's disk
    crossed = np.zeros(len(lines), dtype=bool)
    crossed[li[near]] = True
    if not crossed.any():
        return d
    blocked, x0, y0, cell = _raster(ev, (), p, rho)
    cells = [entry_cell(blocked, x0, y0, cell, q, 8) for q in p]
    for a in sorted(set(i[crossed].tolist())):
        if cells[a] is None:
            continue
        g, _, _, _ = grid_search_cells(blocked, cells[a], -1, False)
        for b in j[crossed & (i == a)].tolist():
            if cells[b] is not None and np.isfinite(g[cells[b]]):
                d[a, b] = d[b, a] = max(d[a, b], OCTILE_TO_EUCLID * cell * float(g[cells[b]]))
    return d


def region_length(region: shapely.Polygon, position, target) -> float:
    """The length (m) of the shortest raster way (``OPTIMISTIC_CELL_M`` cells, 8-connected) from
    ``position`` to ``target`` inside ``region`` (the reachable region), or inf: what the way
    through certified space alone costs, to weigh it against the optimistic way.

    Parameters
    ----------
    region : shapely.Polygon
        The reachable region.
    position : tuple of float
        The UAV's position (x, y), m.
    target : tuple of float
        The target point (x, y), m.

    Returns
    -------
    float
        The length (m), or inf.
    """
    lo = np.array(region.bounds[:2]) - 2 * OPTIMISTIC_CELL_M
    hi = np.array(region.bounds[2:]) + 2 * OPTIMISTIC_CELL_M
    cell, nx, ny = _grid(lo, hi)
    free = np.zeros((ny, nx), np.uint8)

    def ring(coords):
        return np.round((np.asarray(coords)[:, :2] - lo) / cell - 0.5).astype(np.int32)

    cv2.fillPoly(free, [ring(region.exterior.coords)], 1)
    if region.interiors:
        cv2.fillPoly(free, [ring(r.coords) for r in region.interiors], 0)
    blocked = free == 0
    s = entry_cell(blocked, float(lo[0]), float(lo[1]), cell, position, 4)
    t = entry_cell(blocked, float(lo[0]), float(lo[1]), cell, target, 4)
    if s is None or t is None:
        return math.inf
    g, _, _, _ = grid_search_cells(blocked, s, t, True)
    return float(g[t]) * cell


def _samples(path: np.ndarray, region: BaseGeometry):
    """The path read every ``SAMPLE_M``: distances along it (m), the points, which lie in
    ``region``. Read only as far as two samples past its last point in the region's bounding box
    (every later one lies outside): a way to a destination 1000 km off costs what a short one does."""
    line = shapely.LineString(path)
    stop = max(last_along_in_box(np.asarray(path, float), region.bounds), 0.0) + 2 * SAMPLE_M
    if stop < line.length:
        s = np.arange(0.0, stop, SAMPLE_M)
    else:
        s = np.append(np.arange(0.0, line.length, SAMPLE_M), line.length)
    pts = shapely.get_coordinates(shapely.line_interpolate_point(line, s))
    return s, pts, shapely.contains_xy(region, pts[:, 0], pts[:, 1])


def last_along_in_box(path: np.ndarray, bounds) -> float:
    """The largest distance along a polyline (m) at which it lies in an axis-aligned box
    (each segment clipped to it, Liang-Barsky); -inf when it never does or the box is empty.

    Parameters
    ----------
    path : ndarray, shape (K, 2)
        The polyline (m).
    bounds : tuple of float
        (min x, min y, max x, max y) of the box (m); NaN for an empty one.

    Returns
    -------
    float
        The distance along the polyline (m), or -inf.
    """
    if len(path) < 2 or not np.all(np.isfinite(bounds)):
        return -math.inf
    a, d = path[:-1], np.diff(path, axis=0)
    lengths = np.hypot(d[:, 0], d[:, 1])
    starts = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    t0, t1 = np.zeros(len(d)), np.ones(len(d))
    hits = np.ones(len(d), bool)
    for axis, lo, hi in ((0, bounds[0], bounds[2]), (1, bounds[1], bounds[3])):
        v, x = d[:, axis], a[:, axis]
        still = v == 0
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            ta, tb = (lo - x) / v, (hi - x) / v
        hits &= ~still | ((x >= lo) & (x <= hi))
        t0 = np.where(still, t0, np.maximum(t0, np.minimum(ta, tb)))
        t1 = np.where(still, t1, np.minimum(t1, np.maximum(ta, tb)))
    hits &= t0 <= t1
    # only the segments that meet the box: their t1 lies in [0, 1] (the others' can overflow)
    return float(np.max(starts[hits] + t1[hits] * lengths[hits])) if hits.any() else -math.inf


def leave_point(path: np.ndarray, region: BaseGeometry) -> tuple[np.ndarray, float, np.ndarray | None]:
    """(the last point of ``path`` inside ``region``, its distance along the path (m), the path's
    first point after it, or None when the path ends inside).

    Parameters
    ----------
    path : ndarray, shape (K, 2)
        A way (m).
    region : shapely.Geometry
        The reachable region.

    Returns
    -------
    point : ndarray, shape (2,)
        The last point of the path inside the region (m).
    along_m : float
        Its distance along the path (m).
    after : ndarray, shape (2,), or None
        The path's first vertex after it, or None when the path ends inside.
    """
    s, pts, inside = _samples(path, region)
    if not inside.any():
        return pts[0], 0.0, pts[min(1, len(pts) - 1)]
    last = int(np.flatnonzero(inside)[-1])
    after = pts[last + 1] if last + 1 < len(pts) else None
    return pts[last], float(s[last]), after


def exit_point(path: np.ndarray, region: BaseGeometry) -> np.ndarray | None:
    """The last point of ``path`` inside ``region`` before it first leaves it (None: it never
    leaves, or leaves at once).

    Parameters
    ----------
    path : ndarray, shape (K, 2)
        A way (m).
    region : shapely.Geometry
        The reachable region.

    Returns
    -------
    ndarray, shape (2,), or None
        The point (m), or None.
    """
    _, pts, inside = _samples(path, region)
    outside = np.flatnonzero(~inside)
    if len(outside) == 0 or outside[0] == 0:
        return None
    return pts[outside[0] - 1]


def give_up_place(path: np.ndarray, point, rho: float) -> tuple[float, float]:
    """The centre of the place given up past ``point`` along ``path``: far enough along that
    its disk (``GIVE_UP_RADIUS_RHO * rho``) leaves ``point`` itself, and the UAV, outside.

    Parameters
    ----------
    path : ndarray, shape (K, 2)
        The way that led to the place (m).
    point : tuple of float
        The point that was given up (m).
    rho : float
        The safety distance rho (m).

    Returns
    -------
    tuple of float
        The place's centre (m).
    """
    line = shapely.LineString(path)
    s = line.project(shapely.Point(point)) + (GIVE_UP_RADIUS_RHO + 0.5) * rho
    q = line.interpolate(min(s, line.length))
    return (float(q.x), float(q.y))


class Section(NamedTuple):
    """A cross-section of a way between the walls seen on either side of it (m)."""

    middle: tuple[float, float]  # a gate's centre, or the place the section was taken at
    width: float  # between the two wall points (the evidence points' centres)
    left: tuple[float, float]  # the wall point on one side
    right: tuple[float, float]  # and on the other
    spread: float = 0.0  # the two wall points' uncertainties summed: the true gap is at most width + spread


def throat(path: np.ndarray, evidence: np.ndarray, point, window_m: float) -> Section | None:
    """Where the way past ``point`` squeezes most between the walls seen: along ``path``, up to
    ``window_m`` (m) past ``point``, the place with the least sum of distances to the nearest
    wall point on its left and the nearest on its right (both within ``window_m``). Its middle,
    halfway between those two points, is a gate's centre or a corridor's narrowest place: what
    a look must see from close up (the ground beside both walls there). The sum is the width
    the walls seen leave there (m, between the evidence points' centres). None when no place
    there has walls on both sides.

    Parameters
    ----------
    path : ndarray, shape (K, 2)
        The optimistic way (m).
    evidence : ndarray, shape (K, 3)
        Walls seen: rows ``x, y, u`` (m).
    point : tuple of float
        Where the way leaves the reachable region (m).
    window_m : float
        How far past ``point`` to look along the way, and for walls beside it (m).

    Returns
    -------
    Section or None
        Its middle, width and the two wall points (m).
    """
    ev = evidence_array(evidence)
    line = shapely.LineString(path)
    s0 = line.project(shapely.Point(point))
    s = np.arange(s0, min(s0 + window_m, line.length), SAMPLE_M)
    if not len(ev) or len(s) < 2:
        return None
    pts = shapely.get_coordinates(shapely.line_interpolate_point(line, s))
    lo, hi = pts.min(axis=0) - window_m, pts.max(axis=0) + window_m
    box = ev[np.all((ev[:, :2] >= lo) & (ev[:, :2] <= hi), axis=1)]
    walls = box[:, :2]
    best, sides = math.inf, None
    for k in range(len(pts)):
        p = pts[k]
        t = pts[min(k + 1, len(pts) - 1)] - pts[max(k - 1, 0)]
        d = walls - p
        r = np.hypot(*d.T)
        side = d[:, 0] * t[1] - d[:, 1] * t[0]  # > 0: right of the way, < 0: left
        near = r <= window_m
        left, right = near & (side < 0), near & (side > 0)
        if not left.any() or not right.any():
            continue
        a = np.flatnonzero(left)[np.argmin(r[left])]
        b = np.flatnonzero(right)[np.argmin(r[right])]
        if r[a] + r[b] < best:
            best, sides = r[a] + r[b], (a, b)
    if sides is None:
        return None
    left, right = walls[sides[0]], walls[sides[1]]
    middle = (left + right) / 2
    spread = float(box[sides[0], 2] + box[sides[1], 2])
    return Section(_xy(middle), float(best), _xy(left), _xy(right), spread)


def _xy(p: np.ndarray) -> tuple[float, float]:
    return (float(p[0]), float(p[1]))


@json_dataclass(frozen=True)
class UncertainPlace(Codec):
    """A place given up: the camera could not certify a way through it from where the UAV went.

    ``width_m`` is the gap between the walls seen on either side of its centre (m, between the
    evidence points' centres; None when no wall was seen on one side), ``width_max_m`` the most
    it can be given the two wall points' uncertainties, ``certified_m`` how much
    of that section the camera certified free (m, its longest certified stretch), ``needed_m``
    how far apart the walls seen would have to be for a certified way to pass there
    (``needed_between``; ``2 * flyable_keep_m`` when no wall was seen on one side), ``why`` the
    one-line cause. A destination that could not be certified itself (too close to what the camera could not
    certify free) has ``clearance_m``, its distance to that (m), and ``needed_m`` is then the
    clearance a temporary target keeps (rho and the margins).
    """

    centre: tuple[float, float]
    width_m: float | None
    needed_m: float
    why: str
    clearance_m: float | None = json_field(omit=lambda v: v is None, default=None)
    certified_m: float | None = json_field(omit=lambda v: v is None, default=None)
    width_max_m: float | None = json_field(omit=lambda v: v is None, default=None)

    def describe(self) -> str:
        """One line: where, how wide it looked, what it would need, why.

        Returns
        -------
        str
            The line.
        """
        x, y = self.centre
        if self.clearance_m is not None:
            return (
                f"({x:.0f}, {y:.0f}) m: the destination, {self.clearance_m:.1f} m from what the camera "
                f"could not certify free, needs {self.needed_m:.1f} m; {self.why}"
            )
        if self.width_m is None:
            needs = f"a certified way needs {self.needed_m:.1f} m"
            return f"({x:.0f}, {y:.0f}) m: no wall seen on one side, {needs}; {self.why}"
        up_to = "" if self.width_max_m is None else f" (up to {self.width_max_m:.1f} m within their uncertainty)"
        certified = "" if self.certified_m is None else f", {self.certified_m:.1f} m of it certified free"
        return (
            f"({x:.0f}, {y:.0f}) m: walls seen {self.width_m:.1f} m apart{up_to}{certified}, "
            f"a certified way needs them {self.needed_m:.1f} m apart; {self.why}"
        )


def _section_round(evidence: np.ndarray, c: np.ndarray, rho: float) -> Section | None:
    """The section at ``c`` between the walls seen: from the nearest wall point within 3 rho to
    the nearest one on the opposite side of ``c`` (m); None without a wall on one side."""
    ev = evidence_array(evidence)
    near = ev[np.hypot(*(ev[:, :2] - c).T) <= 3 * rho] if len(ev) else ev
    if not len(near):
        return None
    d = near[:, :2] - c
    r = np.hypot(*d.T)
    first = int(np.argmin(r))
    opposite = np.flatnonzero((d @ d[first]) < 0)
    if not len(opposite):
        return None
    second = int(opposite[np.argmin(r[opposite])])
    spread = float(near[first, 2] + near[second, 2])
    return Section(_xy(c), float(r[first] + r[second]), _xy(near[first]), _xy(near[second]), spread)


def certified_across(free: BaseGeometry, section: Section) -> float:
    """The longest stretch of ``section`` (between its two wall points) that the camera
    certified free.

    Parameters
    ----------
    free : shapely.Geometry
        The certified free space (m).
    section : Section
        The section between the walls seen (``throat``, ``_section_round``).

    Returns
    -------
    float
        The stretch's length (m; 0 when none of the section was certified).
    """
    line = shapely.LineString([section.left, section.right])
    parts = shapely.get_parts(shapely.intersection(line, free))
    return max((float(shapely.length(p)) for p in parts), default=0.0)


def needed_between(section: Section, certified_m: float, rho: float) -> float:
    """How far apart the walls seen at ``section`` would have to be for a certified way to pass
    there: a way keeps ``rho * MARGIN`` from what is not certified free, so the certified
    stretch across must hold 2 of that, and the stretch the camera leaves uncertified beside the
    walls (``section.width - certified_m``, what its margins cost here) comes on top.

    Parameters
    ----------
    section : Section
        The section between the walls seen (m).
    certified_m : float
        Its longest certified stretch (m, ``certified_across``).
    rho : float
        The safety distance rho (m).

    Returns
    -------
    float
        The width between the walls seen that a certified way needs there (m).
    """
    from uavplan.mission.targets import MARGIN

    return section.width - certified_m + 2 * rho * MARGIN


def describe_place(
    evidence: np.ndarray,
    free: BaseGeometry,
    centre,
    rho: float,
    keep_m: float,
    section: Section | None = None,
) -> UncertainPlace:
    """What is known of a place given up: the section across it between the walls seen
    (``section`` when the caller measured it across the way, ``throat``; else from the nearest
    wall point to ``centre`` within 3 rho to the nearest one on its opposite side), how much of
    it the camera certified free, how wide it would need to be, and why the camera could not
    certify a way through it.

    Parameters
    ----------
    evidence : ndarray, shape (K, 3)
        Walls seen: rows ``x, y, u`` (m).
    free : shapely.Geometry
        The certified free space (m).
    centre : tuple of float
        The place's centre (m).
    rho : float
        The safety distance rho (m).
    keep_m : float
        What a followable way keeps from a wall seen (m, ``flyable_keep_m``): the width needed
        is twice that where no wall was seen on one side.
    section : Section or None
        The section across the way there, when measured.

    Returns
    -------
    UncertainPlace
        The place, described.
    """
    c = np.asarray(centre, dtype=float)
    section = section if section is not None else _section_round(evidence, c, rho)
    if section is None:
        why = "no wall was seen on one side: what lies there was never in view, or is lower than the altitude"
        return UncertainPlace(_xy(c), None, 2 * keep_m, why)
    certified = certified_across(free, section)
    needed = needed_between(section, certified, rho)
    if section.width < 2 * rho:
        why = "narrower than 2 rho as seen, but the walls' uncertainty does not prove it closed"
    elif certified <= 0.0:
        why = "its ground between the walls seen was never certified (out of view, or over a roof)"
    elif section.width < needed:
        why = "wider than 2 rho as seen, but the camera's margins beside the walls leave too little of it certified"
    else:
        why = "certified wide enough across here, but not the way on past it (out of view, or over a roof)"
    widest = section.width + section.spread
    return UncertainPlace(_xy(c), section.width, needed, why, certified_m=certified, width_max_m=widest)
