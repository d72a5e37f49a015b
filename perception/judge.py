"""Judging a capture against the ground truth (evaluation only: the extractor never calls it).

Two numbers say how much of what the camera sees the map certifies (docs/ARCHITECTURE.md,
"Perception"):

- the *line-of-sight bound*: the part of the horizon disk a 2-D observer at the UAV could
  see if every building, tall or low, blocked the view and was never free itself. No
  extractor that reads only ground pixels can certify more of the tall-building world than
  that (low buildings it may see over, so a ratio above 1 is possible);
- ``certified_over_visible``: the area the extraction certifies free over that bound.

The bound is computed with shapely, independently of the camera model: ``rays`` segments
from the UAV to the horizon, each cut at its first building, joined into a polygon. With
3600 rays the polygon's chords differ from the true visibility region by under 0.1 % of its
area at a 150 m horizon (the gap between rays is 0.26 m there).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry.base import BaseGeometry

LOS_RAYS = 3600


def line_of_sight_bound(footprints, center, horizon_m: float, rays: int = LOS_RAYS) -> BaseGeometry:
    """The region of the horizon disk (m) visible from ``center`` over 2-D ``footprints``
    (shapely polygons), every footprint an occluder and never itself visible.

    Parameters
    ----------
    footprints : sequence of shapely.Polygon
        Every building's footprint, tall or low (m).
    center : tuple of float
        The view's centre (x, y), m.
    horizon_m : float
        The disk's radius (m).
    rays : int
        Rays cast over the full turn.

    Returns
    -------
    shapely.Polygon
        The visible region (m).
    """
    cx, cy = float(center[0]), float(center[1])
    angles = np.arange(rays) * (2 * math.pi / rays)
    ends = np.column_stack([cx + horizon_m * np.cos(angles), cy + horizon_m * np.sin(angles)])
    reach = np.full(rays, float(horizon_m))
    blocking = shapely.union_all(list(footprints)) if len(footprints) else shapely.Polygon()
    if not blocking.is_empty:
        if blocking.contains(shapely.Point(cx, cy)):
            return shapely.Polygon()
        segments = shapely.linestrings(np.stack([np.broadcast_to([cx, cy], ends.shape), ends], axis=1))
        hits = np.asarray(shapely.intersection(segments, blocking))
        hit = ~shapely.is_empty(hits)
        reach[hit] = shapely.distance(shapely.Point(cx, cy), hits[hit])
    pts = np.column_stack([cx + reach * np.cos(angles), cy + reach * np.sin(angles)])
    poly = shapely.Polygon(pts)
    return poly if poly.is_valid else shapely.make_valid(poly)


def coverage(free: BaseGeometry, visible: BaseGeometry, disk: BaseGeometry) -> dict:
    """``visible_share`` (bound / disk) and ``certified_over_visible`` (certified / bound).

    Parameters
    ----------
    free : shapely.Geometry
        The certified free region (m).
    visible : shapely.Geometry
        The line-of-sight bound (m).
    disk : shapely.Geometry
        The horizon disk (m).

    Returns
    -------
    dict
        ``visible_share``, ``certified_over_visible``, ``certified_share``.
    """
    certified = free.intersection(disk).area
    return {
        "visible_share": visible.area / disk.area,
        "certified_over_visible": certified / visible.area if visible.area > 0 else None,
        "certified_share": certified / disk.area,
    }


def judge_poses(footprints, start, target, count: int = 3, clearance_m: float = 3.0) -> list[tuple[float, float]]:
    """Up to ``count`` poses to judge a scenario's perception at: the start, then points spread
    along the straight line to the target (a mission's first views), each at least
    ``clearance_m`` from every footprint (a pose over a building sees nothing to compare).

    Parameters
    ----------
    footprints : sequence of shapely.Polygon
        Every building's footprint (m).
    start, target : tuple of float
        The scenario's start and target (m).
    count : int
        The most poses.
    clearance_m : float
        The least distance from a footprint (m).

    Returns
    -------
    list of tuple of float
        The poses (m).
    """
    blocking = shapely.union_all(list(footprints)) if len(footprints) else shapely.Polygon()
    s, t = np.asarray(start, dtype=float), np.asarray(target, dtype=float)
    out = []
    for f in np.linspace(0.0, 1.0, count + 2)[:-1]:
        p = s + f * (t - s)
        if blocking.is_empty or blocking.distance(shapely.Point(p)) > clearance_m:
            out.append((float(p[0]), float(p[1])))
    return out[:count]


def pose_uncertainty_bound(
    visible: BaseGeometry, center, heading_rad: float, gnss_m: float, steps: int = 25
) -> BaseGeometry:
    """What any sound extractor could certify of ``visible`` when the view may be turned by up
    to ``heading_rad`` about ``center`` and shifted by up to ``gnss_m``: the intersection of
    its turns (sampled at ``steps`` angles, so slightly more than the exact bound) eroded by the
    shift. Certified area over this is the extractor's own tightness, the pose's cost aside.

    Parameters
    ----------
    visible : shapely.Geometry
        The line-of-sight bound (m).
    center : tuple of float
        The view's centre (x, y), m.
    heading_rad : float
        The heading uncertainty (rad, 3 sigma).
    gnss_m : float
        The position uncertainty (m, 3 sigma).
    steps : int
        Turns sampled.

    Returns
    -------
    shapely.Geometry
        The region (m).
    """
    out = visible
    if heading_rad > 0:
        for a in np.linspace(-heading_rad, heading_rad, steps):
            out = out.intersection(shapely.affinity.rotate(visible, a, origin=tuple(center), use_radians=True))
    return out.buffer(-gnss_m) if gnss_m > 0 else out
