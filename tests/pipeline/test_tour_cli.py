"""``uavplan plan`` with several destinations, as a user runs it: JSON, exports, plots, errors."""

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from uavplan.mapping.geodesy import LocalFrame
from uavplan.mapping.geojson import footprints_from_geojson
from uavplan.mapping.world_file import parse_world
from uavplan.pipeline.cli import main
from uavplan.planning.tolerance import RHO_RTOL

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "data" / "worlds" / "paper19_to_5000_5000.json"
MAP = ROOT / "data" / "maps" / "helsinki_centre_buildings.geojson"
GOALS = [[1000, 3000], {"x": 4000, "y": 1000, "name": "depot"}, [2500, 2500], [5000, 5000]]


def tour_file(tmp_path, goals=GOALS, **extra) -> Path:
    world = json.loads(PAPER.read_text())
    world.pop("goal")
    world.update(goals=goals, **extra)
    f = tmp_path / "tour.json"
    f.write_text(json.dumps(world))
    return f


def path_length(path) -> float:
    p = np.asarray(path, dtype=float)
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


def geos_clearance(world_file: Path, path) -> float:
    """The path's GEOS distance to every obstacle of the parsed world (sides and areas)."""
    m = parse_world(json.loads(world_file.read_text()), str(world_file)).obstacle_map
    line = shapely.LineString(path)
    geoms = [shapely.LineString([s[:2], s[2:]]) for s in m.segments()] + list(m.obstacle_geometries())
    return min(line.distance(g) for g in geoms)


