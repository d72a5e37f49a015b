"""The mission over a real town (``uavplan mission --geojson``): the bundled Helsinki footprints
with heights from a small test file, and the seeded real-like town. The clearance oracle is
GEOS in UTM zone 35N (pyproj), a projection the product never uses; the labels are GEOS on the
true footprints."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from pyproj import Transformer

from tests.pipeline.test_mission import check_official_views
from uavplan.mapping.scenes.real_like_town import real_like_town
from uavplan.pipeline.cli import main
from uavplan.pipeline.log.replay import replay

ROOT = Path(__file__).resolve().parents[2]
HELSINKI = json.loads((ROOT / "data" / "maps" / "helsinki_centre_buildings.geojson").read_text())
HEIGHTS = json.loads((Path(__file__).parent / "helsinki_heights.json").read_text())
KOTKA = json.loads((ROOT / "data" / "maps" / "kotka_karhula_buildings.geojson").read_text())
NW, SE = "24.9352371,60.1785004", "24.9534176,60.1646128"  # data/maps/helsinki_centre_stats.json
UTM = Transformer.from_crs("EPSG:4326", "EPSG:32635", always_xy=True)
ALTITUDE, RHO = 15.0, 10.0


def tagged(tags: dict) -> dict:
    """Helsinki with ``tags`` merged into the named features' properties."""
    features = [
        {**f, "properties": {**f["properties"], **tags.get(f["properties"]["id"], {})}} for f in HELSINKI["features"]
    ]
    return {**HELSINKI, "features": features}


def oracle_height(props: dict) -> float:
    """The test's own reading of the few tags the height file uses (30 m untagged: the default)."""
    if "height" in props:
        value = props["height"]
        return float(value.removesuffix(" m")) if isinstance(value, str) else float(value)
    if "building:levels" in props:
        return 3.0 * float(props["building:levels"])
    return 30.0


def utm(geom):
    return shapely.transform(geom, lambda c: np.column_stack(UTM.transform(c[:, 0], c[:, 1])))


def tall_footprints_utm(geojson: dict, altitude: float):
    shapes = [
        shapely.geometry.shape(f["geometry"])
        for f in geojson["features"]
        if f.get("geometry") and oracle_height(f["properties"]) >= altitude
    ]
    return shapely.union_all([utm(shapely.make_valid(g)) for g in shapes])


def check_flown(flown, tracks, start_text: str, target_text: str, geojson: dict, summary: dict) -> None:
    """The flight, checked in UTM 35N: a kilometre and more, ended at the target, rho from every
    tall footprint, and the clearance the mission reported is that one."""
    start, target = (utm(shapely.Point(*map(float, p.split(",")))) for p in (start_text, target_text))
    assert start.distance(target) > 1000  # a kilometre and more, in UTM
    ends = [shapely.Point(f["geometry"]["coordinates"][-1]) for f in tracks]
    assert utm(ends[-1]).distance(target) < RHO  # it ended at the target
    gap = tall_footprints_utm(geojson, ALTITUDE).distance(flown)
    assert gap >= RHO * (1 - 1e-3), gap  # UTM's scale differs from the local frame's by < 1e-3
    assert gap == pytest.approx(summary["min_clearance_m"], rel=2e-3)


def test_a_mission_across_kotka_is_reached_and_keeps_rho(tmp_path, capsys):
    """Karhula, Kotka: 2171 real footprints (OpenStreetMap), ten with storeys, the rest the 30 m
    default; a street to a point 1.15 km away."""
    start, target = "26.9349550,60.5221887", "26.9474269,60.5304801"
    exported = tmp_path / "k.geojson"
    argv = ["mission", "--geojson", "bundled:maps/kotka_karhula_buildings.geojson", "--start", start]
    argv += ["--target", target, "--log", str(tmp_path / "k.mcap"), "--export-geojson", str(exported), "--json"]
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["outcome"] == "reached"
    assert summary["mission_s"] / summary["wall_s"] > 1  # the benchmark measures how much (bench towns)
    tracks = [f for f in json.loads(exported.read_text())["features"] if f["properties"]["name"] == "flown"]
    flown = utm(shapely.MultiLineString([f["geometry"]["coordinates"] for f in tracks]))
    check_flown(flown, tracks, start, target, KOTKA, summary)


@pytest.fixture(scope="module")
def helsinki_flight(tmp_path_factory):
    folder = tmp_path_factory.mktemp("helsinki")
    town = folder / "helsinki.geojson"
    town.write_text(json.dumps(tagged(HEIGHTS["tags"])))
    log, exported = folder / "m.mcap", folder / "m.geojson"
    argv = ["mission", "--geojson", str(town), "--start", NW, "--target", SE, "--battery", "1000000"]
    argv += ["--log", str(log), "--export-geojson", str(exported), "--json"]
    return argv, log, exported, town


