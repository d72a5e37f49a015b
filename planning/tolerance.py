"""The one tolerance of every ">= rho" comparison in the project.

Good paths touch the rho offsets exactly: interest points sit at exactly rho from a
neighbouring side and admissible edges run at exactly rho along a side, so a computed distance
of ``rho - 1e-13`` must still count as ``>= rho``. A distance ``d`` is clear of rho when
``d >= rho * (1 - RHO_RTOL)``; everything in `planning` and the tests uses this rule.
"""

RHO_RTOL = 1e-9


def clearance_floor(rho: float) -> float:
    """The smallest distance (m) that still counts as ``>= rho``."""
    return rho * (1.0 - RHO_RTOL)


def is_clear(distance: float, rho: float) -> bool:
    """True when ``distance`` (m) counts as ``>= rho`` under the stated tolerance."""
    return distance >= clearance_floor(rho)