def test_a_tour_visits_every_destination_in_the_shortest_order(tmp_path, capsys):
    f = tour_file(tmp_path)
    assert main(["plan", str(f), "--return-home", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert sorted(out["order"]) == [0, 1, 2, 3] and out["order_names"][out["order"].index(1)] == "depot"
    assert out["path"][0] == [10.0, 50.0] and out["path"][-1] == [10.0, 50.0]
    assert geos_clearance(f, out["path"]) >= 10.0 * (1 - RHO_RTOL) - 1e-9
    assert out["tour_length_m"] == pytest.approx(path_length(out["path"]), rel=1e-12)
    assert out["tour_length_m"] == pytest.approx(sum(leg["length_m"] for leg in out["legs"]), rel=1e-12)
    # the legs join start, the destinations in order, and home
    points = [[10.0, 50.0]] + [out["destinations"][k]["point"] for k in out["order"]] + [[10.0, 50.0]]
    assert [leg["path"][0] for leg in out["legs"]] == points[:-1]
    assert [leg["path"][-1] for leg in out["legs"]] == points[1:]
    for leg in out["legs"]:
        assert leg["length_m"] == pytest.approx(path_length(leg["path"]), rel=1e-12)
    # no other order is shorter: each pair planned on its own (the single-goal command), every order tried
    pts = [[10.0, 50.0]] + [d["point"] for d in out["destinations"]]
    legs = {}
    for a, b in itertools.combinations(range(len(pts)), 2):
        world = json.loads(PAPER.read_text())
        world.update(start=pts[a], goal=pts[b])
        g = tmp_path / "pair.json"
        g.write_text(json.dumps(world))
        assert main(["plan", str(g), "--json"]) == 0
        legs[a, b] = legs[b, a] = json.loads(capsys.readouterr().out)["length_m"]
    best = min(sum(legs[u, v] for u, v in zip((0, *o, 0), (*o, 0))) for o in itertools.permutations((1, 2, 3, 4)))
    assert out["tour_length_m"] == pytest.approx(best, rel=1e-9)


def test_an_exact_tour_reports_the_lengths_it_flies(tmp_path, capsys):
    f = tour_file(tmp_path)
    assert main(["plan", str(f), "--method", "exact", "--return-home", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tour_length_m"] == pytest.approx(path_length(out["path"]), rel=1e-12)  # the polylines flown
    assert out["tour_length_m"] == pytest.approx(sum(leg["length_m"] for leg in out["legs"]), rel=1e-12)
    assert geos_clearance(f, out["path"]) >= 10.0 * (1 - RHO_RTOL) - 1e-9
    assert main(["plan", str(f), "--return-home", "--json"]) == 0
    assert out["tour_length_m"] <= json.loads(capsys.readouterr().out)["tour_length_m"]  # never longer


def test_given_order_and_text_output(tmp_path, capsys):
    f = tour_file(tmp_path)
    assert main(["plan", str(f), "--order", "given", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["order"] == [0, 1, 2, 3] and out["order_method"] == "given"
    png = tmp_path / "tour.png"
    assert main(["plan", str(f), "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert "tour: start -> " in text and "depot" in text and "Held-Karp" in text
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_battery_leaves_out_what_cannot_fit_and_says_why(tmp_path, capsys):
    f = tour_file(tmp_path)
    assert main(["plan", str(f), "--battery-j", "700000", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["left_out"] and all("battery" in x["reason"] for x in out["left_out"])
    assert {x["index"] for x in out["left_out"]} | set(out["order"]) == {0, 1, 2, 3}
    e = out["energy"]
    assert e["needed_j"] <= 700000 and e["tour_j"] == pytest.approx(80 * path_length(out["path"]))
    last = out["destinations"][out["order"][-1]]["point"]
    assert e["way_home_m"] >= math.dist(last, [10.0, 50.0]) - 1e-6  # the way home is at least straight
    assert main(["plan", str(f), "--battery-j", "1000"]) == 3
    assert "no destination can be visited" in capsys.readouterr().err


@pytest.mark.parametrize(
    "goals, message",
    [
        ([], "no destination"),
        ([[1000, 3000], [2500, 2500], [1000, 3000]], "destination 2 ('goal 2') [1000.0, 3000.0] repeats destination 0"),
        ([[10, 50]], "is the start itself"),
        ([[1000, 3000], {"x": 1, "name": "b"}], "goals[1].y: missing"),
        ([[1000, 3000], {"x": 1, "y": 2, "nme": "b"}], "goals[1].nme: unknown key"),
        ([[1000, 3000], "here"], "goals[1]: expected [x, y]"),
    ],
)
def test_bad_destinations_exit_2_naming_them(tmp_path, capsys, goals, message):
    assert main(["plan", str(tour_file(tmp_path, goals))]) == 2
    assert message in capsys.readouterr().err


def test_a_destination_in_a_building_exits_3_naming_it(tmp_path, capsys):
    world = json.loads(PAPER.read_text())
    inside = world["rectangles"][0]["center"]
    f = tour_file(tmp_path, [[1000, 3000], {"x": inside[0], "y": inside[1], "name": "roof"}])
    assert main(["plan", str(f)]) == 3
    err = capsys.readouterr().err
    assert "destination 1 ('roof')" in err and "is inside rectangles[0]" in err


def test_a_geojson_tour_exports_the_whole_tour(tmp_path, capsys):
    facts = json.loads((ROOT / "data" / "maps" / "helsinki_centre_stats.json").read_text())["start_goal_pairs"]
    start = facts["SW_to_NE"]["start_lonlat"]
    goals = [facts["SW_to_NE"]["goal_lonlat"], [24.9471, 60.1746], [24.9424, 60.1736]]  # 35 m, 71 m from buildings
    files = {k: tmp_path / f"t.{k}" for k in ("plan", "waypoints", "geojson")}
    argv = [
        "plan",
        "--geojson",
        str(MAP),
        "--start",
        ",".join(map(str, start)),
        "--return-home",
        "--json",
        "--export-plan",
        str(files["plan"]),
        "--export-waypoints",
        str(files["waypoints"]),
        "--export-geojson",
        str(files["geojson"]),
    ]
    for g in goals:
        argv += ["--goal", ",".join(map(str, g))]
    code = main(argv)
    captured = capsys.readouterr()
    if code != 0:
        pytest.fail(captured.err)
    out = json.loads(captured.out)
    assert len(out["order"]) == 3 and not out["left_out"]
    frame = LocalFrame(*start)
    fm = footprints_from_geojson(json.loads(MAP.read_text()), frame)
    line = shapely.LineString(out["path"])
    assert min(line.distance(b) for b in fm.obstacle_map.obstacle_geometries()) >= 10.0 * (1 - RHO_RTOL) - 1e-9
    plan = json.loads(files["plan"].read_text())
    assert len(plan["mission"]["items"]) == len(out["path"])  # takeoff + one waypoint per vertex after the first
    gj = json.loads(files["geojson"].read_text())
    points = [f for f in gj["features"] if f["geometry"]["type"] == "Point"]
    assert sorted(p["properties"]["visit"] for p in points) == [1, 2, 3]
    for p in points:
        assert p["geometry"]["coordinates"] == pytest.approx(goals[p["properties"]["index"]], abs=1e-9)
    line_lonlat = next(f for f in gj["features"] if f["geometry"]["type"] == "LineString")
    assert len(line_lonlat["geometry"]["coordinates"]) == len(out["path"])
    assert len(files["waypoints"].read_text().splitlines()) == len(out["path"]) + 2


def test_geojson_duplicate_goals_exit_2(capsys):
    facts = json.loads((ROOT / "data" / "maps" / "helsinki_centre_stats.json").read_text())["start_goal_pairs"]
    s, g = (",".join(map(str, facts["SW_to_NE"][k])) for k in ("start_lonlat", "goal_lonlat"))
    assert main(["plan", "--geojson", str(MAP), "--start", s, "--goal", g, "--goal", g]) == 2
    assert "repeats destination 0" in capsys.readouterr().err


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--battery-j", "-5"], "--battery-j: must be > 0, got -5"),
        (["--battery-j", "1000", "--energy-per-m", "0"], "--energy-per-m: must be > 0, got 0"),
    ],
)
def test_bad_battery_flags_exit_2(tmp_path, capsys, flags, message):
    assert main(["plan", str(tour_file(tmp_path)), *flags]) == 2
    assert message in capsys.readouterr().err


def test_a_destination_beyond_the_supported_range_exits_2_naming_it(tmp_path, capsys):
    world = json.loads(PAPER.read_text())
    world.pop("goal")
    world.pop("bounds")
    world["goals"] = [[1000, 3000], {"x": 3e7, "y": 0, "name": "moon"}]
    f = tmp_path / "far.json"
    f.write_text(json.dumps(world))
    assert main(["plan", str(f)]) == 2
    err = capsys.readouterr().err
    assert "destination 1 ('moon')" in err and "beyond the supported" in err


def test_a_geojson_tour_destination_outside_the_map_exits_2_naming_it(capsys):
    facts = json.loads((ROOT / "data" / "maps" / "helsinki_centre_stats.json").read_text())["start_goal_pairs"]
    s, g = (",".join(map(str, facts["SW_to_NE"][k])) for k in ("start_lonlat", "goal_lonlat"))
    assert main(["plan", "--geojson", str(MAP), "--start", s, "--goal", g, "--goal", "24.99,60.20"]) == 2
    assert "--goal (destination 1): lies outside the footprints' bounding box" in capsys.readouterr().err
