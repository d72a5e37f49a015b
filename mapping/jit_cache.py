"""Where numba keeps the compiled kernels: a folder keyed by a hash of every source file.

numba's own cache checks only the file of the function it caches, so a kernel that calls a
kernel in another file keeps the old callee after that file changes (this bit us: a fixed
division by zero survived in ``lazy_search``'s cached code). Keying the whole cache on the
sources of every package that compiles makes a stale kernel impossible. ``configure()`` runs
from the ``__init__`` of each such package, before any kernel is defined (numba picks a
kernel's cache folder when the kernel is decorated, so it cannot wait for the first compile).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_COMPILED_PACKAGES = ("planning", "perception", "mission")
_done = False


def source_hash() -> str:
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for package in _COMPILED_PACKAGES:
        for f in sorted((root / package).glob("*.py")):
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def configure() -> None:
    """Point numba's cache at ``$XDG_CACHE_HOME/uavplan/numba-<hash>`` unless the user chose one
    (``NUMBA_CACHE_DIR``). Sets ``numba.config.CACHE_DIR`` only: no environment variable is
    changed, and no folder is made here (numba makes it when it first stores a kernel)."""
    global _done
    if _done:
        return
    _done = True
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "uavplan"
    import numba

    numba.config.CACHE_DIR = str(base / f"numba-{source_hash()}")
