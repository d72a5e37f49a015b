"""``uavplan mission``: the whole mission loop on a synthetic town, recorded to MCAP."""

from __future__ import annotations

import argparse
import json
import math

from uavplan.mapping.errors import InputError
from uavplan.pipeline.commands.common import EXIT_PLANNING, wrote

NAME = "mission"
HELP = "fly the whole mission loop on a synthetic town, recorded to MCAP"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``uavplan mission``'s options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser to add the options to.
    """
    from uavplan.mission.mission_loop import MISSION_METHOD
    from uavplan.mission.navigation import Strategy
    from uavplan.mission.stages import MapSource
    from uavplan.planning.result import Method

    parser.add_argument("--scenario", metavar="FILE", help="scenario JSON (default: the embedded default town)")
    town = parser.add_argument_group(
        "a real town",
        "fly over GeoJSON building footprints (WGS84): the scenario (--scenario, or the default "
        "town's) gives the settings, these the town and the places; heights from each feature's "
        "height / building:height / building:levels tags",
    )
    town.add_argument("--geojson", metavar="FILE", help="building footprints (Polygon / MultiPolygon features)")
    town.add_argument("--start", metavar="LON,LAT", help="where the UAV takes off (the local frame's origin)")
    town.add_argument(
        "--target", metavar="LON,LAT", action="append", default=[], help="a destination (repeat for a tour, in order)"
    )
    town.add_argument(
        "--default-height",
        type=float,
        metavar="M",
        help="height of a building without a height tag (default 30 m: taller than the usual "
        "altitude, so an untagged building is an obstacle, never flown over)",
    )
    town.add_argument("--storey-height", type=float, metavar="M", help="metres per building:levels (default 3)")
    town.add_argument(
        "--export-geojson",
        metavar="FILE",
        help="at the end: the known map, the flown track and the temporary targets as GeoJSON (RFC 7946)",
    )
    parser.add_argument(
        "--return-home",
        action="store_true",
        help="come home after the destination (a tour of several always does); the scenario's return_home",
    )
    parser.add_argument("--altitude", type=float, metavar="M", help="override the scenario's flight altitude (m)")
    parser.add_argument("--rho", type=float, metavar="M", help="override the scenario's safety distance rho (m)")
    parser.add_argument("--battery", type=float, metavar="J", help="override the scenario's battery (J, its battery_j)")
    parser.add_argument(
        "--log",
        metavar="FILE.mcap",
        help="the MCAP log (default mission.mcap, or mission-K.mcap if that exists: never overwritten)",
    )
    parser.add_argument("--force", action="store_true", help="replace an existing --log")
    parser.add_argument("--plot", metavar="FILE.png", help="ground truth, temporary targets, planned and flown paths")
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    parser.add_argument("--seed", type=int, help="override the scenario's seed")
    parser.add_argument(
        "--strategy",
        choices=[st.value for st in Strategy],
        default=Strategy.FREE_SPACE.value,
        help="the temporary target: free-space (default: plan as if the unseen were free), bug1 "
        "(Lumelsky-Stepanov, go round what blocks), closest (the paper's step 3 literally)",
    )
    parser.add_argument(
        "--turn-profile",
        action="store_true",
        help="fly the turn speed profile (slow before sharp turns) instead of constant speed",
    )
    parser.add_argument("--max-iterations", type=int, default=100, metavar="K", help="captures at most (default 100)")
    parser.add_argument(
        "--map",
        choices=[m.value for m in MapSource],
        default=MapSource.FREE_REGION.value,
        help="what each view adds to the known map: free-region (default: the certified free "
        "region) or rectangles (the horizon disk less the paper's conservative rectangles)",
    )
    parser.add_argument(
        "--method",
        choices=[m.value for m in Method],
        default=MISSION_METHOD.value,
        help="how legs are planned: exact (default: tangents and arcs, flown on the arcs; measured "
        "better by the mission benchmark) or interest-points (the paper's, with the exact method "
        "where they find no path)",
    )


def embedded_default() -> tuple[dict, str]:
    """The embedded default town (the same as data/scenarios/default_town.json, tested).

    Returns
    -------
    tuple
        (the scenario, its name for messages).
    """
    from uavplan.pipeline.bundled_worlds import default_scenario

    return default_scenario(), "default town (embedded)"


def _town(args: argparse.Namespace, raw, source: str):
    """The scenario with a real town's buildings (``--geojson`` or a scenario's ``"geojson"``
    key), its name for messages, and the town (None for a listed town)."""
    from uavplan.pipeline.town_scenario import geojson_scenario, parse_lonlat, resolve_town

    flags = [f for f in ("start", "default_height", "storey_height") if getattr(args, f) is not None]
    if args.geojson is None:
        if flags or args.target:
            flag = "--" + (flags[0] if flags else "target").replace("_", "-")
            raise InputError("only with --geojson (a scenario file gives its own places)", "command line", flag)
        raw, town = resolve_town(raw, source)
        return raw, source, town
    if args.start is None:
        raise InputError("--geojson needs --start LON,LAT", "command line", "--start")
    start = parse_lonlat(args.start, "--start")
    targets = [parse_lonlat(t, "--target") for t in args.target]
    raw, town = geojson_scenario(
        args.geojson,
        start,
        targets,
        raw,
        default_height=args.default_height,
        storey_height=args.storey_height,
    )
    return raw, args.geojson, town


def run(args: argparse.Namespace) -> int:
    """Run ``uavplan mission``: fly the mission, record it, plot it.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit code: 0 when the mission reached its target (or came home for energy), else
        3.
    """
    from uavplan.mapping.scenario import parse_scenario
    from uavplan.mission.mission_loop import Outcome
    from uavplan.mission.stages import MapSource
    from uavplan.pipeline.files import Outputs, input_path, read_json
    from uavplan.pipeline.log.mcap_log import MissionLog
    from uavplan.pipeline.mission_run import SIMULATED, run_recorded, stage_seconds
    from uavplan.pipeline.town_scenario import town_file
    from uavplan.planning.interest_points.planner import warm_up
    from uavplan.planning.result import Method

    raw, source = (read_json(args.scenario), args.scenario) if args.scenario else embedded_default()
    inputs = {
        "the scenario file": args.scenario,
        "the --geojson map": args.geojson,
        "the scenario's geojson map": town_file(raw, args.scenario),
    }
    outputs = Outputs(
        {"--log": args.log or "mission.mcap", "--plot": args.plot, "--export-geojson": args.export_geojson},
        {role: input_path(f) for role, f in inputs.items() if f},
    )
    raw, source, town = _town(args, raw, source)
    for flag, key in (("altitude", "altitude"), ("rho", "rho"), ("battery", "battery_j")):
        value = getattr(args, flag)
        if value is not None:
            if not (math.isfinite(value) and value > 0):
                raise InputError(f"must be a number > 0, got {value}", "command line", f"--{flag}")
            raw = {**raw, key: value}
    if args.return_home:
        raw = {**raw, "return_home": True}
    if args.seed is not None:
        if not 0 <= args.seed <= 2**63 - 1:
            raise InputError(f"must be a whole number in 0 .. 2^63 - 1, got {args.seed}", "command line", "--seed")
        raw = {**raw, "seed": args.seed}
    scenario = parse_scenario(raw, source)
    if args.max_iterations < 1:
        raise InputError(f"must be >= 1, got {args.max_iterations}", "command line", "--max-iterations")
    # the log is created last of all checks, exclusively: the default name takes the first free
    # mission-K.mcap, a given one exists only with --force and never while another mission writes it
    log = MissionLog(args.log or "mission.mcap", numbered=args.log is None, replace=args.force)
    args.log = str(log.path)
    warm_up()
    say = None if args.json else print
    if say:
        places = "; ".join(
            f"{d.name} ({d.point[0]:.1f}, {d.point[1]:.1f}) m, {math.dist(scenario.start, d.point):.0f} m away"
            for d in scenario.destinations
        )
        say(f"mission: {source}; {'tour: ' if len(scenario.destinations) > 1 else ''}{places}; log {args.log}")
        if town is not None:
            say(f"town: {town.summary()}")
    summary, timings = run_recorded(
        scenario,
        raw,
        log,
        strategy=args.strategy,
        max_iterations=args.max_iterations,
        turn_profile=args.turn_profile,
        map_source=MapSource(args.map),
        method=Method(args.method),
        progress=say,
    )
    stages = stage_seconds(timings)
    speedup = timings[SIMULATED] / timings["total"] if timings["total"] > 0 else math.inf
    out = {
        **summary.to_dict(),
        "wall_s": timings["total"],
        "stage_seconds": stages,
        "mission_s": timings[SIMULATED],
        "log": args.log,
    }
    if args.plot:
        from uavplan.pipeline.exports.plots import plot_mission

        title = (
            f"{source}: {summary.outcome.value} ({summary.strategy.value}, map {summary.map_source.value}), "
            f"{summary.iterations} iterations, {summary.distance_m:.0f} m"
        )
        outputs.write("--plot", lambda png: plot_mission(png, scenario, summary, title))
    if args.export_geojson:
        from uavplan.pipeline.exports.mission_geojson import mission_geojson

        outputs.write_json("--export-geojson", mission_geojson(scenario, summary))
    if args.json:
        for key in ("planned_paths", "flown_tracks"):
            out.pop(key)
        print(json.dumps(out))
    else:
        print(f"outcome: {summary.outcome.value} ({summary.reason})")
        if len(summary.destinations) > 1:
            for e in summary.destinations:
                print(
                    f"  destination {e['index']} {e['name']!r}: {e['status']}"
                    + (f" ({e['reason']})" if e["reason"] else "")
                )
        print(
            f"iterations {summary.iterations}, distance {summary.distance_m:.1f} m, energy used "
            f"{summary.energy_used_j:.0f} J, left {summary.energy_left_j:.0f} J"
        )
        mc = summary.min_clearance_m
        if not summary.flown_tracks:
            print(f"nothing flown; wall time {timings['total']:.1f} s")
        else:
            print(
                f"UAV's minimum distance to the real buildings {mc:.2f} m; maximum tracking error "
                f"{summary.max_tracking_error_m:.2f} m; wall time {timings['total']:.1f} s for "
                f"{timings[SIMULATED]:.0f} s of mission ({speedup:.0f}x faster than it flies; "
                f"{', '.join(f'{k} {v:.2f} s' for k, v in stages.items() if k != 'total')})"
            )
        wrote(args.log, args.plot, args.export_geojson)
    return 0 if summary.outcome in (Outcome.REACHED, Outcome.ENERGY) else EXIT_PLANNING
