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
