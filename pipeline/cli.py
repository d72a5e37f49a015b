"""The ``uavplan`` command line.

Exit codes: 0 success; 2 bad input (file, field or value; the message names it);
3 no safe plan (start or goal too close to an obstacle, no admissible path).
"""

from __future__ import annotations

import argparse
import json
import sys

from mapping.errors import InputError
from planning.errors import PlanningError

EXIT_INPUT, EXIT_PLANNING = 2, 3


def _plan(args: argparse.Namespace) -> int:
    from pipeline.files import load_world
    from planning.graph import build_interest_graph
    from planning.planner import plan, warm_up

    problem = load_world(args.world, rho=args.rho, speed=args.speed)
    warm_up()
    result = plan(problem, args.algorithm)
    if args.plot:
        from pipeline.plots import plot_plan

        graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
        plot_plan(
            args.plot, problem.obstacle_map, problem.start, problem.goal, problem.rho,
            path=result.path, interest_points=graph.points[2:],
            title=f"{args.world}: {result.length_m:.1f} m, min clearance {result.min_clearance_m:.3f} m "
            f"(rho = {problem.rho:g} m), {result.algorithm}",
        )
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        s = result.stats
        print(f"path: {len(result.path)} waypoints, {result.length_m:.2f} m, "
              f"{result.flight_time_s:.1f} s at {result.speed:g} m/s")
        print(f"min clearance: {result.min_clearance_m:.6f} m (rho = {result.rho:g} m)")
        print(f"work: {s.vertices} vertices ({s.dropped_points} of {s.interest_points} interest points dropped), "
              f"{s.expansions} expansions, {s.edges_tested} edges tested, {s.edges_pruned} pruned, "
              f"{s.plan_seconds * 1e3:.2f} ms ({result.algorithm})")
        if args.plot:
            print(f"plot: {args.plot}")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from pipeline.bench_plan import run_plan_bench

    if args.what == "plan":
        sizes = [int(x) for x in args.sizes.split(",")]
        return run_plan_bench(sizes, seeds=args.seeds, peers=args.peers, baseline_max_n=args.baseline_max_n,
                              json_out=args.json, dijkstra_max_n=args.dijkstra_max_n)
    raise InputError(f"unknown benchmark {args.what!r}", "command line", "bench")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="uavplan", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("plan", help="plan a safe path on a world file")
    p.add_argument("world", help="world JSON file (see README, File formats)")
    p.add_argument("--rho", type=float, help="safety distance in metres (overrides the file)")
    p.add_argument("--speed", type=float, help="speed in m/s (overrides the file)")
    p.add_argument("--algorithm", choices=("dijkstra", "astar"), default="dijkstra",
                   help="graph search: dijkstra as in the paper (default) or astar (same length, faster)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument("--plot", metavar="FILE.png", help="write a plot of the map and the path")
    p.set_defaults(func=_plan)

    b = sub.add_parser("bench", help="benchmarks (ratios against a baseline measured in the same run)")
    b.add_argument("what", choices=("plan",), help="plan: the planner against the exhaustive graph build")
    b.add_argument("--sizes", default="10,30,100,300,1000,3000", help="numbers of rectangles (comma-separated)")
    b.add_argument("--seeds", type=int, default=3, help="random worlds per size (median reported)")
    b.add_argument("--baseline-max-n", type=int, default=100,
                   help="largest N on which the exhaustive baseline runs (its cost grows as N^3)")
    b.add_argument("--dijkstra-max-n", type=int, default=1000,
                   help="largest N on which Dijkstra runs (it settles every vertex)")
    b.add_argument("--peers", action="store_true",
                   help="also run extremitypathfinder on shapely mitre buffers (pip install '.[bench]')")
    b.add_argument("--json", metavar="FILE", help="also write the table as JSON")
    b.set_defaults(func=_bench)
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
