"""``uavplan experiments NAME``: the paper's figures and the flight experiments."""

from __future__ import annotations

import argparse

from uavplan.mapping.errors import InputError

NAME = "experiments"
HELP = "reproduce the paper's figures: PNG plots and DIR/NAME.json tables"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``uavplan experiments``' options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser to add the options to.
    """
    from uavplan.pipeline.experiments.catalog import NAMES

    parser.add_argument(
        "name",
        choices=NAMES,
        help="fig8: APF success vs obstacles; fig9: path lengths and energy; fig15: time vs area; "
        "fig16: time vs distance; fig12: error vs turning angle; fig14: error vs speed; "
        "turns: angle x speed grid with and without the turn speed profile; all: every one + index.md",
    )
    parser.add_argument(
        "--out", default="out/experiments", metavar="DIR", help="output folder (default out/experiments)"
    )
    parser.add_argument("--runs", type=int, metavar="N", help="fig8/fig9 worlds (default 2600, the paper's count)")
    parser.add_argument("--seed", type=int, default=0, help="first seed of the random worlds (default 0)")
    parser.add_argument("--workers", type=int, default=1, metavar="K", help="local processes (default 1)")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask distributed cluster at ADDRESS")
    parser.add_argument("--quick", action="store_true", help="a small size (each experiment under a minute)")


def run(args: argparse.Namespace) -> int:
    """Run ``uavplan experiments``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit code (1 when a claim did not hold).
    """
    from pathlib import Path

    from uavplan.pipeline.experiments.catalog import run_experiments

    if args.runs is not None and args.runs < 1:
        raise InputError(f"must be >= 1, got {args.runs}", "command line", "--runs")
    if args.workers < 1:
        raise InputError(f"must be >= 1, got {args.workers}", "command line", "--workers")
    held = run_experiments(
        args.name,
        Path(args.out),
        runs=args.runs,
        seed=args.seed,
        workers=args.workers,
        scheduler=args.scheduler,
        quick=args.quick,
    )
    return 0 if held else 1
