"""What the UAV knows of its own pose: the GNSS fix and the heading estimate, drawn from the
scenario's noise model (docs/ARCHITECTURE.md, "Perception").

The photos are rendered at the true pose; the extractor, the map and the planner get the
estimate. The errors are bounded at 3 sigma (a normal distribution truncated there, the
integrity bound a GNSS receiver's protection level stands for), because the extractor's
margins are 3 sigma: a fix outside them is one the UAV would have been told not to trust.
Within the bound every margin earns its keep, and the tests check that no obstacle area is
ever certified free with such errors, over many seeds.

Two models (the scenario's ``noise.model``): ``independent`` (the default), a fresh draw at
every capture; and ``gauss-markov``, the error a real receiver makes, which wanders slowly: a
first-order Gauss-Markov (Ornstein-Uhlenbeck) process per axis and for the heading, with
correlation times ``gnss_tau_s`` and ``heading_tau_s`` (``gauss_markov_error``). Its marginal is
the same sigma and the same 3-sigma bound, so every margin stays sound; what changes is that
two captures close in time share most of their error (the ground for relative margins, issue 32),
and that a flight's fix carries the same error on between them (``mission.flight.Disturbances``'s
``gnss_start``).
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
        dx, dy = _bounded(rng, np.zeros(2), gnss_sigma_m, gnss_sigma_m)
    dyaw = 0.0
    if heading_sigma_deg > 0:
        (dyaw,) = _bounded(rng, np.zeros(1), math.radians(heading_sigma_deg), math.radians(heading_sigma_deg))
    return float(dx), float(dy), float(dyaw)


def _bounded(rng: np.random.Generator, centre: np.ndarray, spread: float, sigma: float) -> np.ndarray:
    """``centre + spread * w`` (w standard normal, one per coordinate), drawn again until it lies
    within ``BOUND_SIGMAS * sigma`` of zero: the truncation both models share."""
    while True:
        value = centre + spread * rng.standard_normal(len(centre))
        if math.hypot(*value) <= BOUND_SIGMAS * sigma:
            return value


def gauss_markov_error(
    previous: tuple[float, float, float] | None,
    elapsed_s: float | tuple[float, float],
    seed: int,
    sigmas: tuple[float, float],
    taus_s: tuple[float, float],
) -> tuple[float, float, float]:
    """The pose error ``elapsed_s`` after ``previous`` under a first-order Gauss-Markov model.

    Each of dx, dy and dyaw follows ``e' = a e + sqrt(1 - a^2) sigma w`` with ``a = exp(-elapsed /
    tau)`` and w standard normal (seeded): the exact discretisation of an Ornstein-Uhlenbeck
    process, whose stationary sigma is ``sigma``. As ``pose_error``, the result stays within
    ``BOUND_SIGMAS``: a step that would leave the bound is drawn again. Without a previous error
    (the first capture) it is ``pose_error``'s stationary draw.

    Parameters
    ----------
    previous : tuple of float or None
        The error at the previous capture, (dx m, dy m, dyaw rad); None: none yet.
    elapsed_s : float or tuple of float
        Mission time since then (s), >= 0; a pair ``(gnss_s, heading_s)`` when the GNSS error
        was last known at another time than the heading's (the flight carries the GNSS error on,
        not the heading's).
    seed : int
        The random seed of this capture (nothing else random is read).
    sigmas : tuple of float
        ``(gnss_sigma_m, heading_sigma_deg)``: the stationary standard deviations.
    taus_s : tuple of float
        ``(gnss_tau_s, heading_tau_s)``: the correlation times (s), > 0.

    Returns
    -------
    dx, dy : float
        The fix minus the true position (m), at most ``BOUND_SIGMAS * gnss_sigma_m`` long.
    dyaw : float
        The heading estimate minus the true heading (rad), at most ``BOUND_SIGMAS`` sigma.

    Examples
    --------
    >>> gauss_markov_error((0.4, -0.2, 0.01), 0.0, 3, (0.5, 1.0), (60.0, 60.0))
    (0.4, -0.2, 0.01)
    """
    gnss_sigma_m, heading_sigma_deg = sigmas
    if previous is None:
        return pose_error(seed, gnss_sigma_m, heading_sigma_deg)
    rng = np.random.default_rng([seed, 0x6A55])
    gnss_s, heading_s = elapsed_s if isinstance(elapsed_s, tuple) else (elapsed_s, elapsed_s)
    a_g = math.exp(-max(gnss_s, 0.0) / taus_s[0])
    a_h = math.exp(-max(heading_s, 0.0) / taus_s[1])
    dx, dy, dyaw = previous
    if gnss_sigma_m > 0 and a_g < 1.0:
        centre = a_g * np.array(previous[:2])
        dx, dy = _bounded(rng, centre, math.sqrt(1.0 - a_g * a_g) * gnss_sigma_m, gnss_sigma_m)
    sigma_h = math.radians(heading_sigma_deg)
    if sigma_h > 0 and a_h < 1.0:
        (dyaw,) = _bounded(rng, np.array([a_h * previous[2]]), math.sqrt(1.0 - a_h * a_h) * sigma_h, sigma_h)
    return float(dx), float(dy), float(dyaw)
