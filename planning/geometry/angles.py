"""A fast atan2 with a stated error, for the visibility bound's directions.

libm's ``atan2`` was a fifth of the samples in ``perf`` on the synthetic city (a direction per
candidate vertex, per cell and box of the sweep, per cone edge). The bound only needs to know
which bin a direction falls in, with a margin: ``fast_atan2`` is within ``FAST_ATAN2_ERROR``
rad of the true angle (reduced to atan on [0, 1], then an odd polynomial of degree 17 fitted
by least squares on Chebyshev nodes; the test measures its error on four million points), and
every caller widens what it tests, or narrows what it claims, by that much
(``planning.search.visibility_bound``, ``planning.search.lazy_search``).
"""

from __future__ import annotations

import math

from uavplan.mapping.jit import njit

FAST_ATAN2_ERROR = 1e-7  # rad: |fast_atan2 - atan2| stays below this (1.4e-8 measured, plus rounding)

# atan(t) / t as a polynomial in s = t^2 on [0, 1], lowest power first
_C0, _C1, _C2, _C3, _C4 = (
    0.9999999937542189,
    -0.33333137974828336,
    0.199936942952531,
    -0.14211105728583323,
    0.1066748521079997,
)
_C5, _C6, _C7, _C8 = -0.07556895830537136, 0.04327818180682814, -0.01641314871478302, 0.0029327503646273292


@njit(cache=True, inline="always")
def fast_atan2(y: float, x: float) -> float:
    """``atan2(y, x)`` in (-pi, pi] within ``FAST_ATAN2_ERROR`` rad (0 at the origin).

    Parameters
    ----------
    y, x : float
        The vector's components (finite).

    Returns
    -------
    float
        Its direction (rad).
    """
    ax, ay = abs(x), abs(y)
    big = max(ax, ay)
    if big == 0.0:
        return 0.0
    t = min(ax, ay) / big
    s = t * t
    r = t * (_C0 + s * (_C1 + s * (_C2 + s * (_C3 + s * (_C4 + s * (_C5 + s * (_C6 + s * (_C7 + s * _C8))))))))
    if ay > ax:
        r = 0.5 * math.pi - r
    if x < 0.0:
        r = math.pi - r
    return -r if y < 0.0 else r
