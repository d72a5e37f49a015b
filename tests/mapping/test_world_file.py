"""World files: valid ones load, bad ones fail with the file, the field and the value named."""

import json
import math

import numpy as np
import pytest

from tests.helpers import with_changes
from uavplan.mapping import InputError, ObstacleMap, PlanningProblem, Rectangle, parse_world
from uavplan.pipeline.files import load_world

GOOD = {
    "rho": 10,
    "speed": 7,
    "start": [0, 0],
    "goal": [100, 0],
    "bounds": [-50, -50, 150, 50],
    "rectangles": [{"center": [50, 0], "width": 20, "length": 10, "angle_deg": 90}],
    "polygons": [[[60, 30], [80, 30], [70, 45]]],
}


def bad(**changes):
    return with_changes(GOOD, **changes)


def test_good_world_loads():
    p = parse_world(GOOD, "w.json")
    assert p.rho == 10.0 and p.speed == 7.0 and p.start == (0.0, 0.0)
    r = p.obstacle_map.rectangles[0]
    assert r.angle == pytest.approx(math.pi / 2)
    # angle 90 degrees: the 20 m width now runs north-south
    assert np.ptp(r.corners()[:, 1]) == pytest.approx(20.0)
    assert len(p.obstacle_map.segments()) == 4 + 3 + 4


def test_speed_defaults_and_overrides():
    assert parse_world(bad(speed=KeyError)).speed == 7.0
    p = parse_world(GOOD, rho=3.0, speed=12.0)
    assert (p.rho, p.speed) == (3.0, 12.0)
    with pytest.raises(InputError, match="command line: rho: must be > 0"):
        parse_world(GOOD, rho=-1.0)


@pytest.mark.parametrize(
    "world, message",
    [
        (bad(rho=KeyError), r"w\.json: rho: missing"),
        (bad(rho=0), r"w\.json: rho: must be > 0, got 0"),
        (bad(rho="ten"), r"rho: expected a number, got a string 'ten'"),
        (bad(rho=float("nan")), r"rho: must be finite, got nan"),
        (bad(speed=-7), r"speed: must be > 0"),
        (bad(start=[1]), r"start: expected \[x, y\], got \[1\]"),
        (bad(goal=[0, float("inf")]), r"goal\[1\]: must be finite"),
        (bad(bounds=[10, 0, 0, 10]), r"bounds: needs xmin < xmax"),
        (bad(goal=[500, 0]), r"goal: \[500.0, 0.0\] lies outside bounds"),
        (
            bad(rectangles=[{"center": [0, 0], "width": -2, "length": 1}]),
            r"rectangles\[0\]\.width: must be > 0, got -2",
        ),
        (
            bad(rectangles=[{"center": [0, 0], "width": 2, "length": float("nan")}]),
            r"rectangles\[0\]\.length: must be finite",
        ),
        (bad(rectangles=[{"center": [0, 0], "widht": 2, "length": 1}]), r"rectangles\[0\]\.widht: unknown key"),
        (bad(rectangles=[{"width": 2, "length": 1}]), r"rectangles\[0\]\.center: missing"),
        (bad(rectangles={"center": [0, 0]}), r"rectangles: expected a list, got an object"),
        (bad(polygons=[[[0, 0], [1, 1]]]), r"polygons\[0\]: a polygon needs at least 3 distinct corners"),
        (
            bad(polygons=[[[0, 0], [10, 10], [10, 0], [0, 10]]]),
            r"polygons\[0\]: not a simple polygon: Self-intersection",
        ),
        (bad(obstacles=[]), r"obstacles: unknown key"),
        ([1, 2], r"w\.json: expected a JSON object, got a list"),
    ],
)
def test_bad_worlds_name_the_field(world, message):
    with pytest.raises(InputError, match=message):
        parse_world(world, "w.json")


def test_malformed_json_names_line_and_column(tmp_path):
    f = tmp_path / "broken.json"
    f.write_text('{"rho": 10,\n "start": [0, 0,\n}')
    with pytest.raises(InputError, match=r"broken\.json: malformed JSON at line 3, column 1"):
        load_world(f)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_world(tmp_path / "nope.json")


def test_problem_round_trips_through_dict():
    p = parse_world(GOOD)
    assert PlanningProblem.from_dict(json.loads(json.dumps(p.to_dict()))) == p


def test_rectangle_sides_are_its_outline():
    r = Rectangle((1.0, 2.0), 4.0, 2.0, 0.3)
    sides = r.sides()
    assert np.allclose(sides[:, 2:], np.roll(sides[:, :2], -1, axis=0))
    assert np.allclose(np.hypot(*(sides[:, 2:] - sides[:, :2]).T), [4, 2, 4, 2])
    assert Rectangle.from_dict(r.to_dict()).corners() == pytest.approx(r.corners())


def test_segments_name_their_owners():
    m = parse_world(GOOD).obstacle_map
    names = m.obstacle_names()
    assert [names[i] for i in m.side_owners()] == ["rectangles[0]"] * 4 + ["polygons[0]"] * 3 + ["boundary"] * 4
    assert ObstacleMap().segments().shape == (0, 4)


@pytest.mark.parametrize("turns", [1, 10**9, 10**13, 10**290])
def test_huge_angles_are_reduced_exactly(turns):
    """30 degrees plus whole turns is the rectangle at 30 degrees (math.fmod is exact); the
    naive math.radians(3.6e16) drew another rectangle and a path passed 9.85 m from it."""
    import math

    from uavplan.mapping.world_file import parse_world

    def corners(angle_deg):
        w = parse_world(
            {
                "rho": 10,
                "start": [0, 0],
                "goal": [100, 0],
                "rectangles": [{"center": [50, 0], "width": 20, "length": 5, "angle_deg": angle_deg}],
            }
        )
        return w.obstacle_map.rectangles[0].corners()

    a = 30.0 + 360.0 * turns
    if math.fmod(a, 360.0) != 30.0:  # the float itself is no longer 30 + whole turns: compare with what it is
        expected = corners(math.fmod(a, 360.0))
    else:
        expected = corners(30.0)
    assert abs(corners(a) - expected).max() < 1e-9


@pytest.mark.parametrize(
    "world, field",
    [
        ({"rho": 10, "start": [0, 0], "goal": [1e201, 0]}, "coordinates"),
        ({"rho": 1e-300, "start": [0, 0], "goal": [100, 0]}, "rho"),
        ({"rho": 1e-150, "start": [0, 0], "goal": [1e-148, 0]}, "rho"),
    ],
)
def test_scales_float_arithmetic_cannot_plan_are_refused(world, field):
    """Never a false 'enclosed': a world too large, or rho too small for its extent, is an
    input error naming the field."""
    from uavplan.mapping.errors import InputError
    from uavplan.mapping.world_file import parse_world

    with pytest.raises(InputError, match=field):
        parse_world(world, "w.json")
