"""``uavplan bench NAME``: the benchmarks, one sub-command each with its own options (ratios
against a baseline measured in the same run)."""

from __future__ import annotations

import argparse
import math

from uavplan.mapping.errors import InputError

NAME = "bench"
HELP = "benchmarks (ratios against a baseline measured in the same run)"


def _counts(text: str, flag: str, least: int = 1) -> list[int]:
    """``"10,30,100"`` -> [10, 30, 100] (empty text: none), each a whole number >= ``least``."""
    out = []
    for part in filter(None, (p.strip() for p in text.split(","))):
        try:
            value = int(part)
        except ValueError:
            raise InputError(
                f"expected whole numbers separated by commas, got {text!r}", "command line", flag
            ) from None
        if value < least:
            raise InputError(f"each must be >= {least}, got {value}", "command line", flag)
        out.append(value)
    return out


def _json(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", metavar="FILE", help="also write the table as JSON")


def _plan_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--sizes", default="10,30,100,300,1000,3000", help="numbers of rectangles (comma-separated)")
    p.add_argument("--seeds", type=int, default=3, help="random worlds per size (median reported)")
    p.add_argument(
        "--baseline-max-n",
        type=int,
        default=100,
        help="largest N on which the exhaustive baseline runs (its cost grows as N^3)",
    )
    p.add_argument(
        "--dijkstra-max-n", type=int, default=1000, help="largest N on which Dijkstra runs (it settles every vertex)"
    )
    p.add_argument(
        "--peers",
        action="store_true",
        help="also run extremitypathfinder on shapely mitre buffers (pip install '.[bench]')",
    )
    p.add_argument(
        "--polygon-sides",
        default="",
        metavar="K,K,...",
        help="also one polygon of K sides (circle, comb, star), growth and peak memory",
    )
    p.add_argument(
        "--tiny", default="", metavar="N,N,...", help="also N squares of 0.5 m (rho 1 m), growth and peak memory"
    )
    p.add_argument(
        "--growth",
        default="",
        metavar="N,N,...",
        help="also N random rectangles (10 %% covered), each in a fresh process: time and peak memory against N",
    )
    p.add_argument("--plot", metavar="FILE.png", help="the families' time and memory against size, log-log")
    p.add_argument(
        "--exact",
        action="store_true",
        help="also time the exact method (planning.exact.method) where N <= 3000, against A* in the same run",
    )
    p.add_argument(
        "--bracket",
        action="store_true",
        help="bracket the true optimum with extremitypathfinder (inscribed and circumscribed rho-offsets) "
        "where N <= 30 and on the paper world, and check the exact method inside it",
    )
    _json(p)


def _plan(args: argparse.Namespace) -> int:
    from uavplan.pipeline.bench.plan import run_plan_bench
    from uavplan.pipeline.files import check_output

    check_output(args.plot, "--plot")
    check_output(args.json, "--json")

    return run_plan_bench(
        _counts(args.sizes, "--sizes"),
        seeds=args.seeds,
        peers=args.peers,
        baseline_max_n=args.baseline_max_n,
        json_out=args.json,
        dijkstra_max_n=args.dijkstra_max_n,
        exact=args.exact,
        bracket=args.bracket,
        polygon_sides=_counts(args.polygon_sides, "--polygon-sides", 3),
        tiny=_counts(args.tiny, "--tiny"),
        growth=_counts(args.growth, "--growth"),
        plot=args.plot,
    )


def _real(args: argparse.Namespace) -> int:
    from uavplan.pipeline.bench.real import run_real_bench

    return run_real_bench(json_out=args.json)


def _perceive_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", default="bundled:default_town", help="the scenario file (default the default town)")
    _json(p)


def _perceive(args: argparse.Namespace) -> int:
    from uavplan.pipeline.bench.perceive import run_perceive_bench

    return run_perceive_bench(args.scenario, json_out=args.json)


def _registration_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=int, default=1, help="draws the pose error applied to each capture (default 1)")
    _json(p)


def _registration(args: argparse.Namespace) -> int:
    from uavplan.pipeline.bench.registration import run_registration_bench

    return run_registration_bench(seed=args.seed, json_out=args.json)


def _mission_arguments(p: argparse.ArgumentParser) -> None:
    _json(p)
    p.add_argument(
        "--growth",
        default="",
        metavar="N,N,...",
        help="instead: towns of N buildings a block, wall time per iteration against the buildings in view",
    )
    p.add_argument("--seeds", type=int, default=2, help="with --growth: towns per density (default 2)")
    p.add_argument("--plot", metavar="FILE.png", help="with --growth: time against buildings in view, log-log")


