"""``uavplan plan``: one planning problem, a world file or GeoJSON footprints; plots and autopilot exports."""

from __future__ import annotations

import argparse
import json

from mapping.errors import InputError
from planning.result import Method
from pipeline.commands.common import lonlat, wrote
from planning.errors import PlanningError, StartTooCloseError

NAME = "plan"
HELP = "plan a safe path on a world file or a GeoJSON map of buildings"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``uavplan plan``'s options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser to add the options to.
    """
    parser.add_argument("world", nargs="?", help="world JSON file (see README, World file)")
    parser.add_argument("--geojson", metavar="FILE", help="building footprints (GeoJSON, WGS84) instead of a world file")
    parser.add_argument("--start", metavar="LON,LAT", help="with --geojson: start in degrees (the local frame's origin)")
    parser.add_argument("--goal", metavar="LON,LAT", action="append",
                        help="with --geojson: goal in degrees; repeat for a tour of several destinations")
    parser.add_argument("--as", dest="obstacles", choices=("polygons", "rectangles"), default="polygons",
                        help="with --geojson: buildings as polygon sides (default) or minimum rotated rectangles")
    parser.add_argument("--pad", type=float, default=0.0, metavar="M",
                        help="with --geojson: widen the planning area (the footprints' bounding box) by M metres")
    parser.add_argument("--origin", metavar="LON,LAT", help="with a world file: WGS84 of its (0, 0), for the exports")
    parser.add_argument("--rho", type=float, help="safety distance in metres (overrides the file; 10 with --geojson)")
    parser.add_argument("--speed", type=float, help="speed in m/s (overrides the file; 7 with --geojson)")
    parser.add_argument("--algorithm", choices=("astar", "dijkstra"), default="astar",
                        help="graph search: astar (default: the same length as Dijkstra, tested, and far fewer "
                             "expansions) or dijkstra as in the paper")
    parser.add_argument("--order", choices=("best", "given"), default="best",
                        help="a tour's order: best (default: the shortest over the planned legs, exact up to "
                             "16 destinations) or given (as listed)")
    parser.add_argument("--return-home", action="store_true", help="a tour ends back at the start")
    parser.add_argument("--battery-j", type=float, metavar="J",
                        help="a tour must fit this energy with the way home (else the most destinations that fit)")
    parser.add_argument("--energy-per-m", type=float, default=80.0, metavar="J",
                        help="energy per metre flown for --battery-j (default 80 J/m, the paper's)")
    parser.add_argument("--method", choices=[m.value for m in Method], default=Method.INTEREST_POINTS.value,
                        help="interest-points (default: the paper's vertex set, eq. 13) or exact (the shortest "
                             "path keeping rho: tangents and arcs round the corners, through any passage >= 2 rho)")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    parser.add_argument("--plot", metavar="FILE.png", help="write a plot of the map and the path")
    parser.add_argument("--altitude", type=float, default=15.0, metavar="M",
                        help="flight altitude above home for the exports (default 15 m)")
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
    from mapping.geodesy import LocalFrame
    from mapping.world_file import Destination, PlanningProblem, check_destinations, parse_destinations, parse_world
    from pipeline.files import read_json

    if args.geojson:
        from mapping.geojson import footprints_from_geojson

        if args.world:
            raise InputError("give either WORLD.json or --geojson FILE, not both", "command line", "plan")
        if not args.goal:
            raise InputError("missing: give the goal (repeat --goal for a tour)", "command line", "--goal")
        start = lonlat(args.start, "--start")
        goals = [lonlat(g, "--goal") for g in args.goal]
        frame = LocalFrame(*start)  # the local frame's origin is the mission's start (docs/ARCHITECTURE.md)
        footprints = footprints_from_geojson(read_json(args.geojson), frame, model=args.obstacles, pad=args.pad,
                                             source=args.geojson)
        # rho and speed go through the world validator so that bad values are named the same way
        checked = parse_world({"rho": 10.0, "start": [0, 0], "goal": [0, 0]}, "command line", rho=args.rho, speed=args.speed)
        destinations = [Destination(f"goal {i}", frame.xy(g)) for i, g in enumerate(goals)]
        if len(destinations) > 1:
            destinations = check_destinations((0.0, 0.0), destinations, "command line", "--goal")
        problem = PlanningProblem(footprints.obstacle_map, (0.0, 0.0), destinations[0].point, checked.rho,
                                  checked.speed)
        inside = footprints.obstacle_map.inside_boundary([problem.start, *(d.point for d in destinations)])
        for i, ok in enumerate(inside):
            if not ok:
                flag = "--start" if i == 0 else "--goal" if len(destinations) == 1 else f"--goal (destination {i - 1})"
                raise InputError("lies outside the footprints' bounding box, where nothing is known "
                                 "(widen the area with --pad M)", args.geojson, flag)
        extra = {"buildings": footprints.buildings, "repaired": list(footprints.repaired),
                 "skipped": [{"id": i, "reason": r} for i, r in footprints.skipped], "obstacles": args.obstacles}
        return problem, frame, extra, footprints.summary(), destinations
    if not args.world:
        raise InputError("give a WORLD.json file or --geojson FILE --start LON,LAT --goal LON,LAT", "command line", "plan")
    if args.start or args.goal:
        raise InputError("--start and --goal go with --geojson; a world file has its own", "command line", "plan")
    raw = read_json(args.world)
    problem = parse_world(raw, args.world, rho=args.rho, speed=args.speed)
    frame = LocalFrame(*lonlat(args.origin, "--origin")) if args.origin else None
    tour = parse_destinations(raw, args.world) if isinstance(raw, dict) and "goals" in raw else \
        (Destination("goal", problem.goal),)
    return problem, frame, {}, None, tour


def write_exports(args: argparse.Namespace, rho: float, speed: float, path, frame, places=()) -> list[str]:
    """The ``--export-*`` files of a path (a tour's whole path, its destinations as ``places``).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    rho : float
        The safety distance rho (m).
    speed : float
        Cruise speed (m/s).
    path : sequence of (x, y)
        The path (m).
    frame : LocalFrame or None
        The geographic frame (None: a world file in metres).
    places : sequence
        Destinations to mark, ((properties, (x, y)), ...).

    Returns
    -------
    list of str
        The files written.
    """
    from pipeline import autopilot_export as ax
    from pipeline.files import write_json

    wanted = [f for f in (args.export_plan, args.export_waypoints, args.export_geojson) if f]
    if not wanted:
        return []
    if frame is None:
        raise InputError("exports need geographic coordinates: use --geojson, or give the world file's "
                         "origin with --origin LON,LAT", "command line", "--export-*")
    path_lonlat = [frame.lonlat(p) for p in path]
    if args.export_plan:
        write_json(args.export_plan, ax.qgc_plan(path_lonlat, args.altitude, speed))
    if args.export_waypoints:
        from pathlib import Path

        Path(args.export_waypoints).write_text(ax.qgc_wpl(path_lonlat, args.altitude), encoding="utf-8")
    if args.export_geojson:
        write_json(args.export_geojson, ax.path_geojson(path, rho, frame, places))
    return wanted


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
    from planning.graph import build_interest_graph
    from planning.planner import plan, warm_up

    from pipeline.files import check_output

    for flag in ("plot", "export_plan", "export_waypoints", "export_geojson"):
        check_output(getattr(args, flag), "--" + flag.replace("_", "-"))
    problem, frame, extra, summary, destinations = load_problem(args)
    if not (args.altitude > 0 and args.altitude < 10_000):
        raise InputError(f"must be in (0, 10000) m, got {args.altitude!r}", "command line", "--altitude")
    warm_up()
    if len(destinations) > 1 or args.return_home or args.battery_j is not None:
        from pipeline.tour_report import run_tour

        return run_tour(args, problem, destinations, frame, extra, summary)
    if args.method == Method.EXACT:
        return run_exact(args, problem, frame, extra, summary)
    result = with_boundary_hint(args, lambda: plan(problem, args.algorithm))
    exported = write_exports(args, problem.rho, problem.speed, result.path, frame)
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
        print_json(result.to_dict(), result.path, frame, extra)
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
        wrote(args.plot, *exported)
    return 0


def with_boundary_hint(args: argparse.Namespace, planning):
    """``planning()``, with a start too close to a GeoJSON map's bounding box told how to fix it.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    planning : callable
        The planning call.

    Returns
    -------
    object
        What ``planning()`` returns.

    Raises
    ------
    InputError
        The start is too close to the GeoJSON map's box (says which flag to use).
    """
    try:
        return planning()
    except StartTooCloseError as e:
        if args.geojson and e.obstacle == "boundary":
            raise PlanningError(f"{e}; the boundary is the footprints' bounding box: widen it with --pad M") from None
        raise


def print_json(out: dict, path, frame, extra: dict) -> None:
    """``--json``: the result, ``path_lonlat`` when there is a geographic frame, the map's extras.

    Parameters
    ----------
    out : dict
        The result's JSON.
    path : sequence of (x, y)
        The path (m).
    frame : LocalFrame or None
        The geographic frame.
    extra : dict
        The map's extra keys.
    """
    if frame is not None:
        out["path_lonlat"] = [list(frame.lonlat(p)) for p in path]
    out.update(extra)
    print(json.dumps(out))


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
    from planning.exact import plan_exact

    result = with_boundary_hint(args, lambda: plan_exact(problem))
    exported = write_exports(args, problem.rho, problem.speed, result.path, frame)
    name = args.geojson or args.world
    if args.plot:
        from pipeline.plots import plot_plan

        plot_plan(args.plot, problem.obstacle_map, problem.start, problem.goal, problem.rho, path=result.path,
                  title=f"{name}: exact, {result.length_m:.2f} m ({len(result.arcs)} arcs), min clearance "
                        f"{result.min_clearance_m:.3f} m (rho = {problem.rho:g} m)")
    if args.json:
        print_json(result.to_dict(), result.path, frame, extra)
        return 0
    if summary:
        print(f"map: {summary}")
    print(f"exact path: {result.length_m:.2f} m of segments and {len(result.arcs)} arcs; flown as a polyline of "
          f"{len(result.path)} waypoints, {result.polyline_length_m:.2f} m (outside each arc by <= "
          f"{result.chord_error_m:g} m), {result.flight_time_s:.1f} s at {result.speed:g} m/s")
    print(f"min clearance: {result.min_clearance_m:.6f} m (rho = {result.rho:g} m)")
    print(f"work: {result.nodes} nodes, {result.edges} edges, {result.plan_seconds * 1e3:.2f} ms (exact)")
    wrote(args.plot, *exported)
    return 0
