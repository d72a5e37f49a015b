"""``njit`` for every compiled kernel of the project: numba's, with the kernel cache pointed at
the folder keyed by the project's sources first (``mapping.jit_cache``).

numba picks a kernel's cache folder when the kernel is decorated, so the cache must be
configured before the first decoration; taking ``njit`` from here guarantees it wherever the
kernel lives, and leaves packages free to import nothing heavy until a kernel is needed (the
command line starts without numba).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from uavplan.mapping.jit_cache import configure

configure()

import numba  # noqa: E402 (after the cache is configured)

# Typed loosely on purpose: numba's own overloads do not accept options unpacked from a shared
# dict (``@njit(**LEAF)``), and a compiled function is called like the Python one it wraps.
njit: Callable[..., Any] = numba.njit
prange: Callable[..., range] = numba.prange

__all__ = ["njit", "prange"]
