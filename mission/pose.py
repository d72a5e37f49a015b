"""What the UAV knows of its own pose: the GNSS fix and the heading estimate, drawn from the
scenario's noise model (docs/ARCHITECTURE.md, "Perception").

The photos are rendered at the true pose; the extractor, the map and the planner get the
estimate. The errors are bounded at 3 sigma (a normal distribution truncated there, the
integrity bound a GNSS receiver's protection level stands for), because the extractor's
margins are 3 sigma: a fix outside them is one the UAV would have been told not to trust.
Within the bound every margin earns its keep, and the tests check that no obstacle area is
ever certified free with such errors, over many seeds.
"""

from __future__ import annotations

import math

import numpy as np

BOUND_SIGMAS = 3.0  # the errors are truncated at this many sigma (the extractor's margins)


def pose_error(seed: int, gnss_sigma_m: float, heading_sigma_deg: float) -> tuple[float, float, float]:
    """One seeded draw of the pose estimate's error.

    Parameters
    ----------
    seed : int
        The random seed (nothing else random is read).
    gnss_sigma_m : float
        The GNSS fix's standard deviation per axis (m); 0: exact.
    heading_sigma_deg : float
        The heading estimate's standard deviation (deg); 0: exact.

    Returns
    -------
    dx, dy : float
        The fix minus the true position (m), at most ``BOUND_SIGMAS * gnss_sigma_m`` long.
    dyaw : float
        The heading estimate minus the true heading (rad), at most ``BOUND_SIGMAS`` sigma.

    Examples
    --------
    >>> pose_error(7, 0.0, 0.0)
    (0.0, 0.0, 0.0)
    >>> dx, dy, dyaw = pose_error(7, 0.5, 1.0)
    >>> math.hypot(dx, dy) <= 1.5 and abs(dyaw) <= math.radians(3.0)
    True
    """
    rng = np.random.default_rng([seed, 0x9E57])  # a stream of its own, apart from the photos' noise
    dx = dy = 0.0
    if gnss_sigma_m > 0:
        while True:
            dx, dy = rng.normal(0.0, gnss_sigma_m, 2)
            if math.hypot(dx, dy) <= BOUND_SIGMAS * gnss_sigma_m:
                break
    dyaw = 0.0
    if heading_sigma_deg > 0:
        while True:
            dyaw = float(rng.normal(0.0, math.radians(heading_sigma_deg)))
            if abs(dyaw) <= BOUND_SIGMAS * math.radians(heading_sigma_deg):
                break
    return float(dx), float(dy), dyaw
