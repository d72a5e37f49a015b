"""``uavplan bench WHAT``: the benchmarks (ratios against a baseline measured in the same run)."""

from __future__ import annotations

import argparse

from uavplan.mapping.errors import InputError

NAME = "bench"
HELP = "benchmarks (ratios against a baseline measured in the same run)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``uavplan bench``'s options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser to add the options to.
    """
    from uavplan.mission.navigation import Strategy
    from uavplan.mission.stages import MapSource
    from uavplan.planning.result import Method

    parser.add_argument("what", choices=("plan", "real", "perceive", "mission", "missions", "tour"),
                        help="plan: random and paper worlds against the exhaustive graph build; "
                             "real: Helsinki OSM footprints and a 2000-building synthetic city; "
                             "perceive: rendering and extraction of one capture; "
                             "mission: the default mission's wall time by stage; "
                             "missions: every bundled scenario and seeded towns, strategies side by side; "
                             "tour: several destinations, Held-Karp against brute force over every order")
    parser.add_argument("--scenario", default="bundled:default_town", help="perceive: the scenario file")
    parser.add_argument("--sizes", default="10,30,100,300,1000,3000", help="numbers of rectangles (comma-separated)")
    parser.add_argument("--seeds", type=int, default=3,
                        help="random worlds per size (median reported); tour: destination draws per size")
    parser.add_argument("--destinations", default="3,5,8,12,16,24", metavar="N,N,...",
                        help="tour: numbers of destinations (brute force up to 8, Held-Karp up to 16)")
    parser.add_argument("--baseline-max-n", type=int, default=100,
                        help="largest N on which the exhaustive baseline runs (its cost grows as N^3)")
    parser.add_argument("--dijkstra-max-n", type=int, default=1000,
                        help="largest N on which Dijkstra runs (it settles every vertex)")
    parser.add_argument("--peers", action="store_true",
                        help="also run extremitypathfinder on shapely mitre buffers (pip install '.[bench]')")
    parser.add_argument("--polygon-sides", default="", metavar="K,K,...",
                        help="plan: also one polygon of K sides (circle, comb, star), growth and peak memory")
    parser.add_argument("--tiny", default="", metavar="N,N,...",
                        help="plan: also N squares of 0.5 m (rho 1 m), growth and peak memory")
    parser.add_argument("--exact", action="store_true",
                        help="plan: also time the exact method (planning.exact.method) where N <= 3000, against A* in the same run")
    parser.add_argument("--bracket", action="store_true",
                        help="plan: bracket the true optimum with extremitypathfinder (inscribed and circumscribed "
                             "rho-offsets) where N <= 30 and on the paper world, and check the exact method inside it")
    parser.add_argument("--json", metavar="FILE", help="also write the table as JSON")
    parser.add_argument("--strategy", action="append", choices=[st.value for st in Strategy],
                        help="missions: a strategy to run (repeat; default free-space and bug1)")
    parser.add_argument("--map", action="append", choices=[m.value for m in MapSource],
                        help="missions: a map source (repeat to compare them side by side; default free-region)")
    parser.add_argument("--method", action="append", choices=[m.value for m in Method],
                        help="missions: a planning method (repeat to compare; default the mission's, exact)")
    parser.add_argument("--towns", type=int, default=20, metavar="N", help="missions: seeded random towns (default 20)")
    parser.add_argument("--workers", type=int, default=1, metavar="K", help="missions: local processes (default 1)")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="missions: run on a Dask distributed cluster at ADDRESS")
    parser.add_argument("--out", default="out/bench_missions", metavar="DIR",
                        help="missions: folder for missions.json and missions.png (default out/bench_missions)")
    parser.add_argument("--quick", action="store_true", help="missions: 320 x 240 photos (about 4x faster)")


def _counts(text: str, flag: str, least: int = 1) -> list[int]:
    """``"10,30,100"`` -> [10, 30, 100] (empty text: none), each a whole number >= ``least``."""
    out = []
    for part in filter(None, (p.strip() for p in text.split(","))):
        try:
            value = int(part)
        except ValueError:
            raise InputError(f"expected whole numbers separated by commas, got {text!r}", "command line", flag) from None
        if value < least:
            raise InputError(f"each must be >= {least}, got {value}", "command line", flag)
        out.append(value)
    return out


def run(args: argparse.Namespace) -> int:
    """Run ``uavplan bench``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit code.
    """
    from uavplan.pipeline.bench.plan import run_plan_bench

    if args.what == "plan":
        sizes = _counts(args.sizes, "--sizes")
        return run_plan_bench(sizes, seeds=args.seeds, peers=args.peers, baseline_max_n=args.baseline_max_n,
                              json_out=args.json, dijkstra_max_n=args.dijkstra_max_n, exact=args.exact,
                              bracket=args.bracket,
                              polygon_sides=_counts(args.polygon_sides, "--polygon-sides", 3),
                              tiny=_counts(args.tiny, "--tiny"))
    if args.what == "mission":
        from uavplan.pipeline.bench.mission_stages import run_mission_bench

        return run_mission_bench(json_out=args.json)
    if args.what == "perceive":
        from uavplan.pipeline.bench.perceive import run_perceive_bench

        return run_perceive_bench(args.scenario, json_out=args.json)
    if args.what == "missions":
        from uavplan.pipeline.bench.missions import run_missions_bench

        if args.workers < 1:
            raise InputError(f"must be >= 1, got {args.workers}", "command line", "--workers")
        return run_missions_bench(strategies=args.strategy, towns=args.towns, workers=args.workers,
                                  scheduler=args.scheduler, out=args.out, quick=args.quick, maps=args.map,
                                  methods=args.method)
    if args.what == "tour":
        from uavplan.pipeline.bench.tour import run_tour_bench

        sizes = _counts(args.destinations, "--destinations")
        if not sizes or args.seeds < 1:
            raise InputError("needs destinations >= 1 and --seeds >= 1", "command line", "--destinations")
        return run_tour_bench(sizes, seeds=args.seeds, json_out=args.json)
    if args.what == "real":
        from uavplan.pipeline.bench.real import run_real_bench

        return run_real_bench(json_out=args.json)
    raise InputError(f"unknown benchmark {args.what!r}", "command line", "bench")
