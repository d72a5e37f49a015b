"""Building footprints from GeoJSON (WGS84) as obstacles in the local metric frame.

Each building becomes either its polygon's sides, holes included (a courtyard is free space
walled in), or its minimum rotated rectangle (the paper's obstacle model). Invalid geometry is
repaired with GEOS ``make_valid`` and reported by feature id; empty, degenerate and
non-polygonal features are skipped and counted. The planning area is the footprints' bounding
box (optionally padded): outside it nothing is known, so the path keeps rho inside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from uavplan.mapping.errors import InputError
from uavplan.mapping.geodesy import LocalFrame
from uavplan.mapping.obstacle_map import ObstacleMap, PolygonObstacle, box_ring, polygon_parts
from uavplan.mapping.rectangle import Rectangle
from uavplan.mapping.world_file import MAX_OBSTACLES

OBSTACLE_MODELS = ("polygons", "rectangles")


@dataclass(frozen=True)
class FootprintMap:
    """The obstacle map made from a GeoJSON file and what happened to each feature."""

    obstacle_map: ObstacleMap
    frame: LocalFrame
    buildings: int  # features turned into obstacles
    repaired: tuple[str, ...]  # ids of features whose geometry was repaired
    skipped: tuple[tuple[str, str], ...]  # (id, reason)

    def summary(self) -> str:
        """One line for the user: buildings read, rectangles, polygons and sides made, repaired and skipped.

        Returns
        -------
        str
            The line.
        """
        m = self.obstacle_map
        text = (
            f"{self.buildings} buildings -> {len(m.rectangles)} rectangles, {len(m.polygons)} polygons, "
            f"{len(m.segments())} sides; {len(self.repaired)} repaired, {len(self.skipped)} skipped"
        )
        return text


def _feature_id(feature: dict, index: int) -> str:
    props = feature.get("properties") or {}
    fid = feature.get("id", props.get("id"))
    return str(fid) if fid is not None else f"features[{index}]"


def min_rotated_rectangle(poly: shapely.Polygon) -> Rectangle | None:
    """The minimum-area rotated rectangle around ``poly`` (None if it has no area).

    Parameters
    ----------
    poly : shapely.Polygon
        A footprint (m).

    Returns
    -------
    Rectangle or None
        The rectangle; None for a footprint without area.
    """
    env = shapely.oriented_envelope(poly)
    if not isinstance(env, shapely.Polygon) or env.area <= 0:
        return None
    p = np.asarray(env.exterior.coords)[:4]
    u, v = p[1] - p[0], p[2] - p[1]
    center = p.mean(axis=0)
    return Rectangle(
        (float(center[0]), float(center[1])), float(np.hypot(*u)), float(np.hypot(*v)), float(math.atan2(u[1], u[0]))
    )


@dataclass(frozen=True)
class Footprint:
    """One feature's usable footprint, in the local frame (m)."""

    fid: str  # the feature's id, or features[i]
    index: int  # its place in the file's features
    properties: dict  # its GeoJSON properties (tags), {} when it has none
    parts: tuple[shapely.Polygon, ...]  # the polygons with area (a MultiPolygon's parts), valid
    repaired: bool  # the geometry was invalid and GEOS make_valid repaired it


