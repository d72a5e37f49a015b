"""A point as every record holds it: a pair of Python floats (m, in the local frame).

Positions arrive as numpy rows, lists from JSON or shapely coordinates; the records and their
JSON want ``(x, y)`` of plain floats, so that two equal points compare and encode alike.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import SupportsFloat


def xy(point: Sequence[SupportsFloat]) -> tuple[float, float]:
    """The first two coordinates of ``point`` as ``(x, y)`` floats (m).

    Parameters
    ----------
    point : sequence of float
        A point of two or more coordinates (a numpy row, a list, a tuple).

    Returns
    -------
    tuple of float
        ``(x, y)``.
    """
    return (float(point[0]), float(point[1]))
