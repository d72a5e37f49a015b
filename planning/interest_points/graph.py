"""The vertices of the paper's graph: A (root), B (sink) and the usable eq. (13) points.

Interest points closer than rho to any side are dropped (no admissible edge can leave them),
as are exact duplicates (neighbouring sides of a rectangle share their mitre corner), points
outside the map's boundary and points inside an obstacle (deeper than rho: unreachable, since
every edge to them crosses a side). A uniform grid indexes the sides (grown by rho) and the vertices,
so that neither dropping nor the search compares everything with everything.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uavplan.mapping.obstacle_map import ObstacleMap, ring_is_convex
from uavplan.planning.geometry.bridged_rings import LID_MAX, bridged_sides
from uavplan.planning.geometry.containment import buried
from uavplan.planning.geometry.convex_hull import rings_convex
from uavplan.planning.geometry.spatial_grid import CellIndex, GridGeometry, SubCellIndex, range_boxes, segment_boxes
from uavplan.planning.interest_points.admissible_edges import points_clear
from uavplan.planning.interest_points.points import interest_points
from uavplan.planning.search.shadows import Shadows
from uavplan.planning.search.visibility_bound import BLOCK_SIDES, NO_BOUND, SweptSides
from uavplan.planning.tolerance import CONVEX_AREA_RTOL, bound_radius, cell_reach, clearance_floor

_DEDUP_DECIMALS = 9  # 1 nm: points that agree this far are the same corner


@dataclass(frozen=True)
class InterestGraph:
    """Vertex positions (V, 2) with A at 0 and B at 1, the sides, and their grid indexes."""

    points: np.ndarray
    segments: np.ndarray
    rho: float
    candidates: int  # eq. (13) points before dropping
    sides: CellIndex
    vertices: CellIndex
    convex: ConvexGroups
    rings: RingGroups
    bound: BoundWorld  # what the visibility bound sweeps: the sides, the rings with narrow pockets bridged
    sources: CellIndex  # the bound's sources by cell: side s of ``bound.segs`` (not in a block), leaf block s - S
    edge_sides: (
        CellIndex  # what eq. (9) tests, by cell: side s < S (not in a block), leaf block s - S (grown by the reach)
    )
    vertex_parts: SubCellIndex  # the vertices again, by sub-cell: where the search looks for candidates
    shadows: Shadows  # the large obstacles' convex shadows: A*'s heuristic goes round them

    @property
    def dropped(self) -> int:
        return self.candidates - (len(self.points) - 2)

    @property
    def swept(self) -> SweptSides:
        """What the visibility bound sweeps, as its kernels take it: the bound's sides, their
        convex groups and the bridged rings' block tree."""
        bw, rings = self.bound, self.bound.rings
        return SweptSides(
            bw.segs, bw.shrink, bw.group, self.convex.start, self.convex.sides, rings.sides, rings.disk, rings.parent
        )


