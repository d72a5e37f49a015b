"""``uavplan replay``: every recorded stage re-run from its recorded input and compared."""

from __future__ import annotations

import argparse

from uavplan.mapping.errors import InputError

NAME = "replay"
HELP = "re-run every recorded stage from its recorded input and compare"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``uavplan replay``'s options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser to add the options to.
    """
    from uavplan.mission.stages import STAGES

    parser.add_argument("log", help="an MCAP log written by uavplan mission")
    parser.add_argument("--stage", choices=[name.value for name in STAGES])
    parser.add_argument("--iteration", type=int, metavar="K")


def run(args: argparse.Namespace) -> int:
    """Run ``uavplan replay``: every recorded stage again, compared with its record.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit code (1 on a mismatch, 2 for a bad log or iteration).
    """
    from uavplan.pipeline.log.replay import replay

    if not __import__("os").path.exists(args.log):
        raise InputError("no such file", args.log)
    rows, ending = replay(args.log, args.stage, args.iteration)
    if args.iteration is not None and not rows:
        raise InputError(f"the log has no iteration {args.iteration}", args.log, "--iteration")
    print(f"{'stage':<14}{'iteration':>10}{'call':>6}{'match':>8}{'max difference':>16}  note")
    for r in rows:
        print(
            f"{r.stage:<14}{r.iteration:>10}{r.call:>6}{'yes' if r.match else 'NO':>8}"
            f"{r.max_difference:>16.3g}  {r.note}"
        )
    bad = [r for r in rows if not r.match and "log ends here" not in r.note]
    print(f"{len(rows)} stage calls replayed, {len(bad)} mismatches; {ending}")
    return 1 if bad or not rows else 0
