"""The uavplan command line: the parser from the command modules, errors to exit codes.

Exit codes: 0 success; 1 a claim that did not hold, or a fault outside the input (a full disk,
an output that cannot be written, a closed standard output, memory); 2 bad input (file, field or
value; the message names it); 3 no safe plan (start or goal too close to an obstacle, no
admissible path), or a mission that ended without reaching its target (``no_path``,
``unresolved``, ``iteration_limit``); 130 interrupted (Ctrl-C), 143 terminated (SIGTERM). Every
ending is one line on standard error, never a traceback; what was written stays (a mission's log
is flushed after every message, so it reads up to its last stage).
"""

from __future__ import annotations

import argparse
import os
import sys

from uavplan.mapping.errors import InputError
from uavplan.pipeline.commands import COMMANDS
from uavplan.pipeline.commands.common import EXIT_FAULT, EXIT_INPUT, EXIT_PLANNING
from uavplan.pipeline.signals import Terminated, install, restore
from uavplan.planning.errors import PlanningError  # light: the planning package loads its kernels on use


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The ``uavplan`` parser: one subcommand per module of ``pipeline.commands``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments to be parsed: only the command they name gets its options (a command's
        options import what it runs, so ``uavplan --help`` imports none). None: every command's.

    Returns
    -------
    argparse.ArgumentParser
        The parser.
    """
    parser = argparse.ArgumentParser(prog="uavplan", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    names = {command.NAME for command in COMMANDS}
    wanted = None if argv is None else next((a for a in argv if a in names), "")
    for command in COMMANDS:
        p = sub.add_parser(command.NAME, help=command.HELP, description=command.HELP)
        if wanted is None or command.NAME == wanted:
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
        The exit code (0 done, 1 a claim failed or a fault, 2 bad input, 3 no path, 130
        interrupted, 143 terminated).
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(argv).parse_args(argv)
    previous = install()
    try:
        return args.func(args)
    except InputError as e:
        return _say(f"error: {e}", EXIT_INPUT)
    except PlanningError as e:
        return _say(f"no plan: {e}", EXIT_PLANNING)
    except (KeyboardInterrupt, Terminated) as e:
        return _say(*SIGNAL_ENDINGS[type(e)])
    except BrokenPipeError:  # standard output closed early (| head): say nothing more there
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return _say("standard output closed before the end", EXIT_FAULT)
    except MemoryError:
        return _say("out of memory: the input is larger than this machine can hold (see README, Limits)", EXIT_FAULT)
    except OSError as e:  # a full disk, an output found unwritable only when written
        where = f"{e.filename}: " if e.filename else ""
        return _say(f"error: {where}{e.strerror or e}", EXIT_FAULT)
    except SystemError as e:  # a signal that arrived inside a compiled kernel comes back wrapped
        cause = _signal_in(e)
        if cause is None:
            raise
        return _say(*SIGNAL_ENDINGS[cause])
    finally:
        restore(previous)


SIGNAL_ENDINGS = {
    KeyboardInterrupt: ("interrupted (Ctrl-C); what was written so far is kept", 130),
    Terminated: ("terminated (SIGTERM); what was written so far is kept", 143),
}
"""The signal -> its one line and exit code."""


def _signal_in(error: BaseException) -> type[BaseException] | None:
    """``KeyboardInterrupt`` or ``Terminated`` when ``error`` was caused by Ctrl-C or SIGTERM
    (numba's dispatcher turns a signal raised during a kernel into a SystemError set on top of
    it)."""
    seen = error.__cause__ or error.__context__
    while seen is not None:
        if isinstance(seen, tuple(SIGNAL_ENDINGS)):
            return type(seen)
        seen = seen.__cause__ or seen.__context__
    return None


def _say(message: str, code: int) -> int:
    """One line on standard error (never raising: stderr may be closed too); the exit code."""
    try:
        print(f"uavplan: {message}", file=sys.stderr)
    except OSError:
        pass
    return code


if __name__ == "__main__":
    raise SystemExit(main())