def test_a_mission_across_helsinki_is_reached_and_keeps_rho_from_every_tall_building(helsinki_flight, capsys):
    argv, log, exported, town = helsinki_flight
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["outcome"] == "reached"
    out = json.loads(exported.read_text())
    tracks = [f for f in out["features"] if f["properties"]["name"] == "flown"]
    flown = utm(shapely.MultiLineString([f["geometry"]["coordinates"] for f in tracks]))
    check_flown(flown, tracks, NW, SE, json.loads(town.read_text()), summary)
    # the low ones (8 m) are flown over, never avoided: they are not in the mission's clearance
    low = shapely.union_all(
        [
            utm(shapely.geometry.shape(f["geometry"]))
            for f in json.loads(town.read_text())["features"]
            if oracle_height(f["properties"]) < ALTITUDE
        ]
    )
    assert not low.is_empty
    # GeoJSON per RFC 7946: lon/lat, exteriors counter-clockwise, holes clockwise
    for f in out["features"]:
        geom = shapely.geometry.shape(f["geometry"])
        lon, lat = shapely.get_coordinates(geom).T
        assert np.all((24.9 < lon) & (lon < 25.0) & (60.1 < lat) & (lat < 60.2))
        for poly in getattr(geom, "geoms", [geom]):
            if isinstance(poly, shapely.Polygon):
                assert poly.exterior.is_ccw and not any(h.is_ccw for h in poly.interiors)
    kinds = {f["properties"]["name"] for f in out["features"]}
    assert {"certified free", "flown", "temporary target", "start", "target"} <= kinds
    assert math.isfinite(summary["wall_s"]) and summary["stage_seconds"]["capture"] > 0


def test_the_helsinki_log_opens_on_the_map_and_replays(helsinki_flight):
    argv, log, _, _ = helsinki_flight
    if not log.exists():
        pytest.fail("the mission test above writes the log")
    check_official_views(log)  # /uav/fix, /map/geojson and the scene as Foxglove's own types
    from tests.pipeline.test_mission import decoded_views

    fixes = [m for t, _, m in decoded_views(log) if t == "/uav/fix"]
    assert fixes and all(60.16 < m.latitude < 60.18 and 24.93 < m.longitude < 24.96 for m in fixes)
    rows, ending = replay(log, iteration=3)
    assert rows and all(r.match for r in rows) and ending == "the log is complete"


@pytest.mark.parametrize("kind", sorted(HEIGHTS["malformed"]))
def test_a_malformed_height_exits_2_naming_the_feature_and_the_tag(kind, tmp_path, capsys):
    town = tmp_path / "t.geojson"
    town.write_text(json.dumps(tagged({kind: HEIGHTS["malformed"][kind]})))
    log = tmp_path / "m.mcap"
    assert main(["mission", "--geojson", str(town), "--start", NW, "--target", SE, "--log", str(log)]) == 2
    err = capsys.readouterr().err
    tag = next(iter(HEIGHTS["malformed"][kind]))
    assert f"{kind}.properties.{tag}" in err and str(town) in err
    assert not log.exists()  # refused before anything was written


def inside_helsinki_building() -> str:
    poly = shapely.geometry.shape(HELSINKI["features"][0]["geometry"])
    p = poly.representative_point()
    return f"{p.x:.7f},{p.y:.7f}", HELSINKI["features"][0]["properties"]["id"]


@pytest.mark.parametrize(
    "change, message",
    [
        (["--start", "inside"], "lies inside building {fid!r}"),
        (["--target", "inside"], "lies inside building {fid!r}"),
        (["--start", "200,60"], "--start: longitude must be in [-180, 180]"),
        (["--start", "24.9"], "--start: expected LON,LAT"),
        (["--target", "24.9,91"], "--target: longitude must be in [-180, 180] and latitude in (-90, 90)"),
        (["--default-height", "-5"], "--default-height: must be a number in (0, 1000] m"),
        (["--rho", "-1"], "--rho: must be a number > 0, got -1.0"),
        (["--battery", "nan"], "--battery: must be a number > 0, got nan"),
        (["--no-start"], "--geojson needs --start"),
        (["--no-target"], "--geojson needs at least one --target"),
        (["--no-geojson"], "--start: only with --geojson"),
    ],
)
def test_bad_places_and_settings_exit_2_naming_them(change, message, tmp_path, capsys):
    point, fid = inside_helsinki_building()
    args = {"--geojson": "bundled:maps/helsinki_centre_buildings.geojson", "--start": NW, "--target": SE}
    flag = change[0]
    if flag.startswith("--no-"):
        args.pop("--" + flag[5:])
    else:
        args[flag] = point if change[1] == "inside" else change[1]
    argv = ["mission", *[x for kv in args.items() for x in kv], "--log", str(tmp_path / "m.mcap")]
    assert main(argv) == 2
    assert message.format(fid=fid) in capsys.readouterr().err
    assert not (tmp_path / "m.mcap").exists()


