"""The uavplan command line: the parser from the command modules, errors to exit codes.

Exit codes: 0 success; 2 bad input (file, field or value; the message names it);
3 no safe plan (start or goal too close to an obstacle, no admissible path), or a mission
that ended without reaching its target (``no_path``, ``unresolved``, ``iteration_limit``).
"""

from __future__ import annotations

import argparse
import sys

from uavplan.mapping.errors import InputError
from uavplan.pipeline.commands import COMMANDS
from uavplan.pipeline.commands.common import EXIT_INPUT, EXIT_PLANNING
from uavplan.planning.errors import PlanningError


def build_parser() -> argparse.ArgumentParser:
    """The ``uavplan`` parser: one subcommand per module of ``pipeline.commands``.

    Returns
    -------
    argparse.ArgumentParser
        The parser.
    """
    parser = argparse.ArgumentParser(prog="uavplan", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        p = sub.add_parser(command.NAME, help=command.HELP)
        command.add_arguments(p)
        p.set_defaults(func=command.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``uavplan``: bad input exits 2 with a message naming the problem, never a traceback.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: the command line's).

    Returns
    -------
    int
        The exit code (0 done, 1 a claim or target failed, 2 bad input, 3 no path).
    """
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
