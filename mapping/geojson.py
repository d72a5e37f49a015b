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
    polygonal: list[tuple[int, str, dict]] = []
    for i, feature in enumerate(features):
        fid = _feature_id(feature, i) if isinstance(feature, dict) else f"features[{i}]"
        geometry = feature.get("geometry") if isinstance(feature, dict) else None
        if not isinstance(geometry, dict) or geometry.get("type") not in ("Polygon", "MultiPolygon"):
            kind = geometry.get("type") if isinstance(geometry, dict) else geometry
            skipped.append((i, fid, f"not a Polygon or MultiPolygon ({kind})"))
            continue
        polygonal.append((i, fid, geometry))
    built = regular_polygons([geometry for _, _, geometry in polygonal])
    parsed: list[tuple[int, str, shapely.Geometry]] = []
    for (i, fid, geometry), geom in zip(polygonal, built):
        if geom is None:  # not regular: shapely's own parser, which names what is wrong
            try:
                geom = shapely.geometry.shape(geometry)
            except Exception as e:  # shapely raises several types for bad coordinate arrays
                raise InputError(
                    f"malformed {geometry['type']} coordinates: {e}", source, f"features[{i}] ({fid})"
                ) from None
        parsed.append((i, fid, geom))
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


def regular_polygons(geometries: list[dict]) -> list[shapely.Geometry | None]:
    """GeoJSON Polygon / MultiPolygon geometries built by GEOS all at once (three vectorised
    calls, not one ``shapely.geometry.shape`` per feature, which took most of the loading time
    of a file of 10^5 buildings); None for a geometry that is not regular: any ring not a closed
    list of at least 4 [x, y] pairs, no ring, or no polygon. The caller parses those one by one
    (``shape`` accepts some, such as unclosed rings or [x, y, z], and names what is wrong with the
    rest).

    Parameters
    ----------
    geometries : list of dict
        GeoJSON geometry objects of type Polygon or MultiPolygon.

    Returns
    -------
    list of shapely.Polygon, shapely.MultiPolygon or None
        One per geometry, in order: the same geometry ``shape`` gives, or None.
    """
    rings: list = []  # every ring's coordinate list; then, per ring, its polygon and geometry
    ring_polygon: list[int] = []
    polygon_geometry: list[int] = []
    regular = np.ones(len(geometries), dtype=bool)
    for g, geometry in enumerate(geometries):
        coords = geometry.get("coordinates")
        polygons = [coords] if geometry["type"] == "Polygon" else coords
        if not isinstance(polygons, list) or not polygons:
            regular[g] = False
            continue
        for polygon in polygons:
            if not isinstance(polygon, list) or not polygon or not all(isinstance(r, list) for r in polygon):
                regular[g] = False
                break
            rings.extend(polygon)
            ring_polygon.extend([len(polygon_geometry)] * len(polygon))
            polygon_geometry.append(g)
    sizes = np.array([len(ring) for ring in rings], dtype=np.int64)
    flat = [xy for ring in rings for xy in ring]
    xy = _numbers(flat)
    one_array = xy.shape == (len(flat), 2)
    if not one_array:  # ragged, [x, y, z] or not numbers: which rings, one at a time
        fine = np.array([_plain_ring(ring) for ring in rings], dtype=bool)
    else:
        first = np.cumsum(sizes) - sizes
        fine = sizes >= 4
        fine[fine] = np.all(xy[first[fine]] == xy[(first + sizes - 1)[fine]], axis=1)  # closed
    poly_of_ring = np.array(ring_polygon, dtype=np.int64)
    geom_of_poly = np.array(polygon_geometry, dtype=np.int64)
    if len(rings):
        regular[geom_of_poly[poly_of_ring[~fine]]] = False
    out: list[shapely.Geometry | None] = [None] * len(geometries)
    keep = regular[geom_of_poly[poly_of_ring]] if len(rings) else np.zeros(0, dtype=bool)
    if not keep.any():
        return out
    if not one_array:
        xy = np.array([c for ring, k in zip(rings, keep) if k for c in ring], dtype=float).reshape(-1, 2)
    else:
        xy = xy[np.repeat(keep, sizes)]
    ring_shapes = np.asarray(shapely.linearrings(xy, indices=np.repeat(np.arange(int(keep.sum())), sizes[keep])))
    polygon_kept = np.unique(poly_of_ring[keep])
    polygons = np.asarray(shapely.polygons(ring_shapes, indices=np.searchsorted(polygon_kept, poly_of_ring[keep])))
    owner = geom_of_poly[polygon_kept]
    multi = np.array([geometries[g]["type"] == "MultiPolygon" for g in owner.tolist()], dtype=bool)
    for g, polygon in zip(owner[~multi].tolist(), polygons[~multi]):
        out[g] = polygon
    if multi.any():
        groups = np.unique(owner[multi])
        parts = np.asarray(shapely.multipolygons(polygons[multi], indices=np.searchsorted(groups, owner[multi])))
        for g, geom in zip(groups.tolist(), parts):
            out[g] = geom
    return out


def _numbers(values: list) -> np.ndarray:
    """``values`` as an array of floats when they are all numbers of one nesting (no strings;
    a boolean among numbers becomes 0 or 1, as in ``shape``, and booleans alone are refused);
    else an empty array."""
    try:
        a = np.array(values)
    except (TypeError, ValueError):  # ragged
        return np.zeros(0)
    return a.astype(float) if a.dtype.kind in "iuf" else np.zeros(0)


def _plain_ring(ring) -> bool:
    """Whether a GeoJSON ring is a closed list of at least 4 [x, y] number pairs."""
    a = _numbers(ring)
    return a.ndim == 2 and a.shape[1] == 2 and a.shape[0] >= 4 and bool(np.all(a[0] == a[-1]))


def polygon_obstacles(parts) -> list[PolygonObstacle]:
    """Footprint polygons' sides as obstacles: each one's exterior and holes, unclosed, their
    coordinates read in one GEOS call.

    Parameters
    ----------
    parts : sequence of shapely.Polygon
        Valid polygons (m).

    Returns
    -------
    list of PolygonObstacle
        One per polygon, in order.
    """
    geoms = np.empty(len(parts), dtype=object)
    geoms[:] = list(parts)
    rings, owner = shapely.get_rings(geoms, return_index=True)  # each exterior, then its holes
    xy, ring_of = shapely.get_coordinates(rings, return_index=True)
    sizes = np.bincount(ring_of, minlength=len(rings))
    points = list(map(tuple, xy.tolist()))
    ends = np.cumsum(sizes).tolist()
    ring_tuples = [tuple(points[end - size : end - 1]) for end, size in zip(ends, sizes.tolist())]  # unclosed
    by_part: list[list[tuple]] = [[] for _ in range(len(parts))]
    for k, ring in zip(owner.tolist(), ring_tuples):
        by_part[k].append(ring)
    return [PolygonObstacle(part_rings[0], tuple(part_rings[1:])) for part_rings in by_part]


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
    parts = [part for fp in footprints for part in fp.parts]
    if model == "rectangles":
        rects = [rect for rect in map(min_rotated_rectangle, parts) if rect is not None]
    else:
        polys = polygon_obstacles(parts)
    obstacles = ObstacleMap(tuple(rects), tuple(polys))
    xmin, ymin, xmax, ymax = obstacles.extent()
    boundary = box_ring(xmin - pad, ymin - pad, xmax + pad, ymax + pad)
    repaired = tuple(fp.fid for fp in footprints if fp.repaired)
    return FootprintMap(
        ObstacleMap(tuple(rects), tuple(polys), boundary), frame, len(footprints), repaired, tuple(skipped)
    )
