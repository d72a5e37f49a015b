"""Slowing down at turns (the paper's conclusion, made concrete): a speed profile for V(t).

At a vertex where the path turns by theta, V's velocity jumps by ``2 c sin(theta / 2)`` at
corner speed c, and the UAV, limited in tilt and lagging in attitude, overshoots. For each
vertex this module finds the largest corner speed c <= v whose tracking error stays within
the budget, by simulating that corner alone with the flight model of ``mission.flight``
(bisection on c), and lets V slow down to c at ``accel`` before
the vertex and speed up after it; the corner is simulated with that very slowing and speeding up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavplan.mission.flight import Controller, Multirotor, _integrate, response_of
from uavplan.mission.virtual_point import SpeedProfile, constant_speed, sample


def turning_angles(path) -> np.ndarray:
    """Deflection (rad, 0 = straight on, pi = reversal) at each interior vertex.

    Parameters
    ----------
    path : sequence of (x, y)
        The path (m).

    Returns
    -------
    ndarray, shape (K - 2,)
        The deflections (rad).
    """
    p = np.asarray(path, dtype=float)
    if len(p) < 3:
        return np.zeros(0)
    a, b = p[1:-1] - p[:-2], p[2:] - p[1:-1]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = (a * b).sum(axis=1)
    return np.abs(np.arctan2(cross, dot))


def corner_error(
    c: float, theta: float, speed: float, accel: float, vehicle: Multirotor, controller: Controller, dt: float = 0.01
) -> float:
    """Peak tracking error (m) through one turn of ``theta`` rad taken at corner speed ``c``.

    The UAV arrives in steady flight at ``speed``; V slows to ``c`` at ``accel`` before the
    vertex and speeds up again after it, exactly as the profile will fly it.

    Parameters
    ----------
    c : float
        The corner speed (m/s).
    theta : float
        The turn (rad).
    speed : float
        Cruise speed (m/s).
    accel : float
        V's deceleration and acceleration (m/s^2).
    vehicle : Multirotor
        The vehicle's limits.
    controller : Controller
        The position controller's gains.
    dt : float
        The simulation step (s).

    Returns
    -------
    float
        The error (m).
    """
    ramp = (speed**2 - c**2) / (2.0 * accel)
    settle = 4.0 + 3.0 * speed / vehicle.max_accel + 4.0 / controller.kp
    legs = (ramp + speed * 0.5, ramp + speed * settle)
    path = np.array([[-legs[0], 0.0], [0.0, 0.0], [legs[1] * math.cos(theta), legs[1] * math.sin(theta)]])
    _, ref_pos, ref_vel = sample(path, SpeedProfile(speed, accel, (speed, c, speed)), dt)
    ref_vel[0] = (speed, 0.0)
    zeros = np.zeros((len(ref_pos), 2))
    uav = _integrate(ref_pos, ref_vel, dt, ref_pos[0], ref_vel[0], response_of(vehicle, controller), zeros, zeros)
    return float(np.hypot(*(ref_pos - uav).T).max())


def corner_speed(
    theta: float, speed: float, e_max: float, accel: float, vehicle: Multirotor, controller: Controller
) -> float:
    """The largest c in [0, speed] with ``corner_error(c, ...) <= e_max`` (bisection to 1 cm/s).

    Parameters
    ----------
    theta : float
        The turn (rad).
    speed : float
        Cruise speed (m/s).
    e_max : float
        The error budget (m).
    accel : float
        V's deceleration and acceleration (m/s^2).
    vehicle : Multirotor
        The vehicle's limits.
    controller : Controller
        The position controller's gains.

    Returns
    -------
    float
        The corner speed (m/s).
    """

    def ok(c):
        return corner_error(c, theta, speed, accel, vehicle, controller) <= e_max

    if ok(speed):
        return speed
    lo, hi = 0.0, speed
    while hi - lo > 0.01:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


@dataclass(frozen=True)
class TurnPlan:
    """The profile and what it costs: per vertex, the corner speed and where slowing starts."""

    profile: SpeedProfile
    turning_angles_rad: tuple[float, ...]
    corner_speeds: tuple[float, ...]
    slow_down_before_m: tuple[float, ...]  # distance before each interior vertex where V starts slowing
    time_constant_s: float  # flight time of V with the paper's constant speed
    time_profile_s: float  # flight time of V with this profile

    @property
    def time_cost_s(self) -> float:
        return self.time_profile_s - self.time_constant_s


def plan_turn_speeds(
    path,
    speed: float,
    e_max: float,
    *,
    accel: float = 2.0,
    vehicle: Multirotor | None = None,
    controller: Controller | None = None,
    dt: float = 0.01,
) -> TurnPlan:
    """A speed profile that keeps the tracking error under ``e_max`` (m) at every vertex.

    Parameters
    ----------
    path : sequence of (x, y)
        The planned path (m).
    speed : float
        Cruise speed v (m/s).
    e_max : float
        Error budget (m), below rho.
    accel : float
        V's deceleration into and acceleration out of a vertex (m/s^2).
    vehicle : Multirotor, optional
        The vehicle's limits (default ``Multirotor()``).
    controller : Controller, optional
        The position controller's gains (default ``Controller()``).
    dt : float
        The step of the corner simulations (s).

    Returns
    -------
    TurnPlan
        The profile, and per interior vertex the turn, corner speed and where slowing
        starts.

    Raises
    ------
    ValueError
        If the budget cannot cover even the lag of slowing down (``e_max <= 1.5 accel / (kp kv)``).
    """
    vehicle = vehicle or Multirotor()
    controller = controller or Controller()
    lag = accel / (controller.kp * controller.kv)
    if e_max <= 1.5 * lag:
        raise ValueError(
            f"e_max = {e_max:g} m cannot cover the lag of slowing at {accel:g} m/s^2 "
            f"({lag:.2f} m): raise e_max or lower accel"
        )
    angles = turning_angles(path)
    # a small margin: the real flight starts and stops at rest and its turns may follow closely
    corners = [corner_speed(float(a), speed, 0.97 * e_max, accel, vehicle, controller) for a in angles]
    profile = SpeedProfile(speed, accel, tuple([0.0, *corners, 0.0]) if len(path) > 1 else (0.0,))
    slow = tuple((speed**2 - c**2) / (2 * accel) for c in corners)
    t_const = sample(path, constant_speed(path, speed, accel), dt)[0][-1]
    t_prof = sample(path, profile, dt)[0][-1]
    return TurnPlan(profile, tuple(map(float, angles)), tuple(corners), slow, float(t_const), float(t_prof))
