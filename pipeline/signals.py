"""Ctrl-C and SIGTERM that are never lost: the handlers remember the signal before raising it.

A signal raised where Python cannot pass it on is printed as "Exception ignored" and dropped:
inside a finalizer, which is where numba's compiler often is when a first run compiles its
kernels (llvmlite disposes of its modules from ``__del__``). A mission interrupted then would
fly on and exit 0. So the handlers record what arrived, and ``raise_pending`` raises it again
at the next safe point (the recorder calls it before every stage).

Raised inside numba's loading of a cached kernel, a signal can do worse than be dropped: it
leaves the kernel half built, and the next step segfaults (seen: exit -11 with nothing said,
in ``numba.core.codegen``'s ``set_env``, a Ctrl-C during a mission's first ``choose_target``).
So within ``deferring()`` (the recorder wraps each mission stage in it) the first signal is only
remembered, and raised when the stage is done; a second one raises at once, for a stage that
would take too long.
"""

from __future__ import annotations

import contextlib
import signal
import sys
from collections.abc import Callable
from typing import Any


class Terminated(BaseException):  # like KeyboardInterrupt: no "except Exception" swallows it
    """SIGTERM arrived: the command stops as after Ctrl-C, with its own exit code."""


_pending: list[type[BaseException]] = []
_deferring = [0]  # how many ``deferring()`` blocks are open
_replaced_hook = sys.unraisablehook  # the unraisable-exception hook ``install`` replaced


def _quiet_unraisable(unraisable) -> None:
    """Python's hook for an exception it cannot raise, silent for the signals remembered here
    (they are raised again, as one line, by ``raise_pending``); the rest to the hook replaced."""
    if isinstance(unraisable.exc_value, (KeyboardInterrupt, Terminated)):
        return
    _replaced_hook(unraisable)


def _interrupt(signum, frame):
    _pending.append(KeyboardInterrupt)
    if not _deferred():
        raise KeyboardInterrupt


def _terminate(signum, frame):
    _pending.append(Terminated)
    if not _deferred():
        raise Terminated()


def _deferred() -> bool:
    """Whether the signal just remembered waits for the end of a ``deferring()`` block: the
    first one inside it does."""
    return _deferring[0] > 0 and len(_pending) == 1


@contextlib.contextmanager
def deferring():
    """A block a signal does not break into: the first one that arrives is remembered and raised
    when the block ends (a second one at once). The block must be short: a mission stage.

    Yields
    ------
    None
    """
    _deferring[0] += 1
    try:
        yield
    finally:
        _deferring[0] -= 1
    raise_pending()


def install() -> tuple[dict, Callable[[Any], Any]]:
    """Install the remembering handlers for SIGINT (unless it is ignored: a command started in
    the background keeps ignoring Ctrl-C) and SIGTERM, and make Python's unraisable-exception
    hook silent for them.

    Returns
    -------
    tuple
        The handlers replaced, by signal, and the hook replaced, for ``restore``.
    """
    global _replaced_hook
    _pending.clear()
    handlers = {signal.SIGTERM: signal.signal(signal.SIGTERM, _terminate)}
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        handlers[signal.SIGINT] = signal.signal(signal.SIGINT, _interrupt)
    _replaced_hook, sys.unraisablehook = sys.unraisablehook, _quiet_unraisable
    return handlers, _replaced_hook


def restore(previous: tuple[dict, Callable[[Any], Any]]) -> None:
    """Put back what ``install`` replaced, and forget what arrived.

    Parameters
    ----------
    previous : tuple
        ``install``'s return value.
    """
    handlers, hook = previous
    for sig, handler in handlers.items():
        signal.signal(sig, handler)
    sys.unraisablehook = hook
    _pending.clear()


def raise_pending() -> None:
    """Raise the first signal that arrived, if any (again: it may have been dropped where it
    was first raised), and forget it."""
    if _pending:
        raise _pending.pop(0)()
