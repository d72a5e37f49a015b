"""The mission loop end to end, its MCAP log, replay, and a mission killed midway."""

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import shapely

from uavplan.mapping.scenario import parse_scenario
from uavplan.mapping.scenes.synthetic_worlds import town_scenario
from uavplan.mission.mission_loop import MISSION_METHOD
from uavplan.mission.stages import StageName
from uavplan.pipeline.cli import main
from uavplan.pipeline.log.mcap_log import read_log
from uavplan.pipeline.log.replay import replay
from uavplan.pipeline.mission_run import run_recorded
from uavplan.planning.result import Method
from uavplan.planning.tolerance import RHO_RTOL

PLAN = StageName.PLAN_EXACT if MISSION_METHOD == Method.EXACT else StageName.PLAN  # the default mission's planning


def promised_arrival_m(scenario) -> float:
    """What ``reached`` promises (docs/navigation.md, Endings): the UAV stops within 1 m plus
    3 sigma of its GNSS error of the point, a literal here, not the code's own function."""
    return 1.0 + 3 * scenario.noise.gnss_sigma_m


ROOT = Path(__file__).resolve().parents[2]
SMALL_CAMERA = {"width": 320, "height": 240}


def small(seed, **changes):
    raw = town_scenario(seed)
    raw["camera"] = SMALL_CAMERA
    raw.update(changes)
    return raw


def assert_safe_mission(scenario, summary):
    tall = shapely.union_all([b.to_shapely() for b in scenario.world.buildings if b.height >= scenario.altitude])
    for path in summary.planned_paths:  # V(t) keeps rho from every real building
        assert tall.distance(shapely.LineString(path)) >= scenario.rho * (1 - RHO_RTOL)
    for track in summary.flown_tracks:  # the UAV itself is never inside one
        assert tall.distance(shapely.LineString(track)) > 0
    assert summary.min_clearance_m > 0