def test_a_scenario_file_may_name_its_geojson(tmp_path, capsys):
    town = real_like_town(60, seed=11)
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "town.geojson").write_text(json.dumps(town.geojson))
    (lon, lat), (lon2, lat2) = town.crossings[0], town.crossings[1]
    scenario = {
        "origin": {"lon": lon, "lat": lat},
        "start": [0, 0],
        "target": {"lon": lon2, "lat": lat2},
        "rho": 10,
        "speed": 7,
        "altitude": 15,
        "horizon": 150,
        "battery_j": 400000,
        "energy_per_m": 80,
        "geojson": "maps/town.geojson",
        "default_height": 25,
    }
    path = tmp_path / "s.json"
    path.write_text(json.dumps(scenario))
    assert main(["mission", "--scenario", str(path), "--log", str(tmp_path / "m.mcap"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["outcome"] == "reached"
    bad = {**scenario, "buildings": []}
    path.write_text(json.dumps(bad))
    assert main(["mission", "--scenario", str(path), "--log", str(tmp_path / "n.mcap")]) == 2
    assert 'give "buildings" or "geojson", not both' in capsys.readouterr().err


def courtyard_label(geojson: dict, altitude: float, rho: float, start_xy, target_xy, frame) -> bool:
    """GEOS on the true footprints: can a disk of radius rho go from the start to the target?"""
    shapes = [
        shapely.make_valid(shapely.geometry.shape(f["geometry"]))
        for f in geojson["features"]
        if f.get("geometry") and oracle_height_any(f["properties"]) >= altitude
    ]
    local = [shapely.transform(g, lambda c: np.column_stack(frame.to_local(c[:, 0], c[:, 1]))) for g in shapes]
    blocked = shapely.union_all([g.buffer(rho) for g in local])
    free = shapely.box(-3000, -3000, 6000, 6000).difference(blocked)
    a, b = shapely.Point(start_xy), shapely.Point(target_xy)
    return any(p.covers(a) and p.covers(b) for p in getattr(free, "geoms", [free]))


def oracle_height_any(props: dict) -> float:
    """The real-like town's tags, read by the test itself (a number, 'N m', storeys, none)."""
    if "height" in props:
        v = props["height"]
        return float(v.split()[0]) if isinstance(v, str) else float(v)
    if "building:levels" in props:
        return 3.0 * float(props["building:levels"])
    return 30.0


@pytest.mark.parametrize("seed", [101])
def test_the_real_like_town_a_kilometre_reached_and_a_walled_courtyard_never_claimed_open(seed, tmp_path, capsys):
    from uavplan.mapping.geodesy import LocalFrame

    town = real_like_town(2000, seed=seed)
    path = tmp_path / "town.geojson"
    path.write_text(json.dumps(town.geojson))
    frame = LocalFrame(*town.crossings[0])
    xy = [frame.xy(c) for c in town.crossings]
    far = min(range(len(xy)), key=lambda k: abs(math.dist(xy[k], (0, 0)) - 1100.0) + 1e3 * (xy[k][0] < 300))
    assert courtyard_label(town.geojson, ALTITUDE, RHO, (0, 0), xy[far], frame)
    fmt = "{:.8f},{:.8f}".format
    log = tmp_path / "a.mcap"
    argv = [
        "mission",
        "--geojson",
        str(path),
        "--start",
        fmt(*town.crossings[0]),
        "--target",
        fmt(*town.crossings[far]),
    ]
    assert main([*argv, "--log", str(log), "--json"]) == 0
    reached = json.loads(capsys.readouterr().out)
    assert reached["outcome"] == "reached" and reached["min_clearance_m"] >= RHO
    # a courtyard wholly walled in (GEOS says no disk of rho gets there) near the start
    tall = [
        shapely.transform(
            shapely.make_valid(shapely.geometry.shape(f["geometry"])),
            lambda c: np.column_stack(frame.to_local(c[:, 0], c[:, 1])),
        )
        for f in town.geojson["features"]
        if oracle_height_any(f["properties"]) >= ALTITUDE
    ]
    union = shapely.union_all(tall)
    yards = [
        shapely.Polygon(h).buffer(-1.5 * RHO)
        for p in getattr(union, "geoms", [union])
        if isinstance(p, shapely.Polygon)
        for h in p.interiors
        if not shapely.Polygon(h).buffer(-1.5 * RHO).is_empty
    ]
    yard = min(yards, key=lambda y: y.distance(shapely.Point(0, 0)))
    inside = yard.representative_point()
    assert not courtyard_label(town.geojson, ALTITUDE, RHO, (0, 0), (inside.x, inside.y), frame)
    target = frame.lonlat((inside.x, inside.y))
    argv[-1] = fmt(*target)
    assert main([*argv, "--log", str(tmp_path / "b.mcap"), "--json"]) == 3
    closed = json.loads(capsys.readouterr().out)
    # never a false claim; a proof, or the places that kept it from one, named (on this seed the
    # UAV does not see round the whole block: docs/benchmarks.md gives the proven share)
    assert closed["outcome"] in ("no_path", "unresolved")
    if closed["outcome"] == "no_path":
        assert closed["reason"].startswith("proven")
    else:
        near = [p for p in closed["uncertain_places"] if math.dist(p["centre"], (inside.x, inside.y)) < 150.0]
        assert near, closed["uncertain_places"]


def test_a_tour_over_a_real_like_town_visits_each_target_and_comes_home(tmp_path, capsys):
    town = real_like_town(300, seed=23)
    path = tmp_path / "town.geojson"
    path.write_text(json.dumps(town.geojson))
    fmt = "{:.8f},{:.8f}".format
    targets = [fmt(*town.crossings[k]) for k in (2, 7)]
    argv = ["mission", "--geojson", str(path), "--start", fmt(*town.crossings[0])]
    for t in targets:
        argv += ["--target", t]
    assert main([*argv, "--log", str(tmp_path / "t.mcap"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["outcome"] == "reached" and [d["status"] for d in out["destinations"]] == ["reached", "reached"]
    assert sorted(out["visit_order"]) == ["target 0", "target 1"]
    assert math.hypot(*out["position"]) < RHO  # home again


def test_a_walled_helsinki_courtyard_is_proven_closed(tmp_path, capsys):
    """A courtyard of the Kluuvi blocks: GEOS (UTM) says no disk of rho gets in from the street;
    the mission proves it from the walls it sees. (Of the five Helsinki courtyards a disk of
    12 m fits in, this is the one whose surrounding streets are wide enough to be certified;
    docs/benchmarks.md, Real towns.)"""
    start, target = "24.9522183,60.1769337", "24.9511397,60.1774457"
    tall = tall_footprints_utm(HELSINKI, ALTITUDE)  # untagged: every building 30 m
    a, b = (utm(shapely.Point(*map(float, p.split(",")))) for p in (start, target))
    grown = tall.buffer(RHO)
    free = a.buffer(3000).difference(grown)
    assert not any(p.covers(a) and p.covers(b) for p in getattr(free, "geoms", [free]))
    assert not grown.covers(a) and not grown.covers(b)  # both places are open ground
    argv = ["mission", "--geojson", "bundled:maps/helsinki_centre_buildings.geojson", "--start", start]
    assert main([*argv, "--target", target, "--log", str(tmp_path / "c.mcap"), "--json"]) == 3
    out = json.loads(capsys.readouterr().out)
    assert out["outcome"] == "no_path" and out["reason"].startswith("proven")


def test_return_home_brings_a_single_target_mission_back(tmp_path, capsys):
    town = real_like_town(300, seed=23)
    path = tmp_path / "town.geojson"
    path.write_text(json.dumps(town.geojson))
    fmt = "{:.8f},{:.8f}".format
    argv = ["mission", "--geojson", str(path), "--start", fmt(*town.crossings[0]), "--target", fmt(*town.crossings[5])]
    assert main([*argv, "--return-home", "--log", str(tmp_path / "h.mcap"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    straight = math.dist(town.crossings_xy[0], town.crossings_xy[5])
    assert out["outcome"] == "reached" and out["destinations"][0]["status"] == "reached"
    assert math.hypot(*out["position"]) < RHO and out["distance_m"] >= 2 * straight - 2 * RHO


def test_bench_towns_flies_both_missions_against_geos_labels(tmp_path, capsys):
    assert (
        main(
            ["bench", "towns", "--seeds", "1", "--seed-base", "7", "--buildings", "300", "--quick"]
            + ["--out", str(tmp_path)]
        )
        == 0
    )
    out = json.loads((tmp_path / "towns.json").read_text())
    rows = {r["kind"]: r for r in out["rows"]}
    assert set(rows) == {"far", "courtyard"}
    assert rows["far"]["label"] == "way" and rows["courtyard"]["label"] == "closed"  # GEOS, on the truth
    assert rows["far"]["outcome"] == "reached" and rows["courtyard"]["outcome"] in ("no_path", "unresolved")
    assert out["wrong_claims"] == 0 and out["contacts"] == 0
    assert all(r["mission_s"] > r["mission_wall_s"] > 0 for r in out["rows"])
    assert "x faster" in capsys.readouterr().out