@dataclass(frozen=True)
class ConvexGroups:
    """Which sides form one convex obstacle (rectangles, convex polygons without holes).

    ``group[s]`` is the obstacle of side s, or -1 (a side on its own: non-convex polygons,
    holes, a non-convex boundary), or ``NO_BOUND`` (a side of a convex boundary: no edge between
    two points at >= rho from its lines comes closer, the distance to a line being affine along
    a segment, so it bounds nothing and the visibility bound skips it); the sides of group k are
    ``sides[start[k]:start[k + 1]]``.
    """

    group: np.ndarray
    start: np.ndarray
    sides: np.ndarray

    @classmethod
    def of_map(cls, obstacle_map: ObstacleMap) -> ConvexGroups:
        """The convex groups of a map's sides (rectangles and convex polygons without holes).

        Parameters
        ----------
        obstacle_map : ObstacleMap
            The obstacles and the optional boundary (m).

        Returns
        -------
        ConvexGroups
            Group of each side and each group's sides.
        """
        owners = obstacle_map.side_owners()
        n_rect = len(obstacle_map.rectangles)
        convex = np.zeros(len(obstacle_map.obstacle_names()), dtype=bool)
        convex[:n_rect] = True
        segs = obstacle_map.segments()
        rings = obstacle_map.polygon_rings()
        exteriors = rings[rings[:, 2] == 1]
        plain = np.array([not poly.holes for poly in obstacle_map.polygons], dtype=bool)
        if plain.any():
            corners = np.ascontiguousarray(segs[:, :2])
            convex[n_rect + np.flatnonzero(plain)] = rings_convex(
                corners, exteriors[plain, 0], exteriors[plain, 1], CONVEX_AREA_RTOL
            )
        side_convex = convex[owners] if len(owners) else np.zeros(0, dtype=bool)
        members = np.flatnonzero(side_convex)
        kinds, group_of_member = np.unique(owners[members], return_inverse=True)
        group = np.full(len(owners), -1, dtype=np.int64)
        group[members] = group_of_member
        order = members[np.argsort(group_of_member, kind="stable")]
        if obstacle_map.boundary is not None and ring_is_convex(np.asarray(obstacle_map.boundary, dtype=float)):
            group[owners == len(obstacle_map.obstacle_names()) - 1] = NO_BOUND  # the boundary is the last owner
        start = np.concatenate([[0], np.cumsum(np.bincount(group_of_member, minlength=len(kinds)))])
        return cls(group, start.astype(np.int64), order.astype(np.int64))


@dataclass(frozen=True)
class BoundWorld:
    """The sides the visibility bound sweeps (``planning.geometry.bridged_rings``): the map's, then its
    many-sided rings again with their narrow pockets bridged, which stand in for the original
    ring sides there. ``shrink[s]`` (m) is how much thinner side s's capsule is (half a lid),
    ``group`` the convex groups of ``ConvexGroups.group`` (-1 for the bridged copies), ``rings``
    the block tree over the bridged rings."""

    segs: np.ndarray
    shrink: np.ndarray
    group: np.ndarray
    rings: RingGroups
    plain: np.ndarray  # the sides listed on their own: outside a block, not replaced, not NO_BOUND

    @classmethod
    def of_map(
        cls, obstacle_map: ObstacleMap, segs: np.ndarray, convex: ConvexGroups, rings: RingGroups, r: float
    ) -> BoundWorld:
        """The bound's sides for a map, lids at most ``LID_MAX * r`` long.

        Parameters
        ----------
        obstacle_map : ObstacleMap
            The obstacles (m).
        segs : ndarray, shape (S, 4)
            Its sides (m), ``ObstacleMap.segments``.
        convex : ConvexGroups
            Its convex groups.
        rings : RingGroups
            Its block tree (``RingGroups.of_map``): the bound's too when no ring has a lid.
        r : float
            The bound's radius (m), ``planning.tolerance.bound_radius``.

        Returns
        -------
        BoundWorld
            The sides, their shrink, groups and block tree.
        """
        many = [span for span in polygon_ring_spans(obstacle_map) if span[1] > BLOCK_SIDES]
        sides, shrink, replaced, spans = bridged_sides(segs, many, LID_MAX * r)
        group = np.concatenate([convex.group, np.full(len(sides) - len(segs), -1, dtype=np.int64)])
        if len(sides) > len(segs):
            rings = RingGroups.of_chains(sides, spans)
        plain = np.flatnonzero((rings.block < 0) & ~replaced & (group != NO_BOUND))
        return cls(sides, shrink, group, rings, plain)


