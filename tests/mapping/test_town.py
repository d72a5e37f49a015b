"""A real town as the true world: heights from OpenStreetMap tags, courtyards, the town's index,
and the seeded real-like town (every oracle here is GEOS or a hand-computed value)."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.mapping import InputError
from uavplan.mapping.geodesy import LocalFrame
from uavplan.mapping.obstacle_map import PolygonObstacle
from uavplan.mapping.rectangle import Rectangle
from uavplan.mapping.scenes.real_like_town import ORIGIN_LONLAT, real_like_town
from uavplan.mapping.town import DEFAULT_HEIGHT_M, town_from_geojson
from uavplan.mapping.world import Building, World, prism_mesh

LON, LAT = 24.94, 60.17
FRAME = LocalFrame(LON, LAT)


def lonlat_ring(xy_ring):
    lon, lat = FRAME.to_lonlat(np.array([p[0] for p in xy_ring]), np.array([p[1] for p in xy_ring]))
    pts = [[float(a), float(b)] for a, b in zip(lon, lat)]
    return pts + pts[:1]


def feature(fid, rings, **props):
    return {
        "type": "Feature",
        "id": fid,
        "properties": props,
        "geometry": {"type": "Polygon", "coordinates": [lonlat_ring(r) for r in rings]},
    }


def box(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def town_of(*features, **kw):
    return town_from_geojson({"type": "FeatureCollection", "features": list(features)}, FRAME, **kw)


@pytest.mark.parametrize(
    "props, height, tag",
    [
        ({"height": 12}, 12.0, "height"),
        ({"height": "12"}, 12.0, "height"),
        ({"height": "12.5 m"}, 12.5, "height"),
        ({"height": "12.5m"}, 12.5, "height"),
        ({"height": "40 ft"}, 40 * 0.3048, "height"),
        ({"height": "40'"}, 40 * 0.3048, "height"),
        ({"building:height": "21 metres"}, 21.0, "building:height"),
        ({"building:levels": "4"}, 12.0, "building:levels"),
        ({"building:levels": 2.5}, 7.5, "building:levels"),
        ({"levels": 5}, 15.0, "levels"),
        ({"height": 9, "building:levels": 10}, 9.0, "height"),  # the height wins over the storeys
        ({"height": None, "building:levels": 3}, 9.0, "building:levels"),  # a null tag is no tag
        ({"name": "Kauppatori"}, DEFAULT_HEIGHT_M, "default"),
    ],
)
def test_a_height_is_read_from_the_tags_osm_uses(props, height, tag):
    town = town_of(feature("way/1", [box(0, 0, 20, 20)], **props))
    assert town.world.buildings[0].height == pytest.approx(height)
    assert town.height_from == {tag: 1}


def test_the_defaults_can_be_changed_and_storeys_measured():
    town = town_of(
        feature("way/1", [box(0, 0, 20, 20)]),
        feature("way/2", [box(40, 0, 60, 20)], **{"building:levels": 4}),
        default_height_m=8.0,
        storey_height_m=3.5,
    )
    assert [b.height for b in town.world.buildings] == [8.0, 14.0]


@pytest.mark.parametrize(
    "props, tag, words",
    [
        ({"height": "tall"}, "height", "expected a length"),
        ({"height": "12;15"}, "height", "expected a length"),
        ({"height": "12 parsecs"}, "height", "expected a length"),
        ({"height": True}, "height", "expected a length"),
        ({"height": -3}, "height", "(0, 1000] m"),
        ({"height": 0}, "height", "(0, 1000] m"),
        ({"height": "1500 m"}, "height", "(0, 1000] m"),
        ({"height": float("nan")}, "height", "expected a length"),
        ({"building:levels": "many"}, "building:levels", "a number of storeys"),
        ({"building:levels": "4 m"}, "building:levels", "a number of storeys"),
        ({"building:levels": 400}, "building:levels", "(0, 1000] m"),
    ],
)
def test_a_bad_height_is_refused_naming_the_feature_and_the_tag(props, tag, words):
    good = feature("way/1", [box(0, 0, 20, 20)], height=10)
    with pytest.raises(InputError) as e:
        town_of(good, feature("way/77", [box(40, 0, 60, 20)], **props), source="town.geojson")
    assert f"way/77.properties.{tag}" in str(e.value) and words in str(e.value)
    assert "town.geojson" in str(e.value)


@pytest.mark.parametrize("value", [0, -1, 1001, float("inf"), True])
def test_a_bad_default_height_is_refused(value):
    with pytest.raises(InputError, match="--default-height"):
        town_of(feature("way/1", [box(0, 0, 20, 20)]), default_height_m=value)


def test_courtyards_stay_holes_and_multipolygon_parts_share_their_feature():
    ring = feature("way/ring", [box(0, 0, 100, 80), box(20, 20, 80, 60)], height=20)
    multi = {
        "type": "Feature",
        "id": "relation/9",
        "properties": {"building:levels": 3},
        "geometry": {
            "type": "MultiPolygon",
            "coordinates": [[lonlat_ring(box(200, 0, 220, 20))], [lonlat_ring(box(240, 0, 260, 20))]],
        },
    }
    town = town_of(ring, multi)
    world = town.world
    assert len(world.buildings) == 3 and town.feature_ids == ("way/ring", "relation/9", "relation/9")
    courtyard = world.buildings[0].to_shapely()
    assert len(courtyard.interiors) == 1 and courtyard.area == pytest.approx(100 * 80 - 60 * 40, rel=1e-6)
    assert world.building_at((50, 40)) is None  # in the courtyard: open ground
    assert world.building_at((10, 40)) == 0 and world.building_at((250, 10)) == 2
    # each hole runs clockwise, so the building lies left of every wall, as of the exterior's
    for hole in world.buildings[0].holes():
        assert not shapely.LinearRing(hole).is_ccw
    mesh = prism_mesh(courtyard, 20.0)
    assert mesh.is_watertight and mesh.volume == pytest.approx(courtyard.area * 20.0, rel=1e-9)


def test_a_courtyard_is_written_and_read_back():
    b = Building(PolygonObstacle(tuple(box(0, 0, 50, 50)), (tuple(box(10, 10, 40, 40)),)), 18.0)
    again = World.from_dict(World((b,)).to_dict())
    assert again.buildings[0].to_shapely().equals(b.to_shapely())


def test_bad_holes_are_refused():
    from uavplan.mapping.world import parse_building

    with pytest.raises(InputError, match="holes"):
        parse_building(
            {"polygon": box(0, 0, 10, 10), "holes": [box(5, 5, 20, 20)], "height": 20}, "t.json", "buildings[0]"
        )


@st.composite
def towns(draw):
    n = draw(st.integers(1, 25))
    out = []
    for _ in range(n):
        x, y = draw(st.floats(-300, 300)), draw(st.floats(-300, 300))
        w, h = draw(st.floats(2, 60)), draw(st.floats(2, 60))
        angle = draw(st.floats(0, 3.2))
        height = draw(st.sampled_from([5.0, 14.999, 15.0, 40.0]))
        out.append(Building(Rectangle((x, y), w, h, angle), height))
    return World(tuple(out))


@settings(max_examples=60, deadline=None)
@given(towns(), st.floats(-350, 350), st.floats(-350, 350), st.floats(0, 200))
def test_the_towns_index_finds_what_a_scan_finds(world, x, y, distance):
    p = shapely.Point(x, y)
    scan = [k for k, b in enumerate(world.buildings) if shapely.Polygon(b.outline()).distance(p) <= distance]
    assert list(world.near((x, y), distance)) == scan
    part = world.around((x, y), distance)
    assert part.ids == tuple(scan) and list(part.town_ids()) == scan
    tall = [shapely.Polygon(b.outline()) for b in world.buildings if b.height >= 15.0]
    expected = min((g.distance(p) for g in tall), default=math.inf)
    assert world.distances(15.0, [(x, y)])[0] == pytest.approx(expected, abs=1e-9)
    inside = [k for k, b in enumerate(world.buildings) if shapely.Polygon(b.outline()).covers(p)]
    assert world.building_at((x, y)) == (inside[0] if inside else None)


@settings(max_examples=60, deadline=None)
@given(towns(), st.lists(st.tuples(st.floats(-350, 350), st.floats(-350, 350)), min_size=1, max_size=5))
def test_the_truth_near_a_leg_gives_the_whole_towns_clearance(world, leg):
    tall = [shapely.Polygon(b.outline()) for b in world.buildings if b.height >= 15.0]
    line = shapely.LineString(leg) if len(leg) > 1 else shapely.Point(leg[0])
    part = world.obstacles_near(15.0, leg, 40.0).obstacle_geometries()
    if not tall:
        assert len(part) == 0
        return
    # a flight straying up to 20 m (margin / 2) from the leg: its clearance is the whole town's
    for offset in (0.0, 19.9):
        flight = line.buffer(offset).boundary if offset else line
        whole = min(g.distance(flight) for g in tall)
        assert min(g.distance(flight) for g in part) == pytest.approx(whole, abs=1e-9)


def test_the_real_like_town_has_what_real_files_have():
    town = real_like_town(600, seed=3)
    read = town_from_geojson(town.geojson, LocalFrame(*ORIGIN_LONLAT))
    polys = [b.to_shapely() for b in read.world.buildings]
    assert read.features == town.buildings == 600
    assert len(read.skipped) >= 1 and all(reason == "degenerate (no area)" for _, reason in read.skipped)
    assert len(read.repaired) >= 3  # the bow ties
    assert sum(1 for p in polys if p.interiors) >= 3  # courtyards as holes
    tree = shapely.STRtree(polys)
    a, b = tree.query(polys, predicate="touches")
    shared = [(i, j) for i, j in zip(a, b) if i < j and polys[i].intersection(polys[j]).length > 1.0]
    assert len(shared) >= 50  # party walls: neighbours sharing a side exactly
    slivers = [p for p in polys if p.area > 0 and shapely.minimum_clearance(p) < 1.0 and p.area / p.length < 0.6]
    assert slivers
    assert {"height", "building:levels", "default"} <= set(read.height_from)
    low = sum(1 for b in read.world.buildings if b.height < 15.0)
    assert 0 < low < len(read.world.buildings) / 4
    # the crossings are street, not building
    for xy in town.crossings_xy:
        assert read.world.building_at(xy) is None


@pytest.mark.parametrize("value", ["yes", 1, None])
def test_return_home_must_be_a_boolean(value):
    from uavplan.mapping.scenario import parse_scenario
    from uavplan.pipeline.bundled_worlds import default_scenario

    with pytest.raises(InputError, match=r"return_home.*must be true or false"):
        parse_scenario({**default_scenario(), "return_home": value}, "s.json")
    assert parse_scenario({**default_scenario(), "return_home": True}, "s.json").return_home


def test_the_truth_near_a_leg_keeps_a_building_farther_than_the_nearest_but_nearer_to_the_flight():
    """By hand: the nearest building 5 m south of the leg, another 30 m north. A flight straying
    19.9 m north passes 10.1 m from the northern one and 24.9 m from the southern one, so the
    part must hold both (the nearest distance plus the margin, 5 + 40 m, reaches 30 m)."""
    from uavplan.mapping.world import Building, World

    south = Building(Rectangle((50.0, -15.0), 20.0, 20.0), 30.0)  # top side at y = -5
    north = Building(Rectangle((50.0, 40.0), 20.0, 20.0), 30.0)  # bottom side at y = 30
    part = World((south, north)).obstacles_near(15.0, [(0.0, 0.0), (100.0, 0.0)], 40.0).obstacle_geometries()
    flight = shapely.LineString([(0.0, 19.9), (100.0, 19.9)])
    assert min(g.distance(flight) for g in part) == pytest.approx(10.1)
