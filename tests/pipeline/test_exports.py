"""`uavplan plan --geojson` and its exports, read back the way an autopilot tool would."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from uavplan.mapping.geodesy import LocalFrame
from uavplan.mapping.geojson import footprints_from_geojson
from uavplan.pipeline.cli import main
from uavplan.planning.tolerance import RHO_RTOL

ROOT = Path(__file__).resolve().parents[2]
MAP = ROOT / "data" / "maps" / "helsinki_centre_buildings.geojson"
START, GOAL = "24.9387421,60.1657325", "24.9525366,60.1787688"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("exports")
    files = {"plan": out / "m.plan", "waypoints": out / "m.waypoints", "geojson": out / "m.geojson"}
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(
            [
                "plan",
                "--geojson",
                str(MAP),
                "--start",
                START,
                "--goal",
                GOAL,
                "--algorithm",
                "astar",
                "--json",
                "--altitude",
                "30",
                "--speed",
                "6",
                "--export-plan",
                str(files["plan"]),
                "--export-waypoints",
                str(files["waypoints"]),
                "--export-geojson",
                str(files["geojson"]),
            ]
        )
    assert code == 0
    return json.loads(buf.getvalue()), files


def buildings_sides():
    frame = LocalFrame(*map(float, START.split(",")))
    fm = footprints_from_geojson(json.loads(MAP.read_text()), frame)
    sides = [shapely.LineString([s[:2], s[2:]]) for s in fm.obstacle_map.segments()]
    return frame, shapely.STRtree(sides), sides


def assert_round_trip(lonlat_read, result, rho=10.0):
    """Within 1 cm of the planned path, and every waypoint still >= rho from every wall."""
    frame, tree, sides = buildings_sides()
    xy = np.array([frame.xy(p) for p in lonlat_read])
    assert len(xy) == len(result["path"])
    assert np.max(np.hypot(*(xy - np.array(result["path"])).T)) < 0.01
    for p in xy:
        near = tree.query(shapely.Point(p), predicate="dwithin", distance=2 * rho)
        d = min((sides[i].distance(shapely.Point(p)) for i in near), default=math.inf)
        assert d >= rho * (1 - RHO_RTOL), d
    line = shapely.LineString(xy)
    assert min(sides[i].distance(line) for i in tree.query(line, predicate="dwithin", distance=2 * rho)) >= rho * (
        1 - RHO_RTOL
    )


def test_json_has_lonlat_and_map_counts(exported):
    result, _ = exported
    assert result["path_lonlat"][0] == pytest.approx([24.9387421, 60.1657325], abs=1e-12)
    assert result["path_lonlat"][-1] == pytest.approx([24.9525366, 60.1787688], abs=1e-12)
    assert result["buildings"] == 483 and result["skipped"] == [] and result["obstacles"] == "polygons"
    assert result["min_clearance_m"] >= 10.0 * (1 - RHO_RTOL)


def test_qgc_plan_round_trip(exported):
    result, files = exported
    plan = json.loads(files["plan"].read_text())
    assert plan["fileType"] == "Plan" and plan["mission"]["cruiseSpeed"] == 6.0
    items = plan["mission"]["items"]
    assert [i["command"] for i in items] == [22] + [16] * (len(result["path"]) - 1)
    assert all(i["params"][6] == 30.0 and i["frame"] == 3 for i in items)
    home = plan["mission"]["plannedHomePosition"]
    assert home[:2] == pytest.approx([60.1657325, 24.9387421], abs=1e-12)
    # takeoff over the start, then every later vertex
    assert_round_trip([(i["params"][5], i["params"][4]) for i in items], result)


def test_wpl_round_trip(exported):
    result, files = exported
    lines = files["waypoints"].read_text().splitlines()
    assert lines[0] == "QGC WPL 110"
    rows = [line.split("\t") for line in lines[1:]]
    assert all(len(r) == 12 for r in rows)
    assert rows[0][1] == "1" and rows[0][3] == "16"  # home, current
    assert [r[3] for r in rows[1:]] == ["22"] + ["16"] * (len(result["path"]) - 1)
    assert [int(r[0]) for r in rows] == list(range(len(rows)))
    assert_round_trip([(float(r[9]), float(r[8])) for r in rows[1:]], result)


def test_geojson_export(exported):
    result, files = exported
    gj = json.loads(files["geojson"].read_text())
    line, contour = (f["geometry"] for f in gj["features"])
    assert line["type"] == "LineString" and contour["type"] == "Polygon"
    assert_round_trip(line["coordinates"], result)
    assert shapely.Polygon(contour["coordinates"][0]).covers(shapely.LineString(line["coordinates"]))


def test_rectangles_say_why_there_is_no_path(capsys):
    assert main(["plan", "--geojson", str(MAP), "--start", START, "--goal", GOAL, "--as", "rectangles"]) == 3
    err = capsys.readouterr().err
    assert "every passage toward it is narrower than 2 rho = 20.008 m" in err
    assert "rho 10 m on the ground is 10.0040 m in the local frame" in err


def test_start_near_the_edge_suggests_pad(capsys):
    assert main(["plan", "--geojson", str(MAP), "--start", "24.9352371,60.1785004", "--goal", GOAL]) == 3
    assert "widen it with --pad M" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, message",
    [
        (["--start", "24.9,north", "--goal", GOAL], "--start: expected LON,LAT"),
        (["--start", "200,60", "--goal", GOAL], "--start: longitude must be in"),
        (["--start", "24.90,60.1657325", "--goal", GOAL], "--start: lies outside the footprints' bounding box"),
        (["--start", START, "--goal", GOAL, "--pad", "-3"], "--pad: must be a finite number >= 0"),
        (["--start", START, "--goal", GOAL, "--altitude", "0"], "--altitude: must be in"),
    ],
)
def test_bad_geo_arguments_exit_2(args, message, capsys):
    assert main(["plan", "--geojson", str(MAP), *args]) == 2
    assert message in capsys.readouterr().err


def test_exports_need_an_origin(tmp_path, capsys):
    world = ROOT / "data" / "worlds" / "paper19_to_2500_2500.json"
    assert main(["plan", str(world), "--export-plan", str(tmp_path / "x.plan")]) == 2
    assert "--origin LON,LAT" in capsys.readouterr().err
    assert main(["plan", str(world), "--origin", "2.35,48.85", "--export-plan", str(tmp_path / "x.plan")]) == 0
    assert json.loads((tmp_path / "x.plan").read_text())["mission"]["items"][0]["params"][4] == pytest.approx(
        48.85 + 50 / 111_200, abs=1e-4
    )


def test_geojson_export_rings_follow_rfc_7946():
    """The rho contour's exterior ring is counter-clockwise (RFC 7946), whatever GEOS drew."""
    import shapely

    from uavplan.mapping.geodesy import LocalFrame
    from uavplan.pipeline.exports.autopilot_export import path_geojson

    out = path_geojson([(0.0, 0.0), (100.0, 0.0), (100.0, 80.0)], 10.0, LocalFrame(24.94, 60.17))
    contour = shapely.geometry.shape(out["features"][1]["geometry"])
    assert contour.exterior.is_ccw and not any(h.is_ccw for h in contour.interiors)
