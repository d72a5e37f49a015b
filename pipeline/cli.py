"""The ``uavplan`` command line.

Exit codes: 0 success; 2 bad input (file, field or value; the message names it);
3 no safe plan (start or goal too close to an obstacle, no admissible path).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from mapping.errors import InputError
from planning.errors import PlanningError, StartTooCloseError

EXIT_INPUT, EXIT_PLANNING = 2, 3


def _wrote(*files) -> None:
    """Tell the user which files were written (None entries skipped)."""
    for f in files:
        if f:
            print(f"wrote: {f}")


def _lonlat(text: str | None, flag: str) -> tuple[float, float]:
    """``"LON,LAT"`` in degrees -> (lon, lat), or an InputError naming the flag."""
    from mapping.validate import check_number

    parts = (text or "").split(",")
    if len(parts) != 2:
        raise InputError(f"expected LON,LAT in degrees, got {text!r}", "command line", flag)
    try:
        lon, lat = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"expected LON,LAT in degrees, got {text!r}", "command line", flag) from None
    lon, lat = check_number(lon, "command line", flag), check_number(lat, "command line", flag)
    if not (-180 <= lon <= 180 and -90 < lat < 90):
        raise InputError(f"longitude must be in [-180, 180] and latitude in (-90, 90), got {text!r}", "command line", flag)
    return lon, lat


def _load_problem(args: argparse.Namespace):
    """(problem, local frame or None, extra JSON keys) from a world file or a GeoJSON map."""
    from mapping.geodesy import LocalFrame
    from mapping.world_file import PlanningProblem, parse_world
    from pipeline.files import load_world, read_json

    if args.geojson:
        from mapping.geojson import footprints_from_geojson

        if args.world:
            raise InputError("give either WORLD.json or --geojson FILE, not both", "command line", "plan")
        start, goal = _lonlat(args.start, "--start"), _lonlat(args.goal, "--goal")
        frame = LocalFrame(*start)  # the local frame's origin is the mission's start (docs/ARCHITECTURE.md)
        footprints = footprints_from_geojson(read_json(args.geojson), frame, model=args.obstacles, pad=args.pad,
                                             source=args.geojson)
        # rho and speed go through the world validator so that bad values are named the same way
        checked = parse_world({"rho": 10.0, "start": [0, 0], "goal": [0, 0]}, "command line", rho=args.rho, speed=args.speed)
        problem = PlanningProblem(footprints.obstacle_map, (0.0, 0.0), frame.xy(goal), checked.rho, checked.speed)
        inside = footprints.obstacle_map.inside_boundary([problem.start, problem.goal])
        for flag, ok in zip(("--start", "--goal"), inside):
            if not ok:
                raise InputError("lies outside the footprints' bounding box, where nothing is known "
                                 "(widen the area with --pad M)", args.geojson, flag)
        extra = {"buildings": footprints.buildings, "repaired": list(footprints.repaired),
                 "skipped": [{"id": i, "reason": r} for i, r in footprints.skipped], "obstacles": args.obstacles}
        return problem, frame, extra, footprints.summary()
    if not args.world:
        raise InputError("give a WORLD.json file or --geojson FILE --start LON,LAT --goal LON,LAT", "command line", "plan")
    if args.start or args.goal:
        raise InputError("--start and --goal go with --geojson; a world file has its own", "command line", "plan")
    problem = load_world(args.world, rho=args.rho, speed=args.speed)
    frame = LocalFrame(*_lonlat(args.origin, "--origin")) if args.origin else None
    return problem, frame, {}, None


def _export(args: argparse.Namespace, problem, result, frame) -> list[str]:
    from pipeline import autopilot_export as ax
    from pipeline.files import write_json

    wanted = [f for f in (args.export_plan, args.export_waypoints, args.export_geojson) if f]
    if not wanted:
        return []
    if frame is None:
        raise InputError("exports need geographic coordinates: use --geojson, or give the world file's "
                         "origin with --origin LON,LAT", "command line", "--export-*")
    path_lonlat = [frame.lonlat(p) for p in result.path]
    if args.export_plan:
        write_json(args.export_plan, ax.qgc_plan(path_lonlat, args.altitude, problem.speed))
    if args.export_waypoints:
        from pathlib import Path

        Path(args.export_waypoints).write_text(ax.qgc_wpl(path_lonlat, args.altitude), encoding="utf-8")
    if args.export_geojson:
        write_json(args.export_geojson, ax.path_geojson(result.path, problem.rho, frame))
    return wanted


def _plan(args: argparse.Namespace) -> int:
    from planning.graph import build_interest_graph
    from planning.planner import plan, warm_up

    from pipeline.files import check_output

    for flag in ("plot", "export_plan", "export_waypoints", "export_geojson"):
        check_output(getattr(args, flag), "--" + flag.replace("_", "-"))
    problem, frame, extra, summary = _load_problem(args)
    if not (args.altitude > 0 and args.altitude < 10_000):
        raise InputError(f"must be in (0, 10000) m, got {args.altitude!r}", "command line", "--altitude")
    warm_up()
    try:
        result = plan(problem, args.algorithm)
    except StartTooCloseError as e:
        if args.geojson and e.obstacle == "boundary":
            raise PlanningError(f"{e}; the boundary is the footprints' bounding box: widen it with --pad M") from None
        raise
    exported = _export(args, problem, result, frame)
    name = args.geojson or args.world
    if args.plot:
        from pipeline.plots import plot_plan

        graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
        credit = "\nbuildings: (c) OpenStreetMap contributors, ODbL" if args.geojson else ""
        plot_plan(
            args.plot, problem.obstacle_map, problem.start, problem.goal, problem.rho,
            path=result.path, interest_points=graph.points[2:],
            title=f"{name}: {result.length_m:.1f} m, min clearance {result.min_clearance_m:.3f} m "
            f"(rho = {problem.rho:g} m), {result.algorithm}{credit}",
        )
    if args.json:
        out = result.to_dict()
        if frame is not None:
            out["path_lonlat"] = [list(frame.lonlat(p)) for p in result.path]
        out.update(extra)
        print(json.dumps(out))
    else:
        s = result.stats
        if summary:
            print(f"map: {summary}")
        print(f"path: {len(result.path)} waypoints, {result.length_m:.2f} m, "
              f"{result.flight_time_s:.1f} s at {result.speed:g} m/s")
        print(f"min clearance: {result.min_clearance_m:.6f} m (rho = {result.rho:g} m)")
        print(f"work: {s.vertices} vertices ({s.dropped_points} of {s.interest_points} interest points dropped), "
              f"{s.expansions} expansions, {s.edges_tested} edges tested, {s.edges_pruned} pruned, "
              f"{s.plan_seconds * 1e3:.2f} ms ({result.algorithm})")
        _wrote(args.plot, *exported)
    return 0


def _bench(args: argparse.Namespace) -> int:
    from pipeline.bench_plan import run_plan_bench

    if args.what == "plan":
        sizes = [int(x) for x in args.sizes.split(",")]
        return run_plan_bench(sizes, seeds=args.seeds, peers=args.peers, baseline_max_n=args.baseline_max_n,
                              json_out=args.json, dijkstra_max_n=args.dijkstra_max_n)
    if args.what == "mission":
        from pipeline.bench_mission import run_mission_bench

        return run_mission_bench(json_out=args.json)
    if args.what == "perceive":
        from pipeline.bench_perceive import run_perceive_bench

        return run_perceive_bench(args.scenario, json_out=args.json)
    if args.what == "missions":
        from pipeline.bench_missions import run_missions_bench

        if args.workers < 1:
            raise InputError(f"must be >= 1, got {args.workers}", "command line", "--workers")
        return run_missions_bench(strategies=args.strategy, towns=args.towns, workers=args.workers,
                                  scheduler=args.scheduler, out=args.out, quick=args.quick)
    if args.what == "real":
        from pipeline.bench_real import run_real_bench

        return run_real_bench(json_out=args.json)
    raise InputError(f"unknown benchmark {args.what!r}", "command line", "bench")


def _perceive(args: argparse.Namespace) -> int:
    from pipeline.files import load_scenario
    from pipeline.perceive import perceive, plot_perception

    from pipeline.files import check_output

    check_output(args.plot, "--plot")
    check_output(args.save_images, "--save-images", folder=True)
    scenario = load_scenario(args.scenario)
    at = None
    if args.at:
        from mapping.validate import check_number

        parts = args.at.split(",")
        if len(parts) != 2:
            raise InputError(f"expected X,Y in metres, got {args.at!r}", "command line", "--at")
        try:
            at = tuple(check_number(float(p), "command line", "--at") for p in parts)
        except ValueError:
            raise InputError(f"expected X,Y in metres, got {args.at!r}", "command line", "--at") from None
    extraction, report, _ = perceive(scenario, at, args.save_images)
    if args.plot:
        plot_perception(args.plot, scenario, extraction,
                        f"{args.scenario} at ({extraction.center[0]:.0f}, {extraction.center[1]:.0f}): "
                        f"{len(extraction.rectangles)} rectangles, free share {report['free_share']:.2f}, "
                        f"missed {report['missed_obstacle_area_m2']:.2f} m2")
    if args.json:
        print(json.dumps({**extraction.to_dict(), "evaluation": report}))
    else:
        print(f"capture: {scenario.camera.photos} photos {scenario.camera.width} x {scenario.camera.height} "
              f"in {report['render_s']:.2f} s; extraction {report['extract_s']:.3f} s")
        print(f"rectangles: {len(extraction.rectangles)} within the {extraction.horizon_m:g} m horizon; "
              f"free share {report['free_share']:.2f}")
        print(f"against the ground truth: missed obstacle area {report['missed_obstacle_area_m2']:.3f} m2; "
              f"covered / true area {report['covered_over_true'] or float('nan'):.2f}; "
              f"tall buildings seen {report['tall_buildings_seen']} of {report['tall_buildings_in_horizon']}")
        _wrote(args.plot, args.save_images)
    return 0


def _default_scenario() -> tuple[dict, str]:
    """The embedded default town (the same as data/scenarios/default_town.json, tested)."""
    from pipeline.bundled_worlds import default_scenario

    return default_scenario(), "default town (embedded)"


def _mission(args: argparse.Namespace) -> int:
    from mapping.scenario import parse_scenario
    from mission.mission_loop import Outcome
    from pipeline.files import read_json
    from pipeline.mission_run import run_recorded
    from planning.planner import warm_up

    from pathlib import Path

    from pipeline.files import check_output, free_log_name

    raw, source = (read_json(args.scenario), args.scenario) if args.scenario else _default_scenario()
    if args.log is None:  # the default name: never overwrite an earlier mission's log
        args.log = str(free_log_name("mission.mcap"))
    elif args.scenario and Path(args.log).resolve() == Path(args.scenario).resolve():
        raise InputError("is the scenario file itself", args.log, "--log")
    elif Path(args.log).exists() and not args.force:
        raise InputError("exists; give another name, or --force to replace it", args.log, "--log")
    check_output(args.log, "--log")
    check_output(args.plot, "--plot")
    if args.seed is not None:
        if args.seed < 0:
            raise InputError(f"must be >= 0, got {args.seed}", "command line", "--seed")
        raw = {**raw, "seed": args.seed}
    scenario = parse_scenario(raw, source)
    warm_up()
    say = None if args.json else print
    if say:
        tx, ty = scenario.target
        say(f"mission: {source}; target ({tx:.1f}, {ty:.1f}) m, {math.dist(scenario.start, scenario.target):.0f} m away; "
            f"log {args.log}")
    if args.max_iterations < 1:
        raise InputError(f"must be >= 1, got {args.max_iterations}", "command line", "--max-iterations")
    summary, timings = run_recorded(scenario, raw, args.log, strategy=args.strategy, max_iterations=args.max_iterations,
                                    turn_profile=args.turn_profile, progress=say)
    out = {**summary.to_dict(), "wall_s": timings["total"], "stage_seconds": timings, "log": args.log}
    if args.plot:
        from pipeline.plots import plot_mission

        plot_mission(args.plot, scenario, summary, f"{source}: {summary.outcome.value} ({summary.strategy.value}), "
                     f"{summary.iterations} iterations, {summary.distance_m:.0f} m")
    if args.json:
        for key in ("planned_paths", "flown_tracks"):
            out.pop(key)
        print(json.dumps(out))
    else:
        print(f"outcome: {summary.outcome.value} ({summary.reason})")
        print(f"iterations {summary.iterations}, distance {summary.distance_m:.1f} m, energy used "
              f"{summary.energy_used_j:.0f} J, left {summary.energy_left_j:.0f} J")
        mc = summary.min_clearance_m
        print(f"UAV's minimum distance to the real buildings {mc:.2f} m; maximum tracking error "
              f"{summary.max_tracking_error_m:.2f} m; wall time {timings['total']:.1f} s "
              f"({', '.join(f'{k} {v:.2f} s' for k, v in timings.items() if k != 'total')})")
        _wrote(args.log, args.plot)
    return 0 if summary.outcome in (Outcome.REACHED, Outcome.ENERGY) else EXIT_PLANNING


def _replay(args: argparse.Namespace) -> int:
    from pipeline.replay import replay

    if not __import__("os").path.exists(args.log):
        raise InputError("no such file", args.log)
    rows, ending = replay(args.log, args.stage, args.iteration)
    if args.iteration is not None and not rows:
        raise InputError(f"the log has no iteration {args.iteration}", args.log, "--iteration")
    print(f"{'stage':<14}{'iteration':>10}{'call':>6}{'match':>8}{'max difference':>16}  note")
    for r in rows:
        print(f"{r.stage:<14}{r.iteration:>10}{r.call:>6}{'yes' if r.match else 'NO':>8}{r.max_difference:>16.3g}  {r.note}")
    bad = [r for r in rows if not r.match and "log ends here" not in r.note]
    print(f"{len(rows)} stage calls replayed, {len(bad)} mismatches; {ending}")
    return 1 if bad or not rows else 0


def _log(args: argparse.Namespace) -> int:
    from collections import Counter

    from pipeline.mcap_log import read_log

    if not __import__("os").path.exists(args.log):
        raise InputError("no such file", args.log)
    contents = read_log(args.log)
    counts = Counter((m[0], m[1]) for m in contents.messages)
    print(f"{args.log}: {len(contents.messages)} messages, "
          f"{'complete' if contents.complete else f'truncated ({contents.error})'}")
    for (topic, schema), n in sorted(counts.items()):
        print(f"  {topic:<28} {schema:<26} {n}")
    stages = contents.on("/stage/")
    print(f"iterations: {max((m[2]['iteration'] for m in stages), default=0)}")
    summary = contents.on("/mission/summary")
    if summary:
        s = summary[-1][2]
        print(f"summary: {s['outcome']} ({s['reason']}); {s['iterations']} iterations, {s['distance_m']:.1f} m, "
              f"energy used {s['energy_used_j']:.0f} J, min clearance {s['min_clearance_m']}")
    elif stages:
        last = stages[-1][2]
        print(f"no summary: the mission ended early; last record: {last['stage']} of iteration {last['iteration']}")
    return 0


def _experiments(args: argparse.Namespace) -> int:
    from pathlib import Path

    from pipeline.experiments import run_experiments

    if args.runs is not None and args.runs < 1:
        raise InputError(f"must be >= 1, got {args.runs}", "command line", "--runs")
    if args.workers < 1:
        raise InputError(f"must be >= 1, got {args.workers}", "command line", "--workers")
    held = run_experiments(args.name, Path(args.out), runs=args.runs, seed=args.seed, workers=args.workers,
                           scheduler=args.scheduler, quick=args.quick)
    return 0 if held else 1


def build_parser() -> argparse.ArgumentParser:
    from mission.navigation import Strategy
    from mission.stages import STAGES

    parser = argparse.ArgumentParser(prog="uavplan", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("plan", help="plan a safe path on a world file or a GeoJSON map of buildings")
    p.add_argument("world", nargs="?", help="world JSON file (see README, World file)")
    p.add_argument("--geojson", metavar="FILE", help="building footprints (GeoJSON, WGS84) instead of a world file")
    p.add_argument("--start", metavar="LON,LAT", help="with --geojson: start in degrees (the local frame's origin)")
    p.add_argument("--goal", metavar="LON,LAT", help="with --geojson: goal in degrees")
    p.add_argument("--as", dest="obstacles", choices=("polygons", "rectangles"), default="polygons",
                   help="with --geojson: buildings as polygon sides (default) or minimum rotated rectangles")
    p.add_argument("--pad", type=float, default=0.0, metavar="M",
                   help="with --geojson: widen the planning area (the footprints' bounding box) by M metres")
    p.add_argument("--origin", metavar="LON,LAT", help="with a world file: WGS84 of its (0, 0), for the exports")
    p.add_argument("--rho", type=float, help="safety distance in metres (overrides the file; 10 with --geojson)")
    p.add_argument("--speed", type=float, help="speed in m/s (overrides the file; 7 with --geojson)")
    p.add_argument("--algorithm", choices=("dijkstra", "astar"), default="dijkstra",
                   help="graph search: dijkstra as in the paper (default) or astar (same length, faster)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument("--plot", metavar="FILE.png", help="write a plot of the map and the path")
    p.add_argument("--altitude", type=float, default=15.0, metavar="M",
                   help="flight altitude above home for the exports (default 15 m)")
    p.add_argument("--export-plan", metavar="FILE.plan", help="write a QGroundControl plan")
    p.add_argument("--export-waypoints", metavar="FILE.waypoints", help="write a QGC WPL 110 waypoint file")
    p.add_argument("--export-geojson", metavar="FILE", help="write the path and its rho contour as GeoJSON")
    p.set_defaults(func=_plan)

    b = sub.add_parser("bench", help="benchmarks (ratios against a baseline measured in the same run)")
    b.add_argument("what", choices=("plan", "real", "perceive", "mission", "missions"),
                   help="plan: random and paper worlds against the exhaustive graph build; "
                        "real: Helsinki OSM footprints and a 2000-building synthetic city; "
                        "perceive: rendering and extraction of one capture; "
                        "mission: the default mission's wall time by stage; "
                        "missions: every bundled scenario and seeded towns, strategies side by side")
    b.add_argument("--scenario", default="data/scenarios/default_town.json", help="perceive: the scenario file")
    b.add_argument("--sizes", default="10,30,100,300,1000,3000", help="numbers of rectangles (comma-separated)")
    b.add_argument("--seeds", type=int, default=3, help="random worlds per size (median reported)")
    b.add_argument("--baseline-max-n", type=int, default=100,
                   help="largest N on which the exhaustive baseline runs (its cost grows as N^3)")
    b.add_argument("--dijkstra-max-n", type=int, default=1000,
                   help="largest N on which Dijkstra runs (it settles every vertex)")
    b.add_argument("--peers", action="store_true",
                   help="also run extremitypathfinder on shapely mitre buffers (pip install '.[bench]')")
    b.add_argument("--json", metavar="FILE", help="also write the table as JSON")
    b.add_argument("--strategy", action="append", choices=[st.value for st in Strategy],
                   help="missions: a strategy to run (repeat; default free-space and bug1)")
    b.add_argument("--towns", type=int, default=20, metavar="N", help="missions: seeded random towns (default 20)")
    b.add_argument("--workers", type=int, default=1, metavar="K", help="missions: local processes (default 1)")
    b.add_argument("--scheduler", metavar="ADDRESS", help="missions: run on a Dask distributed cluster at ADDRESS")
    b.add_argument("--out", default="out/bench_missions", metavar="DIR",
                   help="missions: folder for missions.json and missions.png (default out/bench_missions)")
    b.add_argument("--quick", action="store_true", help="missions: 320 x 240 photos (about 4x faster)")
    b.set_defaults(func=_bench)

    m = sub.add_parser("mission", help="fly the whole mission loop on a synthetic town, recorded to MCAP")
    m.add_argument("--scenario", metavar="FILE", help="scenario JSON (default: the embedded default town)")
    m.add_argument("--log", metavar="FILE.mcap",
                   help="the MCAP log (default mission.mcap, or mission-K.mcap if that exists: never overwritten)")
    m.add_argument("--force", action="store_true", help="replace an existing --log")
    m.add_argument("--plot", metavar="FILE.png", help="ground truth, temporary targets, planned and flown paths")
    m.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    m.add_argument("--seed", type=int, help="override the scenario's seed")
    m.add_argument("--strategy", choices=[st.value for st in Strategy], default=Strategy.FREE_SPACE.value,
                   help="the temporary target: free-space (default: plan as if the unseen were free), bug1 "
                        "(Lumelsky-Stepanov, go round what blocks), closest (the paper's step 3 literally)")
    m.add_argument("--turn-profile", action="store_true",
                   help="fly the turn speed profile (slow before sharp turns) instead of constant speed")
    m.add_argument("--max-iterations", type=int, default=100, metavar="K", help="captures at most (default 100)")
    m.set_defaults(func=_mission)

    r = sub.add_parser("replay", help="re-run every recorded stage from its recorded input and compare")
    r.add_argument("log", help="an MCAP log written by uavplan mission")
    r.add_argument("--stage", choices=[name.value for name in STAGES])
    r.add_argument("--iteration", type=int, metavar="K")
    r.set_defaults(func=_replay)

    lg = sub.add_parser("log", help="what a mission log holds: topics, counts, iterations, the summary")
    lg.add_argument("log", help="an MCAP log")
    lg.set_defaults(func=_log)

    c = sub.add_parser("perceive", help="photograph from a pose in a scenario and extract obstacle rectangles")
    c.add_argument("scenario", help="scenario JSON file (see README, Scenario file)")
    c.add_argument("--at", metavar="X,Y", help="the UAV's position in metres (default: the scenario's start)")
    c.add_argument("--json", action="store_true",
                   help="print {rectangles, horizon_m, ..., evaluation} as one JSON object")
    c.add_argument("--plot", metavar="FILE.png", help="the rectangles over the ground truth")
    c.add_argument("--save-images", metavar="DIR", help="write the photos as PNG files")
    c.set_defaults(func=_perceive)

    e = sub.add_parser("experiments", help="reproduce the paper's figures: PNG plots and DIR/NAME.json tables")
    e.add_argument("name", choices=("fig8", "fig9", "fig15", "fig16", "fig12", "fig14", "turns", "all"),
                   help="fig8: APF success vs obstacles; fig9: path lengths and energy; fig15: time vs area; "
                        "fig16: time vs distance; fig12: error vs turning angle; fig14: error vs speed; "
                        "turns: angle x speed grid with and without the turn speed profile; all: every one + index.md")
    e.add_argument("--out", default="out/experiments", metavar="DIR", help="output folder (default out/experiments)")
    e.add_argument("--runs", type=int, metavar="N", help="fig8/fig9 worlds (default 2600, the paper's count)")
    e.add_argument("--seed", type=int, default=0, help="first seed of the random worlds (default 0)")
    e.add_argument("--workers", type=int, default=1, metavar="K", help="local processes (default 1)")
    e.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask distributed cluster at ADDRESS")
    e.add_argument("--quick", action="store_true", help="a small size (each experiment under a minute)")
    e.set_defaults(func=_experiments)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except InputError as e:
        print(f"uavplan: error: {e}", file=sys.stderr)
        return EXIT_INPUT
    except PlanningError as e:
        print(f"uavplan: no plan: {e}", file=sys.stderr)
        return EXIT_PLANNING


if __name__ == "__main__":
    raise SystemExit(main())
