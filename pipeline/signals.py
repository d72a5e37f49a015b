"""Ctrl-C and SIGTERM that are never lost: the handlers remember the signal before raising it.

A signal raised where Python cannot pass it on is printed as "Exception ignored" and dropped:
inside a finalizer, which is where numba's compiler often is when a first run compiles its
kernels (llvmlite disposes of its modules from ``__del__``). A mission interrupted then would
fly on and exit 0. So the handlers record what arrived, and ``raise_pending`` raises it again
at the next safe point (the recorder calls it before every stage).
"""

from __future__ import annotations

import signal
import sys


class Terminated(BaseException):  # like KeyboardInterrupt: no "except Exception" swallows it
    """SIGTERM arrived: the command stops as after Ctrl-C, with its own exit code."""


_pending: list[type[BaseException]] = []
_HOOK = "unraisablehook"  # the key of the previous hook in ``install``'s return value


def _quiet_unraisable(unraisable) -> None:
    """Python's hook for an exception it cannot raise, silent for the signals remembered here
    (they are raised again, as one line, by ``raise_pending``); the rest as before."""
    if isinstance(unraisable.exc_value, (KeyboardInterrupt, Terminated)):
        return
    sys.__unraisablehook__(unraisable)


def _interrupt(signum, frame):
    _pending.append(KeyboardInterrupt)
    raise KeyboardInterrupt


def _terminate(signum, frame):
    _pending.append(Terminated)
    raise Terminated()


def install() -> dict:
    """Install the remembering handlers for SIGINT (unless it is ignored: a command started in
    the background keeps ignoring Ctrl-C) and SIGTERM.

    Returns
    -------
    dict
        The handlers they replace, by signal, and Python's unraisable-exception hook (made
        silent for these signals), for ``restore``.
    """
    _pending.clear()
    previous: dict = {signal.SIGTERM: signal.signal(signal.SIGTERM, _terminate), _HOOK: sys.unraisablehook}
    sys.unraisablehook = _quiet_unraisable
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        previous[signal.SIGINT] = signal.signal(signal.SIGINT, _interrupt)
    return previous


def restore(previous: dict) -> None:
    """Put back the handlers ``install`` replaced, and forget what arrived.

    Parameters
    ----------
    previous : dict
        ``install``'s return value.
    """
    for sig, handler in previous.items():
        if sig == _HOOK:
            sys.unraisablehook = handler
        else:
            signal.signal(sig, handler)
    _pending.clear()


def raise_pending() -> None:
    """Raise the first signal that arrived, if any (again: it may have been dropped where it
    was first raised), and forget it."""
    if _pending:
        raise _pending.pop(0)()
