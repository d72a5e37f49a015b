"""The one tolerance of every ">= rho" comparison in the project.

Good paths touch the rho offsets exactly: interest points sit at exactly rho from a
neighbouring side and admissible edges run at exactly rho along a side, so a computed distance
of ``rho - 1e-13`` must still count as ``>= rho``. A distance ``d`` is clear of rho when
``d >= rho * (1 - RHO_RTOL)``; everything in `planning` and the tests uses this rule.
"""

RHO_RTOL = 1e-9

# Margins that make a shortcut err on the side of doing the exact test (never of skipping one).
BOUND_RTOL = 1e-6  # the visibility bound's radius sits this far (relative) below the clearance floor
CELL_REACH_RTOL = 1e-6  # a side is listed in every cell its rho-capsule, grown this much, reaches
CONVEX_AREA_RTOL = 1e-9  # a polygon is convex when its hull's area exceeds its own by at most this


def bound_radius(floor_d: float) -> float:
    """The radius (m) of the visibility bound's cones: a little below the clearance floor
    ``floor_d``, so that a bound is a certain block of eq. (9), never a rounding guess.

    Parameters
    ----------
    floor_d : float
        The clearance floor (m), ``planning.tolerance.clearance_floor(rho)``: eq. (9) holds
        at distances >= it.

    Returns
    -------
    float
        ``floor_d * (1 - BOUND_RTOL)`` (m).
    """
    return floor_d * (1.0 - BOUND_RTOL)


def cell_reach(rho: float, cell: float) -> float:
    """How far (m) past a side the side index lists it: a little beyond rho (and a billionth
    of a ``cell``), so that border cases fall inside a cell's list, never outside.

    Parameters
    ----------
    rho : float
        The safety distance rho (m).
    cell : float
        The grid's cell size (m).

    Returns
    -------
    float
        The reach (m).
    """
    return rho * (1.0 + CELL_REACH_RTOL) + 1e-9 * cell


def clearance_floor(rho: float) -> float:
    """The smallest distance (m) that still counts as ``>= rho``.

    Parameters
    ----------
    rho : float
        The safety distance rho (m).

    Returns
    -------
    float
        ``rho * (1 - RHO_RTOL)`` (m).
    """
    return rho * (1.0 - RHO_RTOL)


def is_clear(distance: float, rho: float) -> bool:
    """True when ``distance`` (m) counts as ``>= rho`` under the stated tolerance.

    Parameters
    ----------
    distance : float
        A computed distance (m).
    rho : float
        The safety distance rho (m).

    Returns
    -------
    bool
        Whether it counts as ``>= rho``.
    """
    return distance >= clearance_floor(rho)
