"""The generic codec (mapping.codec): each field adjustment a record format needs, checked on
the types that use it, with the JSON the older hand-written pairs wrote kept as it was."""

import json
import math
from dataclasses import dataclass

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.mapping.codec import Codec, always, from_json, is_empty, json_field, to_json
from uavplan.mapping.known_map import KnownMap
from uavplan.mapping.obstacle_map import ObstacleMap, PolygonObstacle
from uavplan.mapping.rectangle import Rectangle
from uavplan.mission.flight import FlightReport
from uavplan.planning.exact.method import Arc, ExactResult
from uavplan.planning.result import PlanResult, PlanStats


def round_trip(obj):
    """Through JSON text, as a log does."""
    return type(obj).from_dict(json.loads(json.dumps(obj.to_dict())))


finite = st.floats(-1e6, 1e6, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(finite, finite, st.floats(0.1, 1e3), st.floats(0.1, 1e3), st.floats(-720, 720))
def test_a_rectangle_is_written_in_the_world_files_form_and_reads_back(x, y, w, h, deg):
    r = Rectangle((x, y), w, h, math.radians(deg))
    d = r.to_dict()
    assert set(d) == {"center", "width", "length", "angle_deg"}  # degrees on file, radians in memory
    assert d["angle_deg"] == pytest.approx(deg, abs=1e-9)
    back = round_trip(r)
    assert np.allclose(back.corners(), r.corners(), atol=1e-6)
    assert Rectangle.from_dict({"center": [x, y], "width": w, "length": h}).angle == 0.0  # default


def test_omitted_fields_are_absent_and_read_back_as_their_default():
    square = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))
    p = PolygonObstacle(square)
    assert p.to_dict() == {"exterior": [list(q) for q in square]}  # no "holes" key
    assert round_trip(p) == p
    m = ObstacleMap((Rectangle((5.0, 5.0), 2.0, 3.0),), (p,))
    assert set(m.to_dict()) == {"rectangles", "polygons"}  # no boundary: no key
    assert round_trip(m) == m
    walled = ObstacleMap((), (PolygonObstacle(square, (((0.2, 0.2), (0.4, 0.2), (0.4, 0.4)),)),), square)
    assert set(walled.to_dict()) == {"rectangles", "polygons", "boundary"}
    assert round_trip(walled) == walled


def test_old_keys_are_read_and_geometry_is_exact():
    free = shapely.Point(0.1, 0.7).buffer(3.3)
    area = shapely.Point(0.1, 0.7).buffer(5.0)
    ev = np.array([[1.23456, 2.0, 0.5]])
    k = KnownMap(free, area, ev)
    d = json.loads(json.dumps(k.to_dict()))
    assert d["evidence"] == [[1.235, 2.0, 0.5]]  # to the millimetre
    back = KnownMap.from_dict(d)
    assert back.free.equals_exact(free, 0.0) and back.area.equals_exact(area, 0.0)
    old = KnownMap.from_dict({"free_wkt": free.wkt, "area_wkt": area.wkt})  # a log before GeoJSON
    assert old.free.equals_exact(free, 1e-9) and old.evidence.shape == (0, 3)


def test_a_flattened_dataclass_sits_beside_the_others():
    stats = PlanStats(10, 8, 1, 5, 40, 3, None)
    r = PlanResult(((0.0, 0.0), (3.0, 4.0)), 5.0, 0.7, 10.0, 10.0, 7.0, "astar", stats)
    d = r.to_dict()
    assert "stats" not in d and d["edges_tested"] == 40 and d["plan_seconds"] is None
    assert round_trip(r) == r


def test_infinity_is_null_where_the_field_says_so_and_refused_elsewhere():
    rep = FlightReport((1.0, 2.0), ((0.0, 0.0), (1.0, 2.0)), 2.2, 0.3, math.inf, False, 1.5)
    assert rep.to_dict()["min_clearance_m"] is None
    assert round_trip(rep).min_clearance_m == math.inf
    with pytest.raises(ValueError, match="JSON has no inf"):
        to_json(math.inf)


def test_derived_extras_are_written_and_ignored_when_read():
    arc = Arc((0.0, 0.0), 10.0, 0.0, 90.0, True)
    seg = ("segment", (10.0, -5.0), (10.0, 0.0))
    res = ExactResult(
        (seg, ("arc", arc)),
        ((10.0, -5.0), (10.0, 0.0), (0.0, 10.0)),
        5 + 5 * math.pi,
        19.2,
        0.01,
        10.0,
        10.0,
        7.0,
        4,
        3,
        None,
    )
    d = json.loads(json.dumps(res.to_dict()))
    assert d["method"] == "exact" and d["arcs"][0]["length_m"] == pytest.approx(5 * math.pi)
    assert d["flight_time_s"] == pytest.approx(19.2 / 7.0)
    assert d["pieces"][0] == {"segment": [[10.0, -5.0], [10.0, 0.0]]}
    assert ExactResult.from_dict(d) == res  # pieces in order, arcs as Arc


@dataclass(frozen=True)
class _Example(Codec):
    a: float = json_field(key="alpha", old_keys=("a_old",))
    b: tuple[int, ...] = json_field(omit=is_empty, default=())
    c: float = json_field(infinite_as_null=True, default=math.inf)
    scratch: object = json_field(omit=always, default=None)


def test_every_adjustment_on_one_type():
    x = _Example(1.5, (), math.inf, scratch=object())
    assert x.to_dict() == {"alpha": 1.5, "c": None}
    assert _Example.from_dict({"a_old": 2.0}) == _Example(2.0)
    assert from_json(_Example, {"alpha": 3.0, "b": [1, 2], "c": 4.0}) == _Example(3.0, (1, 2), 4.0)
    assert from_json(_Example, x) is x  # an object already decoded passes through (replay's re-run outputs)
