"""``uavplan plan``: one planning problem, a world file or GeoJSON footprints; plots and autopilot exports."""

from __future__ import annotations

import argparse

from uavplan.mapping.errors import InputError
from uavplan.pipeline.commands.common import lonlat, wrote
from uavplan.pipeline.commands.plan_output import (
    clearance_text,
    print_json,
    with_boundary_hint,
    write_exports,
)

NAME = "plan"
OUTPUT_FLAGS = ("plot", "export_plan", "export_waypoints", "export_geojson")
"""The options naming files ``uavplan plan`` writes (``args.outputs``: ``pipeline.files.Outputs``)."""
HELP = "plan a safe path on a world file or a GeoJSON map of buildings"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``uavplan plan``'s options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser to add the options to.
    """
    from uavplan.planning.result import Method

    parser.add_argument("world", nargs="?", help="world JSON file (see README, World file)")
    parser.add_argument(
        "--geojson", metavar="FILE", help="building footprints (GeoJSON, WGS84) instead of a world file"
    )
    parser.add_argument(
        "--start", metavar="LON,LAT", help="with --geojson: start in degrees (the local frame's origin)"
    )
    parser.add_argument(
        "--goal",
        metavar="LON,LAT",
        action="append",
        help="with --geojson: goal in degrees; repeat for a tour of several destinations",
    )
    parser.add_argument(
        "--as",
        dest="obstacles",
        choices=("polygons", "rectangles"),
        default="polygons",
        help="with --geojson: buildings as polygon sides (default) or minimum rotated rectangles",
    )
    parser.add_argument(
        "--pad",
        type=float,
        default=0.0,
        metavar="M",
        help="with --geojson: widen the planning area (the footprints' bounding box) by M metres",
    )
    parser.add_argument("--origin", metavar="LON,LAT", help="with a world file: WGS84 of its (0, 0), for the exports")
    parser.add_argument("--rho", type=float, help="safety distance in metres (overrides the file; 10 with --geojson)")
    parser.add_argument("--speed", type=float, help="speed in m/s (overrides the file; 7 with --geojson)")
    parser.add_argument(
        "--algorithm",
        choices=("astar", "dijkstra"),
        default="astar",
        help="graph search: astar (default: the same length as Dijkstra, tested, and far fewer "
        "expansions) or dijkstra as in the paper",
    )
    parser.add_argument(
        "--order",
        choices=("best", "given"),
        default="best",
        help="a tour's order: best (default: the shortest over the planned legs, exact up to "
        "16 destinations) or given (as listed)",
    )
    parser.add_argument("--return-home", action="store_true", help="a tour ends back at the start")
    parser.add_argument(
        "--battery-j",
        type=float,
        metavar="J",
        help="a tour must fit this energy with the way home (else the most destinations that fit)",
    )
    parser.add_argument(
        "--energy-per-m",
        type=float,
        default=80.0,
        metavar="J",
        help="energy per metre flown for --battery-j (default 80 J/m, the paper's)",
    )
    parser.add_argument(
        "--method",
        choices=[m.value for m in Method],
        default=Method.INTEREST_POINTS.value,
        help="interest-points (default: the paper's vertex set, eq. 13) or exact (the shortest "
        "path keeping rho: tangents and arcs round the corners, through any passage >= 2 rho)",
    )
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    parser.add_argument("--plot", metavar="FILE.png", help="write a plot of the map and the path")
    parser.add_argument(
        "--altitude",
        type=float,
        default=15.0,
        metavar="M",
        help="flight altitude above home for the exports (default 15 m)",
    )
    parser.add_argument("--export-plan", metavar="FILE.plan", help="write a QGroundControl plan")
    parser.add_argument("--export-waypoints", metavar="FILE.waypoints", help="write a QGC WPL 110 waypoint file")
    parser.add_argument("--export-geojson", metavar="FILE", help="write the path and its rho contour as GeoJSON")


def load_problem(args: argparse.Namespace):
    """(problem, local frame or None, extra JSON keys, map summary, destinations) from a world
    file or a GeoJSON map; the problem's goal is the first destination.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    tuple
        (problem, local frame or None, extra JSON keys, map summary, destinations).

    Raises
    ------
    InputError
        A bad file, flag or value (named).
    """
    import numpy as np

    from uavplan.mapping.geodesy import LocalFrame, clearance_scale
    from uavplan.mapping.world_file import (
        Destination,
        PlanningProblem,
        check_destinations,
        parse_destinations,
        parse_world,
    )
    from uavplan.pipeline.files import read_json

    if args.geojson:
        from uavplan.mapping.geojson import footprints_from_geojson

        if args.world:
            raise InputError("give either WORLD.json or --geojson FILE, not both", "command line", "plan")
        if not args.goal:
            raise InputError("missing: give the goal (repeat --goal for a tour)", "command line", "--goal")
        start = lonlat(args.start, "--start")
        goals = [lonlat(g, "--goal") for g in args.goal]
        local = LocalFrame(*start)  # the local frame's origin is the mission's start (docs/ARCHITECTURE.md)
        footprints = footprints_from_geojson(
            read_json(args.geojson), local, model=args.obstacles, pad=args.pad, source=args.geojson
        )
        # rho and speed go through the world validator so that bad values are named the same way
        checked = parse_world(
            {"rho": 10.0, "start": [0, 0], "goal": [0, 0]}, "command line", rho=args.rho, speed=args.speed
        )
        destinations = tuple(Destination(f"goal {i}", local.xy(g)) for i, g in enumerate(goals))
        if len(destinations) > 1:
            destinations = check_destinations((0.0, 0.0), destinations, "command line", "--goal")
        # rho widened by the frame's scale over the area, so that every clearance is true on the
        # ground and in the place's UTM zone (mapping.geodesy.clearance_scale); reported back
        # in ground metres (ground_report)
        area = footprints.obstacle_map.boundary  # a GeoJSON map always has one: the footprints' box
        assert area is not None
        scale = clearance_scale([*area, *(d.point for d in destinations)])
        problem = PlanningProblem(
            footprints.obstacle_map, (0.0, 0.0), destinations[0].point, checked.rho * scale, checked.speed
        )
        inside = footprints.obstacle_map.inside_boundary(np.array([problem.start, *(d.point for d in destinations)]))
        for i, ok in enumerate(inside):
            if not ok:
                flag = "--start" if i == 0 else "--goal" if len(destinations) == 1 else f"--goal (destination {i - 1})"
                raise InputError(
                    "lies outside the footprints' bounding box, where nothing is known (widen the area with --pad M)",
                    args.geojson,
                    flag,
                )
        extra = {
            "buildings": footprints.buildings,
            "repaired": list(footprints.repaired),
            "skipped": [{"id": i, "reason": r} for i, r in footprints.skipped],
            "obstacles": args.obstacles,
            "frame": {"clearance_scale": scale, "rho_m": checked.rho, "rho_planned_m": problem.rho},
        }
        return problem, local, extra, footprints.summary(), destinations
    if not args.world:
        raise InputError(
            "give a WORLD.json file or --geojson FILE --start LON,LAT --goal LON,LAT", "command line", "plan"
        )
    if args.start or args.goal:
        raise InputError("--start and --goal go with --geojson; a world file has its own", "command line", "plan")
    raw = read_json(args.world)
    problem = parse_world(raw, args.world, rho=args.rho, speed=args.speed)
    frame = LocalFrame(*lonlat(args.origin, "--origin")) if args.origin else None
    tour = (
        parse_destinations(raw, args.world)
        if isinstance(raw, dict) and "goals" in raw
        else (Destination("goal", problem.goal),)
    )
    return problem, frame, {}, None, tour


def run(args: argparse.Namespace) -> int:
    """Run ``uavplan plan``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit code (0 planned, 3 no path, 2 bad input).
    """
    from uavplan.pipeline.files import Outputs, input_path
    from uavplan.planning.interest_points.graph import build_interest_graph
    from uavplan.planning.interest_points.planner import plan, warm_up
    from uavplan.planning.result import Method

    args.outputs = Outputs(
        {"--" + flag.replace("_", "-"): getattr(args, flag) for flag in OUTPUT_FLAGS},
        {"the world file": input_path(args.world) if args.world else None, "the --geojson map": args.geojson},
    )
    problem, frame, extra, summary, destinations = load_problem(args)
    if not (args.altitude > 0 and args.altitude < 10_000):
        raise InputError(f"must be in (0, 10000) m, got {args.altitude!r}", "command line", "--altitude")
    warm_up()
    if len(destinations) > 1 or args.return_home or args.battery_j is not None:
        from uavplan.pipeline.commands.plan_tour import run_tour

        return run_tour(args, problem, destinations, frame, extra, summary)
    if args.method == Method.EXACT:
        return run_exact(args, problem, frame, extra, summary)
    result = with_boundary_hint(args, lambda: plan(problem, args.algorithm), extra.get("frame"))
    exported = write_exports(args, problem.rho, problem.speed, result.path, frame)
    name = args.geojson or args.world
    if args.plot:
        graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
        credit = "\nbuildings: (c) OpenStreetMap contributors, ODbL" if args.geojson else ""
        title = (
            f"{name}: {result.length_m:.1f} m, min clearance "
            f"{clearance_text(result.min_clearance_m, problem.rho, extra, 3)}, {result.algorithm}{credit}"
        )
        write_plot(args, problem, result.path, title, graph.points[2:])
    if args.json:
        print_json(result.to_dict(), result.path, frame, extra)
    else:
        s = result.stats
        if summary:
            print(f"map: {summary}")
        print(
            f"path: {len(result.path)} waypoints, {result.length_m:.2f} m, "
            f"{result.flight_time_s:.1f} s at {result.speed:g} m/s"
        )
        print(f"min clearance: {clearance_text(result.min_clearance_m, result.rho, extra, 6)}")
        print(
            f"work: {s.vertices} vertices ({s.dropped_points} of {s.interest_points} interest points dropped), "
            f"{s.expansions} expansions, {s.edges_tested} edges tested, {s.edges_pruned} pruned, "
            f"{s.plan_seconds * 1e3:.2f} ms ({result.algorithm})"
        )
        wrote(args.plot, *exported)
    return 0


def write_plot(args: argparse.Namespace, problem, path, title: str, interest_points=None) -> None:
    """``--plot``: the map and the path (and the interest points), written through ``args.outputs``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    problem : PlanningProblem
        The obstacles, start, goal and rho.
    path : sequence of (x, y)
        The path (m).
    title : str
        The plot's title.
    interest_points : ndarray, optional
        The graph's interest points to draw.
    """
    from uavplan.pipeline.exports.plots import plot_plan

    args.outputs.write(
        "--plot",
        lambda png: plot_plan(
            png,
            problem.obstacle_map,
            problem.start,
            problem.goal,
            problem.rho,
            path=path,
            interest_points=interest_points,
            title=title,
        ),
    )


def run_exact(args: argparse.Namespace, problem, frame, extra: dict, summary) -> int:
    """``--method exact``: the shortest rho-keeping path (arcs, and the circumscribed polyline flown).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    frame : LocalFrame or None
        The geographic frame.
    extra : dict
        The map's extra keys.
    summary : str or None
        The map's one-line summary.

    Returns
    -------
    int
        The exit code.
    """
    from uavplan.planning.exact.method import plan_exact

    result = with_boundary_hint(args, lambda: plan_exact(problem), extra.get("frame"))
    exported = write_exports(args, problem.rho, problem.speed, result.path, frame)
    name = args.geojson or args.world
    if args.plot:
        title = (
            f"{name}: exact, {result.length_m:.2f} m ({len(result.arcs)} arcs), min clearance "
            f"{clearance_text(result.min_clearance_m, problem.rho, extra, 3)}"
        )
        write_plot(args, problem, result.path, title)
    if args.json:
        print_json(result.to_dict(), result.path, frame, extra)
        return 0
    if summary:
        print(f"map: {summary}")
    print(
        f"exact path: {result.length_m:.2f} m of segments and {len(result.arcs)} arcs; flown as a polyline of "
        f"{len(result.path)} waypoints, {result.polyline_length_m:.2f} m (outside each arc by <= "
        f"{result.chord_error_m:g} m), {result.flight_time_s:.1f} s at {result.speed:g} m/s"
    )
    print(f"min clearance: {clearance_text(result.min_clearance_m, result.rho, extra, 6)}")
    print(f"work: {result.nodes} nodes, {result.edges} edges, {result.plan_seconds * 1e3:.2f} ms (exact)")
    wrote(args.plot, *exported)
    return 0
