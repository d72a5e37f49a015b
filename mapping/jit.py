"""``njit`` for every compiled kernel of the project: numba's, with the kernel cache pointed at
the folder keyed by the project's sources first (``mapping.jit_cache``).

numba picks a kernel's cache folder when the kernel is decorated, so the cache must be
configured before the first decoration; taking ``njit`` from here guarantees it wherever the
kernel lives, and leaves packages free to import nothing heavy until a kernel is needed (the
command line starts without numba).
"""

from __future__ import annotations

from uavplan.mapping.jit_cache import configure

configure()

from numba import njit, prange  # noqa: E402 (after the cache is configured)

__all__ = ["njit", "prange"]
