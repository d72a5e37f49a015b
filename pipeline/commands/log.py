"""``uavplan log``: what a mission log holds, or where a mission that died stopped."""

from __future__ import annotations

import argparse

from uavplan.mapping.errors import InputError

NAME = "log"
HELP = "what a mission log holds: topics, counts, iterations, the summary"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``uavplan log``'s options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser to add the options to.
    """
    parser.add_argument("log", help="an MCAP log")


def run(args: argparse.Namespace) -> int:
    """Run ``uavplan log``: what a mission log holds, topic by topic, and how it ended.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        0.

    Raises
    ------
    InputError
        The file is missing, not MCAP, corrupt, or of another producer's shape (the command
        line exits 2).
    """
    from collections import Counter

    from uavplan.pipeline.log import topics
    from uavplan.pipeline.log.mcap_log import read_log, stage_messages, summary_problem

    if not __import__("os").path.exists(args.log):
        raise InputError("no such file", args.log)
    contents = read_log(args.log)
    counts = Counter((m[0], m[1]) for m in contents.messages)
    print(f"{args.log}: {len(contents.messages)} messages, {contents.state}")
    for (topic, schema), n in sorted(counts.items()):
        print(f"  {topic:<28} {schema:<26} {n}")
    stages = [m for _, m in stage_messages(contents, args.log)]
    print(f"iterations: {max((m['iteration'] for m in stages), default=0)}")
    summary = contents.on(topics.SUMMARY)
    if summary:
        s = summary[-1][2]
        problem = summary_problem(s)
        if problem:
            raise InputError(f"not a uavplan mission summary: the message on /mission/summary {problem}", args.log)
        clearance = s.get("min_clearance_m")  # null: nothing flown near a building (infinite)
        near = f"{clearance:.2f} m" if isinstance(clearance, int | float) else "none (no building near a flight)"
        print(
            f"summary: {s['outcome']} ({s['reason']}); {s['iterations']} iterations, {s['distance_m']:.1f} m, "
            f"energy used {s['energy_used_j']:.0f} J, min clearance {near}"
        )
    elif stages:
        last = stages[-1]
        print(f"no summary: the mission ended early; last record: {last['stage']} of iteration {last['iteration']}")
    if contents.corrupt:  # what could be read is shown above; the file itself is damaged
        raise InputError(f"corrupt log: {contents.corrupt}", args.log)
    return 0
