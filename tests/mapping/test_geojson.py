"""GeoJSON footprints -> obstacles in the local frame; the Helsinki facts of data/maps/README.md."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from pyproj import Geod

from tests.helpers import assert_safe
from uavplan.mapping import InputError, PlanningProblem
from uavplan.mapping.geodesy import LocalFrame
from uavplan.mapping.geojson import footprints_from_geojson
from uavplan.planning import NoPathError, StartTooCloseError, plan

ROOT = Path(__file__).resolve().parents[2]
HELSINKI = json.loads((ROOT / "data" / "maps" / "helsinki_centre_buildings.geojson").read_text())
STATS = json.loads((ROOT / "data" / "maps" / "helsinki_centre_stats.json").read_text())
PAIRS = STATS["start_goal_pairs"]


@given(st.floats(-179.0, 179.0), st.floats(-80.0, 80.0), st.floats(-5000, 5000), st.floats(-5000, 5000))
def test_frame_round_trip_and_scale(lon, lat, x, y):
    frame = LocalFrame(lon, lat)
    lon2, lat2 = frame.lonlat((x, y))
    x2, y2 = frame.xy((lon2, lat2))
    assert math.hypot(x2 - x, y2 - y) < 1e-6  # far below the 1 cm the exports promise
    # distances agree with the WGS84 geodesic to 1e-4 (the projection's scale error at 5 km);
    # abs 2 mm: PROJ's tmerc takes an origin latitude under about 1e-8 degrees (1.1 mm) as the
    # equator (hypothesis found lat = 7.3e-9 degrees: the origin 0.8 mm from the one asked)
    _, _, geodesic = Geod(ellps="WGS84").inv(lon, lat, lon2, lat2)
    assert math.hypot(x, y) == pytest.approx(geodesic, rel=1e-4, abs=2e-3)


def test_origin_maps_to_zero():
    frame = LocalFrame(24.9387421, 60.1657325)
    assert frame.xy((24.9387421, 60.1657325)) == pytest.approx((0.0, 0.0), abs=1e-9)
    with pytest.raises(InputError, match="origin"):
        LocalFrame(200.0, 10.0)


def feature(coords, fid="way/1", kind="Polygon"):
    return {"type": "Feature", "properties": {"id": fid}, "geometry": {"type": kind, "coordinates": coords}}


def square(lon, lat, d=0.0005):
    return [[lon, lat], [lon + d, lat], [lon + d, lat + d], [lon, lat + d], [lon, lat]]


def test_helsinki_polygons_keep_holes():
    frame = LocalFrame(*PAIRS["SW_to_NE"]["start_lonlat"])
    fm = footprints_from_geojson(HELSINKI, frame)
    assert fm.buildings == STATS["n_buildings"] and not fm.skipped
    with_holes = sum(1 for p in fm.obstacle_map.polygons if p.holes)
    assert with_holes == STATS["n_polygons_with_holes"]
    xmin, ymin, xmax, ymax = fm.obstacle_map.extent()
    # north-south the stats' UTM extent agrees (scale 0.9997); east-west UTM's grid is turned
    # about 1.7 degrees from true north here, which widens its box: compare with the geodesic
    lon0, lat0, lon1, lat1 = STATS["bbox_lonlat"]
    _, _, width = Geod(ellps="WGS84").inv(lon0, (lat0 + lat1) / 2, lon1, (lat0 + lat1) / 2)
    assert xmax - xmin == pytest.approx(width, abs=2.0)
    assert ymax - ymin == pytest.approx(STATS["extent_m"][1], rel=2e-3)


def test_rectangles_cover_their_polygons():
    frame = LocalFrame(*PAIRS["SW_to_NE"]["start_lonlat"])
    polys = footprints_from_geojson(HELSINKI, frame).obstacle_map
    rects = footprints_from_geojson(HELSINKI, frame, model="rectangles").obstacle_map
    assert len(rects.rectangles) == len(polys.polygons)
    for r, p in zip(rects.rectangles, polys.polygons):
        assert shapely.Polygon(r.corners()).buffer(1e-6).covers(shapely.Polygon(p.exterior))


PADS = {"SW_to_NE": 0.0, "NW_to_SE": 20.0}  # the NW start is 3.3 m inside the footprints' box


def test_start_at_the_edge_of_the_known_area_is_refused():
    facts = PAIRS["NW_to_SE"]
    frame = LocalFrame(*facts["start_lonlat"])
    fm = footprints_from_geojson(HELSINKI, frame)
    with pytest.raises(StartTooCloseError, match=r"3\.3\d\d m from boundary"):
        plan(PlanningProblem(fm.obstacle_map, (0.0, 0.0), frame.xy(facts["goal_lonlat"]), 10.0))


@pytest.mark.parametrize("pair", sorted(PAIRS))
def test_helsinki_polygons_have_a_safe_path(pair):
    facts = PAIRS[pair]
    frame = LocalFrame(*facts["start_lonlat"])
    fm = footprints_from_geojson(HELSINKI, frame, pad=PADS[pair])
    problem = PlanningProblem(fm.obstacle_map, (0.0, 0.0), frame.xy(facts["goal_lonlat"]), 10.0)
    assert math.dist(problem.start, problem.goal) == pytest.approx(facts["straight_line_m"], rel=1e-3)
    result = plan(problem, "astar")
    assert_safe(problem, result)
    assert result.length_m > facts["straight_line_m"] * 0.999
    assert plan(problem, "dijkstra").length_m == pytest.approx(result.length_m, rel=1e-9)


@pytest.mark.parametrize("pair", sorted(PAIRS))
def test_helsinki_rectangles_close_the_streets(pair):
    facts = PAIRS[pair]
    frame = LocalFrame(*facts["start_lonlat"])
    fm = footprints_from_geojson(HELSINKI, frame, model="rectangles", pad=PADS[pair])
    problem = PlanningProblem(fm.obstacle_map, (0.0, 0.0), frame.xy(facts["goal_lonlat"]), 10.0)
    with pytest.raises(NoPathError, match="narrower than 2 rho = 20 m"):
        plan(problem, "astar")


def test_invalid_geometry_is_repaired_and_reported():
    bowtie = [[24.0, 60.0], [24.001, 60.001], [24.001, 60.0], [24.0, 60.001], [24.0, 60.0]]
    data = {
        "type": "FeatureCollection",
        "features": [feature([bowtie], "way/7"), feature([square(24.01, 60.0)], "way/8")],
    }
    fm = footprints_from_geojson(data, LocalFrame(24.0, 60.0))
    assert fm.repaired == ("way/7",) and fm.buildings == 2
    assert len(fm.obstacle_map.polygons) == 3  # the bow-tie became two triangles


def test_degenerate_and_other_features_are_skipped_with_a_count():
    # all corners on one point: no area at all (a thin sliver would stay: it is still a wall)
    line = [[24.001, 60.0], [24.001, 60.0], [24.001, 60.0], [24.001, 60.0]]
    data = {
        "type": "FeatureCollection",
        "features": [
            feature([square(24.0, 60.0)]),
            feature([line], "way/2"),
            {"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [24.0, 60.0]}},
            {"type": "Feature", "properties": {"id": "way/4"}, "geometry": None},
        ],
    }
    fm = footprints_from_geojson(data, LocalFrame(24.0, 60.0))
    assert fm.buildings == 1
    assert [i for i, _ in fm.skipped] == ["way/2", "features[2]", "way/4"]
    assert "skipped" in fm.summary() and "3 skipped" in fm.summary()


@pytest.mark.parametrize(
    "data, message",
    [
        ({"type": "Feature"}, "expected a GeoJSON FeatureCollection, got 'Feature'"),
        ({"type": "FeatureCollection", "features": {}}, "features: expected a list"),
        ({"type": "FeatureCollection", "features": []}, "no usable building footprint among 0 features"),
        (
            {"type": "FeatureCollection", "features": [feature([[1, 2, 3]], "way/9")]},
            r"features\[0\] \(way/9\): malformed Polygon",
        ),
    ],
)
def test_bad_geojson_is_named(data, message):
    with pytest.raises(InputError, match=message):
        footprints_from_geojson(data, LocalFrame(24.0, 60.0), source="map.geojson")


def test_courtyard_is_free_but_walled_in():
    outer = square(24.0, 60.0, 0.002)
    hole = [[24.0005, 60.0005], [24.0005, 60.0015], [24.0015, 60.0015], [24.0015, 60.0005], [24.0005, 60.0005]]
    data = {"type": "FeatureCollection", "features": [feature([outer, hole])]}
    frame = LocalFrame(23.999, 60.001)
    fm = footprints_from_geojson(data, frame, pad=100.0)
    inside = frame.xy((24.001, 60.001))
    with pytest.raises(NoPathError):
        plan(PlanningProblem(fm.obstacle_map, (0.0, 0.0), inside, 5.0))
    outside = frame.xy((24.0025, 60.001))
    result = plan(PlanningProblem(fm.obstacle_map, (0.0, 0.0), outside, 5.0))
    assert result.length_m > math.dist((0, 0), outside)


def test_pad_widens_the_area():
    data = {"type": "FeatureCollection", "features": [feature([square(24.0, 60.0)])]}
    a = footprints_from_geojson(data, LocalFrame(24.0, 60.0)).obstacle_map
    b = footprints_from_geojson(data, LocalFrame(24.0, 60.0), pad=50.0).obstacle_map
    ba, bb = np.asarray(a.boundary), np.asarray(b.boundary)
    assert bb[:, 0].min() == pytest.approx(ba[:, 0].min() - 50.0)
    with pytest.raises(InputError, match="--pad"):
        footprints_from_geojson(data, LocalFrame(24.0, 60.0), pad=-1.0)


DEFECTS = ["none", "none", "none", "unclosed", "short", "xyz", "string", "empty ring", "no ring"]


@st.composite
def geojson_polygonal(draw):
    """A GeoJSON Polygon or MultiPolygon of closed rings of 4-8 [x, y] pairs, with at most one
    defect in one ring (or the whole): unclosed, 3 pairs, [x, y, z], a string among the
    numbers, an empty ring, no ring at all."""
    pair = st.lists(st.floats(-100.0, 100.0, allow_nan=False) | st.integers(-100, 100), min_size=2, max_size=2)
    ring = st.lists(pair, min_size=3, max_size=7).map(lambda r: [list(p) for p in r] + [list(r[0])])
    kind = draw(st.sampled_from(["Polygon", "MultiPolygon"]))
    polygons = draw(
        st.lists(st.lists(ring, min_size=1, max_size=3), min_size=1, max_size=1 if kind == "Polygon" else 3)
    )
    defect = draw(st.sampled_from(DEFECTS))
    p = draw(st.integers(0, len(polygons) - 1))
    r = draw(st.integers(0, len(polygons[p]) - 1))
    bad = polygons[p][r]
    if defect == "unclosed":
        polygons[p][r] = bad[:-1] + [[bad[0][0] + 1.0, bad[0][1]]]
    elif defect == "short":
        polygons[p][r] = bad[:3]  # 3 pairs, not closed (a closed 3 would be a line)
    elif defect == "xyz":
        polygons[p][r] = [q + [1.0] for q in bad]
    elif defect == "string":
        polygons[p][r] = [[str(bad[0][0]), bad[0][1]]] + bad[1:]
    elif defect == "empty ring":
        polygons[p][r] = []
    elif defect == "no ring":
        polygons[p] = []
    return {"type": kind, "coordinates": polygons[0] if kind == "Polygon" else polygons}, defect != "none"


@given(st.lists(geojson_polygonal(), max_size=8))
def test_the_vectorised_parser_builds_what_shapely_shape_builds_or_hands_the_geometry_back(drawn):
    """``regular_polygons`` gives each regular geometry exactly as ``shapely.geometry.shape``
    does (type, rings, coordinates), and None for every geometry with a defect (a ring not a
    closed list of >= 4 [x, y] numbers, no ring), which the loader then parses one by one."""
    from uavplan.mapping.geojson import regular_polygons

    geometries = [geometry for geometry, _ in drawn]
    built = regular_polygons(geometries)
    assert len(built) == len(geometries)
    for (geometry, defective), geom in zip(drawn, built):
        assert (geom is None) == defective, geometry
        if geom is not None:
            expected = shapely.geometry.shape(geometry)
            assert geom.geom_type == expected.geom_type
            assert shapely.equals_exact(geom, expected, tolerance=0.0), (geom, expected)
            assert shapely.get_num_interior_rings(geom) == shapely.get_num_interior_rings(expected)


def test_polygon_obstacles_keep_every_ring_unclosed_in_order():
    """All parts at once: each obstacle's exterior and holes are the polygon's own rings, in
    order, without the closing corner (GEOS's coordinates read ring by ring as the reference)."""
    from uavplan.mapping.geojson import polygon_obstacles

    rng = np.random.default_rng(5)
    parts = []
    for k in range(40):
        outer = shapely.box(100.0 * k, 0.0, 100.0 * k + 60.0, 50.0)
        holes = [shapely.box(100.0 * k + 5 + 15 * j, 5.0, 100.0 * k + 12 + 15 * j, 12.0) for j in range(k % 4)]
        part = outer.difference(shapely.union_all(holes)) if holes else outer
        parts.append(shapely.affinity.rotate(part, float(rng.uniform(0, 90)), origin="centroid"))
    obstacles = polygon_obstacles(parts)
    assert len(obstacles) == len(parts)
    for part, obstacle in zip(parts, obstacles):
        assert obstacle.exterior == tuple(map(tuple, np.asarray(part.exterior.coords)[:-1].tolist()))
        assert obstacle.holes == tuple(tuple(map(tuple, np.asarray(h.coords)[:-1].tolist())) for h in part.interiors)
        assert len(obstacle.holes) == len(part.interiors)
