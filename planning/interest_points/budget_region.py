"""The obstacles a path within a length budget can come near: the first search's own, smaller map.

A path from S to G no longer than ``budget_m`` lies in the ellipse ``E = {P : |SP| + |PG| <=
budget_m}`` (its vertices do, and E is convex). So only what lies within ``reach_m`` of E can
touch its search: eq. (9)'s sides within rho of an edge, eq. (13)'s points (rho sqrt 2 from a
side's end) inside E, a side that drops such a point. An obstacle farther off changes nothing a
path within the budget could do, and in a city of 10^5 footprints crossed on a diagonal most
are that far (docs/benchmarks.md, "A city of 10^5 footprints"): the graph is built over the
rest. A side is far when even its nearest point to E is: ``|SP| + |PG|`` grows by at most 2 m a
metre, so along a side A B it is at least ``(f(A) + f(B)) / 2 - |AB|``, and a point within
``reach_m`` of E has ``f <= budget_m + 2 reach_m``. An obstacle is kept whole (its rings are
what containment reads) when any of its sides is near.

A convex boundary is clipped to E's box grown by ``reach_m`` (still convex: the planner's
convex-boundary rule holds, and its side index covers that box, not the whole city's); a
boundary of any other shape is kept as it is. Every side within ``reach_m`` of E is then a true
one, so a path's clearance measured in the region is true when it is less than that; otherwise
the planner measures it again over the whole map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from uavplan.mapping.obstacle_map import ObstacleMap, ring_is_convex

KEEP_SHARE = 0.5
"""Above this share of the sides kept, the smaller map is not worth its own graph: None."""


@dataclass(frozen=True)
class BudgetRegion:
    """The obstacles near the budget's ellipse (and the boundary cut to its box)."""

    obstacle_map: ObstacleMap
    budget_m: float  # the ellipse's |SP| + |PG| (m)
    reach_m: float  # every obstacle left out lies farther than this from the ellipse (m)


def reach_of(rho: float) -> float:
    """How near the ellipse an obstacle must be kept (m): two rho, past the rho sqrt 2 of an
    interest point from its side's end, and a metre over for rounding.

    Parameters
    ----------
    rho : float
        The safety distance (m).

    Returns
    -------
    float
        The reach (m).
    """
    return 2.0 * rho + 1.0


def focal_sums(points: np.ndarray, start, goal) -> np.ndarray:
    """``|SP| + |PG|`` for each point P (m): at most a budget for every point of a path within it.

    Parameters
    ----------
    points : ndarray, shape (N, 2)
        The points (m).
    start, goal : (float, float)
        S and G (m).

    Returns
    -------
    ndarray, shape (N,)
        The sums (m).
    """
    far = np.hypot(points[:, 0] - start[0], points[:, 1] - start[1])
    far += np.hypot(points[:, 0] - goal[0], points[:, 1] - goal[1])
    return far


def budget_region(obstacle_map: ObstacleMap, start, goal, rho: float, budget_m: float) -> BudgetRegion | None:
    """The map a search within ``budget_m`` needs, or None when it would keep most of the sides
    (more than ``KEEP_SHARE``) or the budget is not finite.

    Parameters
    ----------
    obstacle_map : ObstacleMap
        The whole map (m).
    start, goal : (float, float)
        The path's ends, the ellipse's foci (m).
    rho : float
        The safety distance (m).
    budget_m : float
        The longest path the search may return (m).

    Returns
    -------
    BudgetRegion or None
        The smaller map, the budget and the reach.
    """
    segments = obstacle_map.segments()
    if not math.isfinite(budget_m) or len(segments) == 0:
        return None
    reach = reach_of(rho)
    f_a, f_b = focal_sums(segments[:, :2], start, goal), focal_sums(segments[:, 2:], start, goal)
    length = np.hypot(segments[:, 2] - segments[:, 0], segments[:, 3] - segments[:, 1])
    near = (f_a + f_b) / 2.0 - length <= budget_m + 2.0 * reach
    owners = obstacle_map.side_owners()
    n_rect, n_poly = len(obstacle_map.rectangles), len(obstacle_map.polygons)
    keep = np.zeros(n_rect + n_poly + 1, dtype=bool)  # the last slot: the boundary, handled apart
    keep[owners[near]] = True
    kept_sides = keep[owners]
    if obstacle_map.boundary is not None:
        kept_sides[owners == n_rect + n_poly] = False
    if kept_sides.sum() > KEEP_SHARE * len(segments):
        return None
    rectangles = tuple(r for i, r in enumerate(obstacle_map.rectangles) if keep[i])
    polygons = tuple(p for i, p in enumerate(obstacle_map.polygons) if keep[n_rect + i])
    boundary = _clipped_boundary(obstacle_map.boundary, start, goal, budget_m, reach)
    smaller = ObstacleMap(rectangles, polygons, boundary)
    return BudgetRegion(smaller, float(budget_m), reach)


def _clipped_boundary(boundary, start, goal, budget_m: float, reach: float):
    """A convex boundary cut to the ellipse's box grown by ``reach`` (m); any other kept as is."""
    if boundary is None or not ring_is_convex(np.asarray(boundary, dtype=float)):
        return boundary
    (sx, sy), (gx, gy) = start, goal
    a = budget_m / 2.0
    c = math.hypot(gx - sx, gy - sy) / 2.0
    b = math.sqrt(max(a * a - c * c, 0.0))
    theta = math.atan2(gy - sy, gx - sx)
    half_x = math.hypot(a * math.cos(theta), b * math.sin(theta)) + reach
    half_y = math.hypot(a * math.sin(theta), b * math.cos(theta)) + reach
    mx, my = (sx + gx) / 2.0, (sy + gy) / 2.0
    cut = shapely.Polygon(boundary).intersection(shapely.box(mx - half_x, my - half_y, mx + half_x, my + half_y))
    if not isinstance(cut, shapely.Polygon) or cut.is_empty:
        return boundary
    ring = shapely.geometry.polygon.orient(cut, 1.0).exterior.coords[:-1]
    return tuple((float(x), float(y)) for x, y in ring)