@dataclass(frozen=True)
class RingGroups:
    """The sides of many-sided rings (a polygon's exterior or hole of more than
    ``BLOCK_SIDES`` sides: a curved facade, a circle, the mission's blocked regions) as a tree
    of blocks. A leaf holds ``BLOCK_SIDES`` consecutive sides, a parent ``BLOCK_SIDES``
    consecutive children, up to one root per ring; each block is a connected chain.
    ``block[s]`` is side s's leaf (-1: a side of a small ring or the boundary), block k holds
    the sides ``sides[k, 0] .. sides[k, 1] - 1``, lies in the disk ``disk[k] = (cx, cy,
    radius)`` (m) and has the parent ``parent[k]`` (-1: a root); leaves come first. The
    visibility bound takes the coarsest block that is far enough as one cone
    (``planning.search.visibility_bound``), so a vertex pays per block seen, not per side."""

    block: np.ndarray
    sides: np.ndarray
    disk: np.ndarray
    parent: np.ndarray
    box: np.ndarray  # (K, 4): each block's sides' box (xmin, ymin, xmax, ymax), m

    @classmethod
    def of_map(cls, obstacle_map: ObstacleMap) -> RingGroups:
        """The block tree of a map's many-sided rings, in the order of ``ObstacleMap.segments``.

        Parameters
        ----------
        obstacle_map : ObstacleMap
            The obstacles and the optional boundary (m).

        Returns
        -------
        RingGroups
            Leaf of each side; each block's sides, enclosing disk and parent.
        """
        return cls.of_chains(obstacle_map.segments(), [(a, n) for a, n, _ in polygon_ring_spans(obstacle_map)])

    @classmethod
    def of_chains(cls, segs: np.ndarray, rings: list) -> RingGroups:
        """The block tree of the rings given as spans of ``segs`` (each side joining the next):
        those of more than ``BLOCK_SIDES`` sides get blocks; every other side is in none.

        Parameters
        ----------
        segs : ndarray, shape (S, 4)
            The sides (m).
        rings : list of (int, int)
            Each ring's first side and side count, in ascending order.

        Returns
        -------
        RingGroups
            Leaf of each side; each block's sides, enclosing disk and parent.
        """
        block = np.full(len(segs), -1, dtype=np.int64)
        spans: list[tuple[int, int]] = []
        levels = []  # per blocked ring, the ids of its blocks at the current level
        for first, n in rings:
            if n > BLOCK_SIDES:
                ids = []
                for a in range(first, first + n, BLOCK_SIDES):
                    b = min(a + BLOCK_SIDES, first + n)
                    block[a:b] = len(spans)
                    ids.append(len(spans))
                    spans.append((a, b))
                levels.append(ids)
        parent = [-1] * len(spans)
        while levels:
            upper = []
            for ids in levels:
                if len(ids) == 1:
                    continue  # the ring's root
                up = []
                for i in range(0, len(ids), BLOCK_SIDES):
                    children = ids[i : i + BLOCK_SIDES]
                    for c in children:
                        parent[c] = len(spans)
                    up.append(len(spans))
                    spans.append((spans[children[0]][0], spans[children[-1]][1]))
                    parent.append(-1)
                upper.append(up)
            levels = upper
        sides = np.array(spans, dtype=np.int64).reshape(-1, 2)
        box = range_boxes(segs, sides[:, 0], sides[:, 1]) if len(sides) else np.zeros((0, 4))
        return cls(block, sides, _block_disks(segs, sides, box), np.array(parent, dtype=np.int64), box)


def polygon_ring_spans(obstacle_map: ObstacleMap) -> list[tuple[int, int, bool]]:
    """Each polygon ring's sides in ``ObstacleMap.segments`` (``ObstacleMap.polygon_rings``):
    first side, side count and whether the obstacle lies left of them (an exterior ring
    counter-clockwise, a hole clockwise).

    Parameters
    ----------
    obstacle_map : ObstacleMap
        The obstacles (m).

    Returns
    -------
    list of (int, int, bool)
        One entry per exterior and hole, in the order of the sides.
    """
    rings = obstacle_map.polygon_rings()
    if len(rings) == 0:
        return []
    segs = obstacle_map.segments()
    total = np.concatenate([[0.0], np.cumsum(segs[:, 0] * segs[:, 3] - segs[:, 2] * segs[:, 1])])
    area2 = total[rings[:, 0] + rings[:, 1]] - total[rings[:, 0]]  # twice each ring's signed area
    return [(int(a), int(n), bool((s > 0.0) == bool(ext))) for (a, n, ext), s in zip(rings.tolist(), area2)]


