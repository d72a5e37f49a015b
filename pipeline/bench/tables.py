"""Plain-text tables for the benchmarks: a header, a rule, then aligned rows."""

from __future__ import annotations

import math

import numpy as np


def print_table(table: list[list[str]]) -> None:
    """Print ``table`` (its first row the header): the first column left-aligned, the rest right.

    Parameters
    ----------
    table : list of list of str
        The rows.
    """
    widths = [max(len(row[i]) for row in table) for i in range(len(table[0]))]
    for i, row in enumerate(table):
        print("  ".join(c.ljust(w) if j == 0 else c.rjust(w) for j, (c, w) in enumerate(zip(row, widths))))
        if i == 0:
            print("  ".join("-" * w for w in widths))


def seconds(x) -> str:
    """A time for a table: ``12.34 ms`` below a second, ``1.23 s`` above, ``-`` for none.

    Parameters
    ----------
    x : float or None
        Seconds.

    Returns
    -------
    str
        The text.
    """
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x * 1e3:.2f} ms" if x < 1 else f"{x:.2f} s"


def growth_exponent(sizes, times) -> float:
    """Least-squares k of time ~ size^k over the points with a time (nan with fewer than two).

    Parameters
    ----------
    sizes : sequence of float
        The sizes.
    times : sequence of float or None
        The times (s).

    Returns
    -------
    float
        The exponent.
    """
    pts = [(math.log(n), math.log(t)) for n, t in zip(sizes, times) if t]
    if len(pts) < 2:
        return math.nan
    x, y = np.array(pts).T
    return float(np.polyfit(x, y, 1)[0])
