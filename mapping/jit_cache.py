"""Where numba keeps the compiled kernels: a folder keyed by a hash of every source file.

numba's own cache checks only the file of the function it caches, so a kernel that calls a
kernel in another file keeps the old callee after that file changes (this bit us: a fixed
division by zero survived in ``lazy_search``'s cached code). Keying the whole cache on the
sources of every package that compiles makes a stale kernel impossible. ``configure()`` runs
from the ``__init__`` of each such package, before any kernel is defined (numba picks a
kernel's cache folder when the kernel is decorated). It only sets numba's configuration: no
environment variable, and no folder at import. numba's own locator makes the folder when a
kernel is decorated; ours (``DeferredCacheLocator``) only checks it could, and numba makes it
when it first stores a compiled kernel.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any

_COMPILED_PACKAGES = ("planning", "perception", "mission")
# numba's locators after ours, as it orders them, for a cache folder we cannot make
_FALLBACK_LOCATORS = ("InTreeCacheLocator", "UserWideCacheLocator", "IPythonCacheLocator", "ZipCacheLocator")
_done = False


def _could_make(path: str) -> bool:
    """Whether ``path`` exists as a writable folder or could be made: its nearest existing
    ancestor is a writable folder."""
    p = Path(path)
    while not p.exists() and p != p.parent:
        p = p.parent
    return p.is_dir() and os.access(p, os.W_OK | os.X_OK)


def _deferred_locator():
    from numba.core.caching import UserProvidedCacheLocator

    class DeferredCacheLocator(UserProvidedCacheLocator):
        """numba's locator for ``numba.config.CACHE_DIR``, except that it does not make the
        folder when a kernel is decorated (at import): numba makes it when it first stores a
        compiled kernel (``save_overload`` calls ``ensure_cache_path``)."""

        @classmethod
        def from_function(cls, py_func, py_file):
            if not os.path.exists(py_file):
                return None
            locator = cls(py_func, py_file)
            return locator if _could_make(locator.get_cache_path()) else None

    return DeferredCacheLocator


def __getattr__(name: str):
    """``DeferredCacheLocator`` is built on first use, so importing this module imports no numba."""
    if name == "DeferredCacheLocator":
        return _deferred_locator()
    raise AttributeError(name)


def source_hash() -> str:
    """A hash (16 hex digits) of every source file of the packages that compile kernels.

    Returns
    -------
    str
        The hash.
    """
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for package in _COMPILED_PACKAGES:
        for f in sorted((root / package).rglob("*.py")):
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def configure() -> None:
    """Point numba's cache at ``$XDG_CACHE_HOME/uavplan/numba-<hash>`` unless the user chose one
    (``NUMBA_CACHE_DIR``), found by ``DeferredCacheLocator``.

    Sets ``numba.config.CACHE_DIR`` and ``numba.config.CACHE_LOCATOR_CLASSES`` only (numba >=
    0.68 reads the latter; older versions make the folder at decoration, as they always did):
    no environment variable is changed and no folder is made here.
    """
    global _done
    if _done:
        return
    _done = True
    import numba

    config: Any = numba.config  # its settings are module attributes numba reads when it compiles
    if not os.environ.get("NUMBA_CACHE_DIR"):
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "uavplan"
        config.CACHE_DIR = str(base / f"numba-{source_hash()}")
    if not os.environ.get("NUMBA_CACHE_LOCATOR_CLASSES"):
        config.CACHE_LOCATOR_CLASSES = ",".join((f"{__name__}.DeferredCacheLocator", *_FALLBACK_LOCATORS))