def _block_disks(segs: np.ndarray, sides: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Each block's enclosing disk (cx, cy, radius), m: its corners' box (``box``) centre and
    farthest corner (in numpy over all blocks at once: a map of 10^4 sides has thousands of blocks)."""
    if len(sides) == 0:
        return np.zeros((0, 3))
    a, b = sides[:, 0], sides[:, 1]
    cx, cy = 0.5 * (box[:, 0] + box[:, 2]), 0.5 * (box[:, 1] + box[:, 3])
    counts = b - a
    owner = np.repeat(np.arange(len(sides)), counts)  # each block's sides, block by block
    side = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts) + np.repeat(a, counts)
    far = np.maximum(
        np.hypot(segs[side, 0] - cx[owner], segs[side, 1] - cy[owner]),
        np.hypot(segs[side, 2] - cx[owner], segs[side, 3] - cy[owner]),
    )
    radius = np.maximum.reduceat(far, np.cumsum(counts) - counts)
    return np.column_stack([cx, cy, radius])


def usable_interest_points(
    obstacle_map: ObstacleMap, rho: float, sides: CellIndex, edges: CellIndex, rings: RingGroups
) -> tuple[np.ndarray, int]:
    """The eq. (13) points worth a vertex, and how many candidates there were.

    Parameters
    ----------
    obstacle_map : ObstacleMap
        The obstacles and the optional boundary (m).
    rho : float
        The safety distance rho (m).
    sides : CellIndex
        The side index (``side_index``).
    edges : CellIndex
        The same sides with many-sided rings by block (``edge_sources``, or ``sides`` when
        there is no ring): a point far from a block's box tests none of its sides.
    rings : RingGroups
        The blocks.

    Returns
    -------
    points : ndarray, shape (K, 2)
        The eq. (13) points at >= rho from every side and inside the boundary (m).
    candidates : int
        How many eq. (13) points there were before dropping.
    """
    segs = obstacle_map.segments()
    pts = interest_points(segs, rho)
    n = len(pts)
    if n == 0:
        return pts, 0
    rounded = np.ascontiguousarray(np.round(pts, _DEDUP_DECIMALS)) + 0.0  # + 0.0: -0.0 becomes 0.0
    _, first = np.unique(rounded.view(np.complex128).ravel(), return_index=True)  # a row as one value: fast
    pts = pts[np.sort(first)]
    keep = points_clear(np.ascontiguousarray(pts), segs, edges, rings.sides, rings.box, clearance_floor(rho))
    pts = pts[keep]
    pts = pts[obstacle_map.inside_boundary(pts)]
    return pts[~buried(obstacle_map, pts, sides=sides)], n


def side_index(segs: np.ndarray, places: np.ndarray, rho: float) -> CellIndex:
    """The uniform grid of the sides (S, 4) over them and ``places`` ((K, 2) points, m) with
    2 rho to spare, each side listed in every cell its rho-capsule may reach: grown a little
    past rho, so that border cases fall inside, never outside, a cell's list (eq. 9's kernel,
    ``admissible_edges.edge_blocked``, relies on it).

    Parameters
    ----------
    segs : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    places : ndarray, shape (K, 2)
        Points the grid must cover too (start, goal, vertices), m.
    rho : float
        The safety distance rho (m).

    Returns
    -------
    CellIndex
        The grid and its per-cell side lists.
    """
    xs = np.concatenate([segs[:, [0, 2]].ravel(), places[:, 0]])
    ys = np.concatenate([segs[:, [1, 3]].ravel(), places[:, 1]])
    pad = 2.0 * rho
    geometry = GridGeometry.covering(xs.min() - pad, ys.min() - pad, xs.max() + pad, ys.max() + pad, len(segs))
    return CellIndex.of_segments(geometry, segs, cell_reach(rho, geometry.cell))


def build_interest_graph(obstacle_map: ObstacleMap, start, goal, rho: float) -> InterestGraph:
    """Vertices and spatial indexes for one planning problem (start and goal already checked).

    Parameters
    ----------
    obstacle_map : ObstacleMap
        The obstacles and the optional boundary (m).
    start, goal : tuple of float
        A and B (m).
    rho : float
        The safety distance rho (m).

    Returns
    -------
    InterestGraph
        Vertices (A, B, the interest points), their index, the side index and the groups.
    """
    segs = np.ascontiguousarray(obstacle_map.segments(), dtype=np.float64)
    ends = np.array([start, goal], dtype=float)
    sides = side_index(segs, ends, rho)
    convex, rings = ConvexGroups.of_map(obstacle_map), RingGroups.of_map(obstacle_map)
    edges = (
        edge_sources(sides.geometry, segs, rings, cell_reach(rho, sides.geometry.cell)) if len(rings.sides) else sides
    )
    pts, candidates = usable_interest_points(obstacle_map, rho, sides, edges, rings)
    points = np.ascontiguousarray(np.vstack([ends, pts]))
    bound = BoundWorld.of_map(obstacle_map, segs, convex, rings, bound_radius(clearance_floor(rho)))
    vertices = CellIndex.of_points(sides.geometry, points)
    return InterestGraph(
        points,
        segs,
        rho,
        candidates,
        sides,
        vertices,
        convex,
        rings,
        bound,
        bound_sources(sides.geometry, bound),
        edges,
        SubCellIndex.of_points(sides.geometry, points, vertices),
        Shadows.of_map(obstacle_map, clearance_floor(rho)),
    )


def bound_sources(geometry: GridGeometry, bound: BoundWorld) -> CellIndex:
    """What the visibility bound sweeps, by cell: each of ``bound.plain`` (rectangles, small
    polygons, a non-convex boundary, small bridged rings) by its box as item ``s``, each leaf
    block of the bridged rings by its disk's box as item ``S + k`` (S: ``len(bound.segs)``); a
    convex boundary's sides bound nothing and are left out.

    Parameters
    ----------
    geometry : GridGeometry
        The side index's grid.
    bound : BoundWorld
        The bound's sides and block tree.

    Returns
    -------
    CellIndex
        The grid and its per-cell source lists.
    """
    return _sides_and_leaves(geometry, bound.segs, bound.plain, bound.rings, 0.0)


def edge_sources(geometry: GridGeometry, segs: np.ndarray, rings: RingGroups, reach: float) -> CellIndex:
    """What the eq. (9) test walks (``planning.interest_points.admissible_edges.edge_blocked``), by cell: each
    side outside a block by its box grown by ``reach`` as item ``s``, each leaf block of a
    many-sided ring by its disk's box grown by ``reach`` as item ``S + k`` (its sides lie in the
    disk, so the box covers theirs): an edge along a ring looks at a block's disk first and at
    its sides only when the disk comes near.

    Parameters
    ----------
    geometry : GridGeometry
        The side index's grid.
    segs : ndarray, shape (S, 4)
        Obstacle sides, rows ``x1, y1, x2, y2`` (m).
    rings : RingGroups
        The block tree of many-sided rings.
    reach : float
        How far past a side (or a block's disk) it is listed (m), ``planning.tolerance.cell_reach``.

    Returns
    -------
    CellIndex
        The grid and its per-cell lists.
    """
    return _sides_and_leaves(geometry, segs, np.flatnonzero(rings.block < 0), rings, reach)


def _sides_and_leaves(
    geometry: GridGeometry, segs: np.ndarray, plain: np.ndarray, rings: RingGroups, grow: float
) -> CellIndex:
    """The sides ``plain`` by their boxes as items ``s`` and every leaf block by its disk's box
    as item ``S + k``, all grown by ``grow`` (m)."""
    leaves = np.arange(rings.block.max() + 1 if len(rings.block) else 0)  # leaves come first
    d = rings.disk[leaves]
    r = d[:, 2] + grow
    leaf_boxes = np.column_stack([d[:, 0] - r, d[:, 1] - r, d[:, 0] + r, d[:, 1] + r])
    index = CellIndex.of_boxes(geometry, np.vstack([segment_boxes(segs[plain], grow), leaf_boxes]).reshape(-1, 4))
    ids = np.concatenate([plain, len(segs) + leaves]).astype(np.int64)
    return CellIndex(geometry, index.start, ids[index.items] if len(ids) else index.items)
