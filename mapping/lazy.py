"""Public names a package imports on first use (PEP 562), so that importing one light module of
it (its errors, its result types) loads nothing heavy."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable
from typing import Any


def lazy_getattr(package: str, public: dict[str, str], renamed: dict[str, str] | None = None) -> Callable[[str], Any]:
    """The module ``__getattr__`` of ``package``: ``public`` maps each name to the module it lives
    in; ``renamed`` a public name to its own name there. A name is imported once, then kept in
    the package's namespace.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    public : dict of str to str
        Public name -> the module it lives in.
    renamed : dict of str to str, optional
        Public name -> the name in that module, where they differ.

    Returns
    -------
    callable
        The ``__getattr__``.
    """
    renamed = renamed or {}

    def __getattr__(name: str) -> Any:
        if name not in public:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(public[name]), renamed.get(name, name))
        setattr(sys.modules[package], name, value)
        return value

    return __getattr__