def _mission(args: argparse.Namespace) -> int:
    from uavplan.pipeline.bench.mission_stages import run_mission_bench, run_mission_growth
    from uavplan.pipeline.files import check_output

    check_output(args.json, "--json")
    per_block = _counts(args.growth, "--growth")
    if not per_block:
        if args.plot:
            raise InputError("draws the --growth runs: give --growth N,N,...", "command line", "--plot")
        return run_mission_bench(json_out=args.json)
    check_output(args.plot, "--plot")
    if args.seeds < 1:
        raise InputError(f"must be >= 1, got {args.seeds}", "command line", "--seeds")
    return run_mission_growth(per_block, args.seeds, json_out=args.json, plot=args.plot)


def _sweep_arguments(p: argparse.ArgumentParser, out_default: str, files: str) -> None:
    """The options every mission sweep has: strategies, where the runs go, the output folder,
    the photos' size."""
    from uavplan.mission.navigation import Strategy

    p.add_argument(
        "--strategy",
        action="append",
        choices=[st.value for st in Strategy],
        help="a strategy to run (repeat; default free-space and bug1)",
    )
    p.add_argument("--workers", type=int, default=1, metavar="K", help="local processes (default 1)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask distributed cluster at ADDRESS")
    p.add_argument("--out", default=out_default, metavar="DIR", help=f"folder for {files} (default {out_default})")
    p.add_argument("--quick", action="store_true", help="320 x 240 photos (about 4x faster)")


def _check_sweep(args: argparse.Namespace, **counts: int) -> None:
    """``--workers`` and each of ``counts`` (flag name -> value) at least 1; ``--seed-base`` in [0, 2^31)."""
    for flag, value in {"workers": args.workers, **counts}.items():
        if value < 1:
            raise InputError(f"must be >= 1, got {value}", "command line", f"--{flag.replace('_', '-')}")
    if not 0 <= args.seed_base < 2**31:
        raise InputError(f"must be in [0, 2^31), got {args.seed_base}", "command line", "--seed-base")


def _missions_arguments(p: argparse.ArgumentParser) -> None:
    from uavplan.mapping.scenario import CHOICES
    from uavplan.mission.stages import MapSource
    from uavplan.planning.result import Method

    _sweep_arguments(p, "out/bench_missions", "missions.json and missions.png")
    p.add_argument(
        "--map",
        action="append",
        choices=[m.value for m in MapSource],
        help="a map source (repeat to compare them side by side; default free-region)",
    )
    p.add_argument(
        "--method",
        action="append",
        choices=[m.value for m in Method],
        help="a planning method (repeat to compare; default the mission's, exact)",
    )
    p.add_argument(
        "--towns",
        type=int,
        default=None,
        metavar="N",
        help="seeded random towns beside the bundled scenarios (default 20; 0 with --families)",
    )
    p.add_argument(
        "--families",
        metavar="NAME,...",
        help="scene families (mapping.scenes.families; 'all' for every one) instead of the bundled "
        "scenarios, each scene labelled by GEOS on its true buildings",
    )
    p.add_argument(
        "--count",
        type=int,
        default=32,
        metavar="N",
        help="with --families: scenes in all, dealt round the families (default 32)",
    )
    p.add_argument(
        "--seed-base",
        type=int,
        default=0,
        metavar="S",
        help="with --families: the first seed (scene k of a family is seed S + k); "
        "docs/benchmarks.md says which seeds were used while developing",
    )
    p.add_argument("--bundled", action="store_true", help="with --families: the bundled scenarios too, side by side")
    p.add_argument(
        "--noise-model",
        choices=CHOICES["model"],
        help="every scene's noise.model (default: each scene's own; the families' is independent)",
    )


def _missions(args: argparse.Namespace) -> int:
    from uavplan.pipeline.bench.missions import run_missions_bench

    _check_sweep(args, count=args.count)
    families = None
    if args.families:
        from uavplan.mapping.scenes.families import FAMILIES

        families = list(FAMILIES) if args.families == "all" else [f.strip() for f in args.families.split(",")]
        unknown = [f for f in families if f not in FAMILIES]
        if unknown:
            raise InputError(f"unknown families {unknown}; known: {', '.join(FAMILIES)}", "command line", "--families")
    towns = args.towns if args.towns is not None else (0 if families else 20)
    return run_missions_bench(
        strategies=args.strategy,
        towns=towns,
        workers=args.workers,
        scheduler=args.scheduler,
        out=args.out,
        quick=args.quick,
        maps=args.map,
        methods=args.method,
        families=families,
        count=args.count,
        seed_base=args.seed_base,
        bundled=args.bundled or not families,
        noise_model=args.noise_model,
    )