def test_default_mission_reaches_the_target(tmp_path, capsys):
    log = tmp_path / "m.mcap"
    assert main(["mission", "--json", "--log", str(log), "--plot", str(tmp_path / "m.png")]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("outcome", "iterations", "distance_m", "energy_used_j", "min_clearance_m", "max_tracking_error_m"):
        assert key in out
    assert out["outcome"] == "reached" and out["iterations"] >= 3  # several horizons away
    assert out["max_tracking_error_m"] < 10.0
    rows, ending = replay(log, stage=PLAN)
    assert rows and all(r.match for r in rows) and ending == "the log is complete"
    raw = json.loads((ROOT / "data" / "scenarios" / "default_town.json").read_text())
    contents = read_log(log)
    assert contents.on("/mission/scenario")[0][2] == raw  # the embedded default is the bundled file
    # judged on the truth, not on the summary's own numbers: GEOS against the real tall buildings
    scenario = parse_scenario(raw)
    tall = shapely.union_all([b.to_shapely() for b in scenario.world.buildings if b.height >= scenario.altitude])
    planned = [m[2]["data"]["path"] for m in contents.on(f"/stage/{PLAN}/output")]
    flown = [m[2]["data"]["track"] for m in contents.on("/stage/fly/output")]
    assert planned and flown
    assert min(tall.distance(shapely.LineString(p)) for p in planned if len(p) > 1) >= scenario.rho * (1 - RHO_RTOL)
    nearest = min(tall.distance(shapely.LineString(t)) for t in flown)
    assert nearest > 0 and out["min_clearance_m"] == pytest.approx(nearest, abs=0.5)
    track_m = sum(shapely.LineString(t).length for t in flown)  # tracks kept every 0.5 s: chords, a little short
    assert out["energy_used_j"] == pytest.approx(80 * track_m, rel=0.01)
    assert math.dist(flown[-1][-1], scenario.target) <= promised_arrival_m(scenario)


@pytest.mark.parametrize("seed", range(10, 30))
def test_twenty_seeded_towns(seed):
    raw = small(seed)
    scenario = parse_scenario(raw)
    summary, _ = run_recorded(scenario, raw, None, progress=None)
    assert summary.outcome == "reached", summary.reason
    assert math.dist(summary.position, scenario.target) <= promised_arrival_m(scenario)
    assert_safe_mission(scenario, summary)


def energy_from_tracks(scenario, summary) -> float:
    """The energy the flown tracks cost (J), recomputed from the tracks, not from the summary."""
    return scenario.energy_per_m * sum(
        float(np.hypot(*np.diff(np.asarray(t), axis=0).T).sum()) for t in summary.flown_tracks
    )


def test_small_battery_returns_home_and_says_why():
    first = parse_scenario(small(3))
    straight_j = first.energy_per_m * math.dist(first.start, first.target)
    raw = small(3, battery_j=1.5 * straight_j)  # enough to get there, not to get there and back
    scenario = parse_scenario(raw)
    summary, _ = run_recorded(scenario, raw, None, progress=None)
    assert summary.outcome == "energy" and "not enough energy" in summary.reason
    assert summary.distance_m > 0 and summary.iterations >= 1  # it flew out and came back
    assert summary.energy_used_j <= scenario.battery_j  # never started a leg it could not finish and come back from
    assert energy_from_tracks(scenario, summary) == pytest.approx(summary.energy_used_j, rel=0.02)
    assert math.dist(summary.position, scenario.start) < promised_arrival_m(scenario)  # home, to GNSS accuracy
    assert_safe_mission(scenario, summary)


@pytest.mark.parametrize("wind", [(0.0, 0.0), (4.0, -3.0)])
def test_every_flight_stays_within_the_energy_checks_allowance_over_its_plan(wind):
    """What the energy check allows a flight beyond its plan (``mission_loop.FLIGHT_OVERHEAD``
    and twice the mission's margin, at least 1 m plus 3 sigma of GNSS): every flight of a
    mission, in still air and in a 5 m/s wind, its length counted from its own track."""
    from uavplan.mission.mission_loop import FLIGHT_OVERHEAD, run_mission
    from uavplan.mission.stages import STAGES

    scenario = parse_scenario({**small(5), "wind": list(wind)})
    flights = []

    def run(name, inputs):
        out = STAGES[StageName(name)].run(inputs)
        if StageName(name) == StageName.FLY:
            flights.append((inputs.flight.path, out.track))
        return out

    run_mission(scenario, run)
    least_margin = 1.0 + 3 * scenario.noise.gnss_sigma_m
    assert len(flights) >= 3
    for path, track in flights:
        planned = float(np.hypot(*np.diff(np.asarray(path), axis=0).T).sum())
        flown = float(np.hypot(*np.diff(np.asarray(track), axis=0).T).sum())
        assert flown <= planned * (1 + FLIGHT_OVERHEAD) + 2 * least_margin, (planned, flown)


def test_a_battery_that_passes_a_check_by_one_joule_on_the_plan_still_brings_the_uav_home():
    """The energy is spent on the metres flown, and a flight is longer than its plan (the UAV
    starts and stops it off the plan, and its track wiggles with the GNSS error it follows). The
    battery here is drawn so that one check on the planned lengths alone passes by 1 J and the
    next fails: a UAV that believed the plan would fly that leg and be short of home (174 J short
    when the check allowed nothing for the flights). It must land home with energy left, as the
    tracks themselves count it."""
    from uavplan.mission.mission_loop import run_mission
    from uavplan.mission.stages import STAGES

    def fly(battery_j):  # over open ground: the way home is as long as the check took it
        scenario = parse_scenario({**small(3, battery_j=battery_j), "buildings": []})
        checks = []

        def run(name, inputs):
            if StageName(name) == StageName.CHECK_ENERGY:
                checks.append(inputs)
            return STAGES[StageName(name)].run(inputs)

        return scenario, run_mission(scenario, run), checks

    big, _, checks = fly(1e9)
    # what the plan alone asks of the battery at each check: the energy used before it, and the
    # leg and the way home at 80 J/m; checks come in pairs (straight, then planned): take a
    # planned one that is the most asked so far and is followed by one asking more
    # (and enough for the straight line to the target, else the mission refuses at once)
    asks = [big.battery_j - c.available_j + c.energy_per_m * (c.leg_m + c.home_m) for c in checks]
    reach = big.energy_per_m * math.dist(big.start, big.target)
    k = next(
        j for j in range(1, len(asks) - 1, 2) if asks[j] >= max(reach, *asks[: j + 1]) and asks[j + 1] > asks[j] + 1
    )
    scenario, summary, _ = fly(asks[k] + 1.0)
    assert summary.outcome == "energy", summary.reason
    assert energy_from_tracks(scenario, summary) <= scenario.battery_j
    assert summary.energy_left_j >= 0
    assert math.dist(summary.position, scenario.start) < promised_arrival_m(scenario)


def test_every_recorded_stage_replays(tmp_path):
    raw = small(4)
    log = tmp_path / "m.mcap"
    run_recorded(parse_scenario(raw), raw, log, progress=None)
    rows, ending = replay(log)
    assert {"capture", "extract", "build_map", "choose_target", "check_energy", PLAN, "fly"} <= {r.stage for r in rows}
    assert all(r.match for r in rows), [r for r in rows if not r.match]
    plans = read_log(log).on(f"/stage/{PLAN}/output")  # no stage reads a clock: replay skips no key
    assert plans and all(m[2]["data"]["plan_seconds"] is None for m in plans)
    assert main(["replay", str(log), "--iteration", "2"]) == 0
    assert main(["log", str(log)]) == 0
    check_mission_timeline(log)
    check_geojson_orientation(log)
    check_official_views(log)


def check_mission_timeline(log):
    """Log times are the mission's clock: monotonic, spanning the simulated time (the photos'
    turn, every leg until V stops and the hover at its end), recomputed from the records."""
    from uavplan.mission.stages import PHOTO_S

    contents = read_log(log)
    times = [m[3] for m in contents.messages]
    assert all(b >= a for a, b in zip(times, times[1:]))
    flights = sum(m[2]["data"]["flight_time_s"] for m in contents.on("/stage/fly/output"))
    hovers = sum(m[2]["data"]["flight"]["settle_s"] for m in contents.on("/stage/fly/input"))
    photos = len(contents.on("/camera/photo"))
    assert (times[-1] - times[0]) / 1e9 == pytest.approx(flights + hovers + PHOTO_S * photos, abs=1e-6)
    assert times[0] == 1_767_225_600 * 10**9  # take-off at the fixed epoch, not the wall clock


def decoded_views(log):
    """Every viewing message decoded with the schema the log carries (protobuf, as the
    foxglove-sdk registered it): (topic, schema name, message)."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    topics = ["/camera/photo", "/uav/fix", "/map/scene", "/map/geojson", "/tf"]
    with open(log, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        out = [(c.topic, s.name, m) for s, c, _, m in reader.iter_decoded_messages(topics=topics)]
    viewing = {m[0] for m in read_log(log).messages if not m[0].startswith(("/stage/", "/mission/", "/uav/state"))}
    assert viewing == set(topics)  # no other viewing topic escaped the check
    return out


def check_official_views(log):
    """The viewing topics are the official Foxglove types, each message decodes under the
    schema the SDK ships; our own JSON schemas declare properties on objects, items on arrays;
    scene entity ids are unique per kind; the UAV's frame is published at 10 Hz while flying."""
    from foxglove import messages as fm
    from mcap.reader import make_reader

    views = decoded_views(log)
    names = {t: n for t, n, _ in views}
    assert names == {
        "/camera/photo": "foxglove.CompressedImage",
        "/uav/fix": "foxglove.LocationFix",
        "/map/scene": "foxglove.SceneUpdate",
        "/map/geojson": "foxglove.GeoJSON",
        "/tf": "foxglove.FrameTransform",
    }
    for cls in (fm.CompressedImage, fm.LocationFix, fm.SceneUpdate, fm.GeoJson, fm.FrameTransform):
        assert cls.get_schema().name in names.values()
    with open(log, "rb") as f:
        summary = make_reader(f).get_summary()
    for schema in summary.schemas.values() if summary else []:
        if schema.encoding == "jsonschema":
            assert_schema_rule(json.loads(schema.data))
    ids = [e.id for t, _, m in views if t == "/map/scene" for e in m.entities]
    assert len(ids) == len(set(ids))
    assert {i.split("/")[1].split("_")[0] for i in ids} == {
        "buildings",
        "virtual",
        "map",
        "rectangles",
        "target",
        "plan",
        "track",
        "frustums",
    }
    contents = read_log(log)
    flying = sum(
        m[2]["data"]["flight_time_s"] + s[2]["data"]["flight"]["settle_s"]
        for m, s in zip(contents.on("/stage/fly/output"), contents.on("/stage/fly/input"))
    )
    transforms = [m for t, _, m in views if t == "/tf" and m.child_frame_id == "uav"]
    assert len([m for t, _, m in views if t == "/tf" and m.child_frame_id == "virtual_point"]) == len(transforms)
    assert abs(len(transforms) - 10 * flying) <= 2 * len(contents.on("/stage/fly/output"))
    states = [m[2] for m in contents.on("/uav/state")]
    assert len(states) == len(transforms)
    energy = [st["energy_left_j"] for st in states]
    assert all(b <= a + 1e-6 for a, b in zip(energy, energy[1:]))
    assert all(st["nearest_building_m"] is None or st["nearest_building_m"] > 0 for st in states)
    worst = max(m[2]["data"]["max_error_m"] for m in contents.on("/stage/fly/output"))
    assert max(st["tracking_error_m"] for st in states) <= worst + 1e-6  # sampled from the same flights


def assert_schema_rule(schema):
    """Foxglove's JSON-schema parser wants ``properties`` on every object, ``items`` on every array."""
    if isinstance(schema, dict):
        if schema.get("type") == "object":
            assert "properties" in schema, schema
        if schema.get("type") == "array":
            assert "items" in schema, schema
        for v in schema.values():
            assert_schema_rule(v)
    elif isinstance(schema, list):
        for v in schema:
            assert_schema_rule(v)


def check_geojson_orientation(log):
    """RFC 7946: exterior rings counter-clockwise, holes clockwise."""
    for topic, _, msg in decoded_views(log):
        if topic != "/map/geojson":
            continue
        for feature in json.loads(msg.geojson)["features"]:
            geom = shapely.geometry.shape(feature["geometry"])
            for poly in getattr(geom, "geoms", [geom]):
                if isinstance(poly, shapely.Polygon):  # beside them: the legs flown, the targets
                    assert poly.exterior.is_ccw and not any(h.is_ccw for h in poly.interiors)


def rewrite_records(log, out_path, change):
    """Write the stage and mission records of ``log`` whole to ``out_path`` (CRCs right), each
    message first passed to ``change(topic, message)``, which may edit it in place."""
    from uavplan.pipeline.log.mcap_log import MISSION_SCHEMA, STAGE_SCHEMA, MissionLog

    out = MissionLog(out_path)
    for topic, schema, message, at in read_log(log).messages:
        if topic.startswith(("/stage/", "/mission/")):
            change(topic, message)
            out.write(topic, schema, STAGE_SCHEMA if topic.startswith("/stage/") else MISSION_SCHEMA, message, at)
    out.close()


def test_replay_catches_a_changed_output(tmp_path):
    raw = small(5)
    log = tmp_path / "m.mcap"
    run_recorded(parse_scenario(raw), raw, log, progress=None)
    data = log.read_bytes()
    needle = b'"kind": "leave point"'
    assert needle in data
    tampered = tmp_path / "t.mcap"  # a byte changed in the file: the log's CRC finds it first
    tampered.write_bytes(data.replace(needle, b'"kind": "xeave point"', 1))
    assert main(["replay", str(tampered), "--stage", "choose_target"]) == 2
    # a log written whole (CRCs right) whose recorded output differs from what the stage returns
    rewritten = tmp_path / "r.mcap"
    changed = False

    def change(topic, message):
        nonlocal changed
        if topic == "/stage/choose_target/output" and not changed and message["data"]["target"]:
            message["data"]["target"]["kind"] = "xeave point"
            changed = True

    rewrite_records(log, rewritten, change)
    assert changed
    rows, _ = replay(rewritten, stage="choose_target")
    assert sum(not r.match for r in rows) == 1
    assert main(["replay", str(rewritten), "--stage", "choose_target"]) == 1


def test_killed_mission_leaves_a_readable_log(tmp_path):
    scenario_file = tmp_path / "town.json"
    scenario_file.write_text(json.dumps(small(6)))
    log = tmp_path / "killed.mcap"
    proc = subprocess.Popen(
        [sys.executable, "-m", "uavplan.pipeline.cli", "mission", "--scenario", str(scenario_file), "--log", str(log)],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.time() + 120
    while time.time() < deadline:  # wait for the first flight, then kill it in the middle of the mission
        if log.exists() and b"/stage/fly/output" in log.read_bytes():
            break
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    contents = read_log(log)
    assert not contents.complete and contents.on("/stage/fly/output")
    rows, ending = replay(log)
    assert rows and all(r.match for r in rows if "log ends here" not in r.note)
    assert "truncated" in ending
    assert main(["log", str(log)]) == 0
    assert main(["replay", str(log)]) == 0


@pytest.mark.parametrize(
    "change, message",
    [
        ({"rho": KeyError}, "rho: missing"),
        ({"start": [50.0, 0.0]}, r"start: \(50.00, 0.00\) m lies inside buildings\[26\]"),
    ],
)
def test_bad_scenario_files_exit_2(tmp_path, capsys, change, message):
    raw = town_scenario(0)
    for k, v in change.items():
        if v is KeyError:
            raw.pop(k)
        else:
            raw[k] = v
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(raw))
    assert main(["mission", "--scenario", str(f), "--log", str(tmp_path / "x.mcap")]) == 2
    import re

    assert re.search(message, capsys.readouterr().err)


def test_missing_log_file(capsys, tmp_path):
    assert main(["log", str(tmp_path / "none.mcap")]) == 2
    assert main(["replay", str(tmp_path / "none.mcap")]) == 2


TRAP_SECONDS_CAMERA = SMALL_CAMERA


def trap(name, **changes):
    from uavplan.mapping.scenes.trap_scenarios import TRAPS

    raw = TRAPS[name]()
    raw["camera"] = TRAP_SECONDS_CAMERA
    raw.update(changes)
    return raw


def true_way_exists(scenario) -> bool:
    from uavplan.pipeline.bench.missions import way_exists

    return way_exists(scenario)


@pytest.mark.parametrize("name", ["u_open_away", "long_wall", "spiral", "dead_end", "courtyard_gap"])
def test_every_trap_with_a_way_is_reached(name):
    """The textbook Bug1 scenes: the default strategy (free-space) reaches the target safely."""
    raw = trap(name)
    scenario = parse_scenario(raw)
    assert true_way_exists(scenario)  # judged independently (GEOS on the true buildings)
    summary, _ = run_recorded(scenario, raw, None, progress=None)
    assert summary.outcome == "reached", summary.reason
    assert math.dist(summary.position, scenario.target) <= promised_arrival_m(scenario)
    assert_safe_mission(scenario, summary)


def test_the_closed_courtyard_ends_no_path_with_a_proof():
    raw = trap("courtyard_closed")
    scenario = parse_scenario(raw)
    assert not true_way_exists(scenario)
    summary, _ = run_recorded(scenario, raw, None, progress=None)
    assert summary.outcome == "no_path" and summary.reason.startswith("proven")
    assert_safe_mission(scenario, summary)


def test_bug1_goes_round_the_u_and_its_log_replays(tmp_path):
    raw = trap("u_open_away")
    scenario = parse_scenario(raw)
    log = tmp_path / "bug1.mcap"
    summary, _ = run_recorded(scenario, raw, log, strategy="bug1", progress=None)
    assert summary.outcome == "reached", summary.reason
    assert "boundary" in summary.target_kinds  # it went round, following the wall
    assert_safe_mission(scenario, summary)
    rows, ending = replay(log, stage="choose_target")
    assert rows and all(r.match for r in rows) and ending == "the log is complete"
    states = [m[2]["data"]["state"]["bug1"] for m in read_log(log).on("/stage/choose_target/output")]
    assert any(s["mode"] == "follow" and s["hit"] is not None for s in states)  # the state is in the log


def test_the_papers_rule_stops_in_the_u_without_claiming_no_path():
    raw = trap("u_open_away")
    summary, _ = run_recorded(parse_scenario(raw), raw, None, strategy="closest", progress=None)
    assert summary.outcome == "unresolved" and "local minimum" in summary.reason


def courtyard_tour(**changes) -> dict:
    """The closed courtyard (no safe way in) with a destination inside it and two outside."""
    from uavplan.mapping.scenes.trap_scenarios import lat_lon

    raw = trap("courtyard_closed")
    raw.pop("target")
    raw["targets"] = [
        {**lat_lon(300, 0), "name": "inside"},
        {**lat_lon(300, 175), "name": "north"},
        {**lat_lon(490, 0), "name": "east"},
    ]
    raw.update(changes)
    return raw


def test_a_tour_skips_the_unreachable_destination_visits_the_others_and_comes_home(tmp_path):
    raw = courtyard_tour()
    scenario = parse_scenario(raw)
    log = tmp_path / "tour.mcap"
    summary, _ = run_recorded(scenario, raw, log, progress=None)
    status = {d["name"]: d for d in summary.destinations}
    assert status["inside"]["status"] == "skipped" and "proven" in status["inside"]["reason"]
    assert status["north"]["status"] == status["east"]["status"] == "reached"
    assert summary.outcome == "partial", summary.reason
    assert math.dist(summary.position, scenario.start) <= promised_arrival_m(scenario)  # home at the end
    assert_safe_mission(scenario, summary)
    ends = [t[-1] for t in summary.flown_tracks]  # each reached destination is where a leg ended
    for name in ("north", "east"):
        point = status[name]["point"]
        assert min(math.dist(e, point) for e in ends) <= promised_arrival_m(scenario)
    assert summary.energy_used_j == pytest.approx(energy_from_tracks(scenario, summary), rel=0.01)
    rows, ending = replay(log)
    assert rows and all(r.match for r in rows) and ending == "the log is complete"
    assert {r.stage for r in rows} >= {"order_tour", "choose_target", PLAN, "fly"}


def test_a_tour_on_a_small_battery_leaves_out_what_cannot_fit_and_still_comes_home():
    raw = courtyard_tour(battery_j=80_000)  # 1000 m: the whole tour (about 1100 m in straight lines) cannot fit
    scenario = parse_scenario(raw)
    summary, _ = run_recorded(scenario, raw, None, progress=None)
    status = {d["name"]: d for d in summary.destinations}
    assert summary.outcome == "energy"
    # which destinations are reached is not asserted: a round trip over two destinations is as
    # long either way, so the order is a tie the noise breaks (north first reaches it; inside
    # first spends the energy on the closed courtyard)
    assert [n for n, d in status.items() if d["status"] == "reached"] == summary.visit_order
    for d in status.values():
        assert d["status"] in ("reached", "not attempted")
        if d["status"] == "not attempted":
            assert d["reason"].startswith("energy")
    assert math.dist(summary.position, scenario.start) <= promised_arrival_m(scenario)
    assert energy_from_tracks(scenario, summary) <= scenario.battery_j * 1.01 and summary.energy_left_j >= 0
    assert_safe_mission(scenario, summary)


def test_where_the_papers_graph_finds_no_path_the_mission_plans_exactly(tmp_path):
    """Planning by the interest points, the planner's graph refusing a leg (as in a passage
    barely wider than 2 rho) sends the mission to the exact method, recorded as its own stage,
    and the log replays."""
    from uavplan.pipeline import mission_run
    from uavplan.pipeline.mission_run import Recorder
    from uavplan.planning.errors import NoPathError

    raw = small(6)
    scenario = parse_scenario(raw)
    log = tmp_path / "exact.mcap"

    calls = []

    class Refusing(Recorder):
        def __call__(self, stage, stage_input):
            calls.append(StageName(stage))
            if StageName(stage) == StageName.PLAN and stage_input.goal != tuple(scenario.start) and len(calls) < 40:
                raise NoPathError(stage_input.start, stage_input.goal, stage_input.rho, 0, 0)
            return super().__call__(stage, stage_input)

    original = mission_run.Recorder
    mission_run.Recorder = Refusing
    try:
        summary, _ = run_recorded(scenario, raw, log, method=Method.INTEREST_POINTS, progress=None)
    finally:
        mission_run.Recorder = original
    assert StageName.PLAN_EXACT in calls
    assert summary.outcome == "reached", summary.reason
    assert_safe_mission(scenario, summary)
    rows, ending = replay(log, stage="plan_exact")
    assert rows and all(r.match for r in rows) and ending == "the log is complete"
    # the legs the exact method planned are flown along their arcs, and replay exactly
    contents = read_log(log)
    arcs = [
        m[2]["data"]["flight"]["pieces"] for m in contents.on("/stage/fly/input") if "pieces" in m[2]["data"]["flight"]
    ]
    assert arcs and any("arc" in piece for leg in arcs for piece in leg)
    rows, _ = replay(log, stage="fly")
    assert rows and all(r.match for r in rows)


def test_the_recorder_and_replay_follow_the_stage_registry(tmp_path, monkeypatch):
    """How a stage is logged lives in its ``Stage`` record only: change the record and the log
    changes (and still replays), with no change to the recorder or to replay."""
    from dataclasses import replace as changed

    from uavplan.mission import stages
    from uavplan.mission.stages import STAGES, StageName

    raw = small(4)
    plain = tmp_path / "plain.mcap"
    run_recorded(parse_scenario(raw), raw, plain, max_iterations=2, progress=None)
    registry = dict(STAGES)
    registry[StageName.BUILD_MAP] = changed(STAGES[StageName.BUILD_MAP], shared=False)  # copy the map
    registry[PLAN] = changed(STAGES[PLAN], simulated_s=lambda i, out: 2.5)  # planning takes time
    monkeypatch.setattr(stages, "STAGES", registry)
    for module in ("uavplan.pipeline.mission_run", "uavplan.pipeline.log.replay"):
        monkeypatch.setattr(f"{module}.STAGES", registry)
    other = tmp_path / "other.mcap"
    run_recorded(parse_scenario(raw), raw, other, max_iterations=2, progress=None)

    def span_s(log):
        times = [m[3] for m in read_log(log).messages]
        return (times[-1] - times[0]) / 1e9

    plans = len(read_log(other).on(f"/stage/{PLAN}/input"))
    assert plans >= 2 and span_s(other) == pytest.approx(span_s(plain) + 2.5 * plans, abs=1e-6)
    later = [m[2]["data"] for m in read_log(other).on("/stage/build_map/input")][1:]
    assert later and all("known" in d and "known_from" not in d for d in later)
    assert any("known_from" in m[2]["data"] for m in read_log(plain).on("/stage/build_map/input")[1:])
    extract = read_log(other).on("/stage/extract/input")[0][2]["data"]
    assert "photos" not in extract and extract["photos_from"]["stage"] == "capture"
    rows, _ = replay(other)
    assert rows and all(r.match for r in rows)


def test_a_log_from_before_references_named_their_stage_still_replays(tmp_path):
    """Logs written before ``photos_from`` carried ``"stage"``: the field's type names it."""
    raw = small(4)
    log = tmp_path / "m.mcap"
    run_recorded(parse_scenario(raw), raw, log, max_iterations=1, progress=None)
    older = tmp_path / "older.mcap"
    dropped = 0

    def drop_stage(topic, message):
        nonlocal dropped
        ref = message.get("data", {}).get("photos_from")
        if ref is not None:
            dropped += ref.pop("stage") == "capture"

    rewrite_records(log, older, drop_stage)
    rows, _ = replay(older, stage="extract")
    assert dropped == 1 and len(rows) == 1 and rows[0].match


def test_the_mission_on_the_papers_rectangles_is_safe_and_replays(tmp_path):
    """``--map rectangles``: each view adds the horizon disk less its rectangles; the mission is
    judged on the true buildings (GEOS), and its log replays with the source recorded."""
    from uavplan.mission.mission_loop import Outcome
    from uavplan.mission.stages import MapSource

    raw = small(4)
    scenario = parse_scenario(raw)
    log = tmp_path / "r.mcap"
    summary, _ = run_recorded(scenario, raw, log, map_source=MapSource.RECTANGLES, progress=None)
    assert summary.outcome == Outcome.REACHED and summary.map_source == MapSource.RECTANGLES
    assert_safe_mission(scenario, summary)
    inputs = [m[2]["data"] for m in read_log(log).on("/stage/build_map/input")]
    assert inputs and all(d["source"] == "rectangles" for d in inputs)
    rows, _ = replay(log)
    assert rows and all(r.match for r in rows)
    # the rectangles free less of what was seen: the same captures' certified regions, unioned
    from uavplan.perception.extract import Extraction

    views = [Extraction.from_dict(m[2]["data"]) for m in read_log(log).on("/stage/extract/output")]
    seen = shapely.union_all([v.certified_region for v in views])
    assert len(views) == summary.iterations and summary.known.free.area < seen.area
    assert summary.known.free.difference(seen).area <= 1e-6 * seen.area


def test_mission_map_flag(tmp_path, capsys):
    scenario_file = tmp_path / "town.json"
    scenario_file.write_text(json.dumps(small(4)))
    assert (
        main(
            [
                "mission",
                "--scenario",
                str(scenario_file),
                "--map",
                "rectangles",
                "--json",
                "--log",
                str(tmp_path / "m.mcap"),
            ]
        )
        == 0
    )
    assert json.loads(capsys.readouterr().out)["map_source"] == "rectangles"
    with pytest.raises(SystemExit) as stop:
        main(["mission", "--scenario", str(scenario_file), "--map", "squares"])
    assert stop.value.code == 2
    with pytest.raises(SystemExit) as stop:
        main(["mission", "--scenario", str(scenario_file), "--method", "shortest"])
    assert stop.value.code == 2 and "invalid choice: 'shortest'" in capsys.readouterr().err


def test_the_extractor_and_the_planner_get_the_estimated_pose(tmp_path):
    """The photos are rendered at the true pose and carry the fix; the first plan starts at the
    fix; the flight starts where the UAV really is; replay is exact."""
    raw = small(4)
    scenario = parse_scenario(raw)
    log = tmp_path / "m.mcap"
    run_recorded(scenario, raw, log, max_iterations=2, progress=None)
    contents = read_log(log)
    capture_in = contents.on("/stage/capture/input")[0][2]["data"]
    photos = contents.on("/stage/capture/output")[0][2]["data"]["photos"]
    true_xy = capture_in["position"]
    fix = photos[0]["position"][:2]
    offset = math.dist(fix, true_xy)
    assert 0 < offset <= 3 * scenario.noise.gnss_sigma_m
    assert capture_in["gnss_sigma_m"] == scenario.noise.gnss_sigma_m
    plan_in = contents.on(f"/stage/{PLAN}/input")[0][2]["data"]
    escape = contents.on("/stage/escape/input")
    assert plan_in["start"] == pytest.approx(fix) or escape  # planned from the fix (or its way out)
    fly_in = contents.on("/stage/fly/input")[0][2]["data"]["flight"]
    assert fly_in["start"] == pytest.approx(true_xy)  # the flight starts at the truth
    rows, _ = replay(log)
    assert rows and all(r.match for r in rows)


def test_the_mission_by_the_exact_method_flies_arcs_safely_and_replays(tmp_path):
    from uavplan.mission.mission_loop import Outcome
    from uavplan.planning.result import Method

    raw = small(3)  # a town whose first legs turn round corners (seed 4's now run straight)
    scenario = parse_scenario(raw)
    log = tmp_path / "x.mcap"
    summary, _ = run_recorded(scenario, raw, log, method=Method.EXACT, max_iterations=6, progress=None)
    assert summary.method == Method.EXACT and summary.outcome in (Outcome.REACHED, Outcome.ITERATION_LIMIT)
    assert_safe_mission(scenario, summary)
    contents = read_log(log)
    assert contents.on("/stage/plan_exact/input") and not contents.on("/stage/plan/input")
    flights = [m[2]["data"]["flight"] for m in contents.on("/stage/fly/input")]
    assert any(any("arc" in piece for piece in f.get("pieces", [])) for f in flights)
    rows, _ = replay(log)
    assert rows and all(r.match for r in rows)


def test_a_mission_under_the_gauss_markov_pose_model_reaches_replays_and_its_errors_wander(tmp_path):
    """``noise.model: gauss-markov``: each capture's pose error is recorded (a step of the
    process from the last one, over the mission time between), stays within 3 sigma, is what
    the photos carry, and the log replays; consecutive captures share much of their error."""
    from uavplan.mission.pose import BOUND_SIGMAS

    raw = small(4, noise={"model": "gauss-markov", "gnss_sigma_m": 1.0, "gnss_tau_s": 600.0})
    log = tmp_path / "gm.mcap"
    summary, _ = run_recorded(parse_scenario(raw), raw, log, progress=None)
    assert summary.outcome == "reached"
    rows, ending = replay(log)
    assert rows and all(r.match for r in rows) and ending == "the log is complete"
    captures = [m[2]["data"] for m in read_log(log).on("/stage/capture/input")]
    errors = np.array([c["pose_error"] for c in captures])
    assert len(errors) >= 3 and np.hypot(errors[:, 0], errors[:, 1]).max() <= BOUND_SIGMAS * 1.0
    # with tau = 600 s and legs of tens of seconds the error moves little between captures; an
    # independent draw would move it by about sigma sqrt(2) = 1.4 m on average
    steps = np.hypot(*np.diff(errors[:, :2], axis=0).T)
    assert np.median(steps) < 0.7, steps
    # one process: a flight starts from the GNSS error the capture before it had (stepped over
    # the photos' seconds) and the next capture starts where the flight's ended (no time between)
    last_error, after_flight, checked = None, None, 0
    for topic, _, message, _ in read_log(log).on("/stage/"):
        data = message.get("data", {})
        if topic == "/stage/capture/input":
            if after_flight is not None:
                assert data["pose_error"][:2] == pytest.approx(after_flight, abs=1e-12)
                checked += 1
            last_error, after_flight = data["pose_error"][:2], None
        elif topic == "/stage/fly/input":
            start = data["flight"]["disturbances"]["gnss_start"]
            assert math.dist(start, last_error) < 0.6, (start, last_error)  # 0.16 m a sigma over 8 s
        elif topic == "/stage/fly/output":
            after_flight = data["gnss_error_end"]
    assert checked >= 2


def test_an_iteration_limit_says_how_far_the_uav_got_and_what_it_last_decided(tmp_path):
    """Ending at ``--max-iterations`` is no verdict on the scene; the reason gives what a user
    needs to judge whether to go on: the distance flown, where the UAV stands, the target's
    straight distance, the last decision recorded in the log."""
    raw = small(4)
    scenario = parse_scenario(raw)
    log = tmp_path / "m.mcap"
    summary, _ = run_recorded(scenario, raw, log, max_iterations=2, progress=None)
    assert summary.outcome == "iteration_limit", summary.reason
    x, y = summary.position
    tx, ty = scenario.destinations[0].point
    last = read_log(log).on("/stage/choose_target/output")[-1][2]["data"]["reason"]
    assert f"{summary.distance_m:.0f} m flown" in summary.reason
    assert f"({x:.0f}, {y:.0f}) m" in summary.reason
    assert f"{math.hypot(tx - x, ty - y):.0f} m from the target" in summary.reason
    assert last and summary.reason.endswith(f"the last decision: {last}; more iterations (--max-iterations) may go on")