def read_footprints(data, frame: LocalFrame, source: str | None = None):
    """Every Polygon / MultiPolygon feature of a GeoJSON FeatureCollection, projected to the
    local frame and repaired; the features that carry no footprint, with why.

    Parameters
    ----------
    data : dict
        The decoded GeoJSON.
    frame : LocalFrame
        The metric frame to project to.
    source : str, optional
        File name for error messages.

    Returns
    -------
    footprints : list of Footprint
        The usable features, in file order.
    skipped : list of (str, str)
        (id, reason) of each feature left out: not a polygon, empty, non-finite or no area.

    Raises
    ------
    InputError
        Not a FeatureCollection, malformed coordinates, or a coordinate outside WGS84 (named
        by feature).
    """
    if not isinstance(data, dict) or data.get("type") != "FeatureCollection":
        kind = data.get("type") if isinstance(data, dict) else type(data).__name__
        raise InputError(f"expected a GeoJSON FeatureCollection, got {kind!r}", source, "type")
    features = data.get("features")
    if not isinstance(features, list):
        raise InputError("expected a list of features", source, "features")
    if len(features) > MAX_OBSTACLES:
        raise InputError(f"at most {MAX_OBSTACLES:,} (README, Limits), got {len(features):,}", source, "features")

    def project(coords: np.ndarray) -> np.ndarray:
        return np.column_stack(frame.to_local(coords[:, 0], coords[:, 1]))

    # 1. each feature's geometry parsed (errors name the feature); 2. the checks, the projection
    # and validity over all of them at once (one projection call for the whole file)
    skipped: list[tuple[int, str, str]] = []  # (feature index, id, why)
    parsed: list[tuple[int, str, shapely.Geometry]] = []
    for i, feature in enumerate(features):
        fid = _feature_id(feature, i) if isinstance(feature, dict) else f"features[{i}]"
        geometry = feature.get("geometry") if isinstance(feature, dict) else None
        if not isinstance(geometry, dict) or geometry.get("type") not in ("Polygon", "MultiPolygon"):
            kind = geometry.get("type") if isinstance(geometry, dict) else geometry
            skipped.append((i, fid, f"not a Polygon or MultiPolygon ({kind})"))
            continue
        try:
            parsed.append((i, fid, shapely.geometry.shape(geometry)))
        except Exception as e:  # shapely raises several types for bad coordinate arrays
            raise InputError(
                f"malformed {geometry['type']} coordinates: {e}", source, f"features[{i}] ({fid})"
            ) from None
    geoms = np.empty(len(parsed), dtype=object)
    geoms[:] = [g for _, _, g in parsed]
    lonlat, owner = shapely.get_coordinates(geoms, return_index=True)
    usable = ~shapely.is_empty(geoms)
    usable[owner[~np.all(np.isfinite(lonlat), axis=1)]] = False  # a non-finite coordinate: skipped
    bad = ((np.abs(lonlat[:, 0]) > 180) | (np.abs(lonlat[:, 1]) >= 90)) & usable[owner]
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        i, fid, _ = parsed[int(owner[first])]
        lon, lat = lonlat[first]
        raise InputError(
            f"coordinate [{lon:g}, {lat:g}] is not WGS84 lon/lat (longitude in [-180, 180], "
            "latitude in (-90, 90); RFC 7946 order is [lon, lat])",
            source,
            f"features[{i}]" + ("" if fid == f"features[{i}]" else f" ({fid})") + ".geometry",
        )
    local = shapely.transform(geoms[usable], project)
    valid = shapely.is_valid(local)
    found: dict[int, tuple[shapely.Geometry, bool]] = {}
    for k, geom, ok in zip(np.flatnonzero(usable).tolist(), local, valid):
        found[k] = (geom if ok else shapely.make_valid(geom), not ok)
    footprints: list[Footprint] = []
    for k, (i, fid, _) in enumerate(parsed):
        if k not in found:
            skipped.append((i, fid, "empty or non-finite coordinates"))
            continue
        geom, repaired = found[k]
        parts = tuple(p for p in polygon_parts(geom) if p.area > 0.0)
        if not parts:
            skipped.append((i, fid, "degenerate (no area)"))
            continue
        feature = features[i]
        props = feature.get("properties") if isinstance(feature.get("properties"), dict) else {}
        footprints.append(Footprint(fid, i, props, parts, repaired))
    return footprints, [(fid, why) for _, fid, why in sorted(skipped)]  # in file order


def polygon_obstacle(part: shapely.Polygon) -> PolygonObstacle:
    """A footprint polygon's sides as an obstacle: its exterior and holes, unclosed.

    Parameters
    ----------
    part : shapely.Polygon
        A valid polygon (m).

    Returns
    -------
    PolygonObstacle
        The same rings.
    """
    return PolygonObstacle(
        tuple(map(tuple, np.asarray(part.exterior.coords)[:-1].tolist())),
        tuple(tuple(map(tuple, np.asarray(h.coords)[:-1].tolist())) for h in part.interiors),
    )


def footprints_from_geojson(
    data, frame: LocalFrame, *, model: str = "polygons", pad: float = 0.0, source: str | None = None
) -> FootprintMap:
    """Obstacles from a GeoJSON FeatureCollection of Polygon / MultiPolygon footprints.

    Parameters
    ----------
    data : dict
        The decoded GeoJSON.
    frame : LocalFrame
        The metric frame the obstacles are expressed in (origin: the mission's start).
    model : {"polygons", "rectangles"}
        Polygon sides (holes included), or each polygon's minimum rotated rectangle.
    pad : float
        Metres added on every side of the footprints' bounding box to make the planning area.
    source : str, optional
        File name for error messages.

    Returns
    -------
    FootprintMap
        The obstacle map, the frame, and which features were repaired or skipped (and why).

    Raises
    ------
    InputError
        Not a FeatureCollection, a malformed feature, or no usable footprint at all.
    """
    if model not in OBSTACLE_MODELS:
        raise InputError(f"must be one of {', '.join(OBSTACLE_MODELS)}, got {model!r}", source, "--as")
    if not (math.isfinite(pad) and pad >= 0):
        raise InputError(f"must be a finite number >= 0, got {pad!r}", source, "--pad")
    footprints, skipped = read_footprints(data, frame, source)
    if not footprints:
        raise InputError(f"no usable building footprint among {len(data['features'])} features", source, "features")
    rects: list[Rectangle] = []
    polys: list[PolygonObstacle] = []
    for fp in footprints:
        for part in fp.parts:
            if model == "rectangles":
                rect = min_rotated_rectangle(part)
                if rect is not None:
                    rects.append(rect)
            else:
                polys.append(polygon_obstacle(part))
    obstacles = ObstacleMap(tuple(rects), tuple(polys))
    xmin, ymin, xmax, ymax = obstacles.extent()
    boundary = box_ring(xmin - pad, ymin - pad, xmax + pad, ymax + pad)
    repaired = tuple(fp.fid for fp in footprints if fp.repaired)
    return FootprintMap(
        ObstacleMap(tuple(rects), tuple(polys), boundary), frame, len(footprints), repaired, tuple(skipped)
    )