def _widths(text: str) -> list[float]:
    """``"14:30:2"`` (first, last, step) or ``"16,20,24"`` -> the gate widths (m), each > 0."""
    try:
        if ":" in text:
            first, last, step = (float(v) for v in text.split(":"))
            if step <= 0 or last < first:
                raise ValueError
            out = [round(first + k * step, 6) for k in range(int((last - first) / step + 1e-9) + 1)]
        else:
            out = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(
            f"expected FIRST:LAST:STEP (STEP > 0, LAST >= FIRST) or widths separated by commas, got {text!r}",
            "command line",
            "--widths",
        ) from None
    if not out or min(out) <= 0:
        raise InputError(f"needs widths > 0, got {text!r}", "command line", "--widths")
    return out


def _gates_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--widths", default="12:30:1", metavar="W,W,... | FIRST:LAST:STEP", help="gate widths, m")
    p.add_argument("--seeds", type=int, default=3, help="scenes per width (default 3)")
    p.add_argument("--seed-base", type=int, default=0, metavar="S", help="the first seed (default 0)")
    _sweep_arguments(p, "out/bench_gates", "gates.json and gates.png")


def _gates(args: argparse.Namespace) -> int:
    from uavplan.pipeline.bench.gates import run_gates_bench

    widths = _widths(args.widths)
    _check_sweep(args, seeds=args.seeds)
    return run_gates_bench(
        widths,
        seeds=args.seeds,
        strategies=args.strategy,
        workers=args.workers,
        scheduler=args.scheduler,
        out=args.out,
        quick=args.quick,
        seed_base=args.seed_base,
    )


def _tour_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--destinations",
        default="3,5,8,12,16,24",
        metavar="N,N,...",
        help="numbers of destinations (brute force up to 8, Held-Karp up to 16)",
    )
    p.add_argument("--seeds", type=int, default=3, help="destination draws per size")
    _json(p)


def _tour(args: argparse.Namespace) -> int:
    from uavplan.pipeline.bench.tour import run_tour_bench

    sizes = _counts(args.destinations, "--destinations")
    if not sizes or args.seeds < 1:
        raise InputError("needs destinations >= 1 and --seeds >= 1", "command line", "--destinations")
    return run_tour_bench(sizes, seeds=args.seeds, json_out=args.json)


def _towns_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seeds", type=int, default=4, help="towns (default 4)")
    p.add_argument("--seed-base", type=int, default=0, metavar="S", help="the first seed (default 0)")
    p.add_argument("--buildings", type=int, default=2000, metavar="N", help="footprints per town (default 2000)")
    p.add_argument("--distance", type=float, default=1200.0, metavar="M", help="the far mission's distance (m)")
    _sweep_arguments(p, "out/bench_towns", "towns.json")


def _towns(args: argparse.Namespace) -> int:
    from uavplan.pipeline.bench.towns import run_towns_bench

    _check_sweep(args, seeds=args.seeds, buildings=args.buildings)
    if not (math.isfinite(args.distance) and args.distance > 0):
        raise InputError(f"must be a number > 0, got {args.distance}", "command line", "--distance")
    return run_towns_bench(
        list(range(args.seed_base, args.seed_base + args.seeds)),
        buildings=args.buildings,
        strategies=args.strategy,
        workers=args.workers,
        scheduler=args.scheduler,
        out=args.out,
        quick=args.quick,
        distance_m=args.distance,
    )


BENCHES = {  # name -> (help, add its options, run it)
    "plan": ("random and paper worlds against the exhaustive graph build", _plan_arguments, _plan),
    "real": ("Helsinki OSM footprints and a 2000-building synthetic city", _json, _real),
    "perceive": (
        "rendering and extraction of one capture, tightness over the bundled scenarios",
        _perceive_arguments,
        _perceive,
    ),
    "registration": (
        "captures' wall points aligned to the true walls: the bound registration gives against today's pose margin",
        _registration_arguments,
        _registration,
    ),
    "mission": ("the default mission's wall time by stage", _mission_arguments, _mission),
    "missions": (
        "bundled scenarios, seeded towns or scene families: strategies side by side against GEOS labels",
        _missions_arguments,
        _missions,
    ),
    "tour": ("several destinations, Held-Karp against brute force over every order", _tour_arguments, _tour),
    "gates": (
        "gates of each width: where this camera and noise certify and prove, beside the labels' band",
        _gates_arguments,
        _gates,
    ),
    "towns": (
        "seeded real-like towns of thousands of footprints: a kilometre across, a walled courtyard, against GEOS",
        _towns_arguments,
        _towns,
    ),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``uavplan bench``'s sub-commands, one per benchmark, each with its own options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser to add the options to.
    """
    sub = parser.add_subparsers(dest="what", required=True, metavar="NAME")
    for name, (text, arguments, _) in BENCHES.items():
        arguments(sub.add_parser(name, help=text, description=text))


def run(args: argparse.Namespace) -> int:
    """Run ``uavplan bench NAME``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit code.
    """
    return BENCHES[args.what][2](args)
