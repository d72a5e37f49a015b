"""The Artificial Potential Field baseline (paper section VI), textbook form, never hanging.

The UAV descends, in fixed steps, the sum of an attractive field toward the goal and a
repulsive field from every obstacle side closer than the influence distance ``d0``:

    F = F_att + lambda * sum_i F_rep,i
    F_att = (B - q) / max(|B - q|, d_star)           (quadratic near B, conic beyond: |F_att| <= 1)
    F_rep,i = (1/d_i - 1/d0) / d_i^2 * (q - c_i) / d_i   for d_i < d0 (c_i: closest point of side i)

Every run ends with a typed outcome: ``reached``, ``local_minimum``, ``oscillation``,
``left_area``, ``collision`` (closer than rho to a side: the paper counts that a failure) or
``iteration_limit``. The paper's tuning rule (section V-A) is :func:`apf_tuned`: try several
lambda values, keep the shortest path that keeps rho from every obstacle.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.mapping.world_file import PlanningProblem
from uavplan.planning.errors import PlanningError
from uavplan.planning.geometry.segment_distance import min_distance_to_segments, polyline_segments
from uavplan.planning.result import PlanResult, PlanStats
from uavplan.planning.tolerance import clearance_floor

OUTCOMES = ("reached", "local_minimum", "oscillation", "left_area", "collision", "iteration_limit")
_CODES = {i: name for i, name in enumerate(OUTCOMES)}


@dataclass(frozen=True)
class APFParams:
    """APF settings (metres unless stated)."""

    lam: float = 1000.0  # weight of the repulsive field (m^2 for these units)
    d0: float = 30.0  # influence distance of a side
    d_star: float = 50.0  # attractive field: quadratic within d_star of the goal, conic beyond
    step: float = 1.0  # descent step length
    max_iterations: int = 0  # 0: 20 times the straight distance in steps, plus 1000
    stall_window: int = 300  # steps without getting closer to the goal = stuck


class APFFailure(PlanningError):
    """APF did not reach the goal: ``outcome`` says why, ``path`` is where it went."""

    def __init__(self, outcome: str, path: np.ndarray, iterations: int, lam: float):
        self.outcome, self.path, self.iterations, self.lam = outcome, path, iterations, lam
        super().__init__(f"APF (lambda = {lam:g}) ended in {outcome.replace('_', ' ')} after {iterations} steps")


@njit(cache=True)
def _descend(segs, start, goal, box, floor_d, lam, d0, d_star, step, max_iter, stall):
    path = np.empty((max_iter + 2, 2))
    path[0, 0], path[0, 1] = start[0], start[1]
    qx, qy = start[0], start[1]
    best, since_best = math.hypot(goal[0] - qx, goal[1] - qy), 0
    prev_dx, prev_dy, reversals = 0.0, 0.0, 0
    for it in range(1, max_iter + 1):
        gx, gy = goal[0] - qx, goal[1] - qy
        dist_goal = math.hypot(gx, gy)
        if dist_goal <= step:
            path[it, 0], path[it, 1] = goal[0], goal[1]
            return 0, it + 1, path
        scale = 1.0 / max(dist_goal, d_star)
        fx, fy = gx * scale, gy * scale
        for s in range(segs.shape[0]):
            ax, ay, bx, by = segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3]
            vx, vy = bx - ax, by - ay
            vv = vx * vx + vy * vy
            t = 0.0 if vv == 0.0 else min(1.0, max(0.0, ((qx - ax) * vx + (qy - ay) * vy) / vv))
            cx, cy = qx - (ax + t * vx), qy - (ay + t * vy)
            d = math.hypot(cx, cy)
            if d < floor_d:
                return 4, it, path
            if d < d0:
                mag = lam * (1.0 / d - 1.0 / d0) / (d * d * d)
                fx += mag * cx
                fy += mag * cy
        f = math.hypot(fx, fy)
        if f < 1e-12:
            return 1, it, path
        dx, dy = step * fx / f, step * fy / f
        if prev_dx * dx + prev_dy * dy < -0.5 * step * step:
            reversals += 1
        prev_dx, prev_dy = dx, dy
        qx += dx
        qy += dy
        path[it, 0], path[it, 1] = qx, qy
        if qx < box[0] or qy < box[1] or qx > box[2] or qy > box[3]:
            return 3, it + 1, path
        dist_goal = math.hypot(goal[0] - qx, goal[1] - qy)
        if dist_goal < best - 1e-9:
            best, since_best, reversals = dist_goal, 0, 0
        else:
            since_best += 1
            if since_best >= stall:
                return (2 if reversals > stall // 4 else 1), it + 1, path
    return 5, max_iter + 1, path


def apf_plan(problem: PlanningProblem, params: APFParams = APFParams()) -> PlanResult:
    """Descend the potential from start to goal; a PlanResult if reached, else :class:`APFFailure`.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    params : APFParams
        The potential's gains (lam, d0, d_star), step (m) and stopping rules.

    Returns
    -------
    PlanResult
        The path descended, when it reaches the goal.

    Raises
    ------
    APFFailure
        The descent stalled, hit an obstacle or ran out of iterations (its outcome says
        which).
    """
    t0 = time.perf_counter()
    segs = np.ascontiguousarray(problem.obstacle_map.segments(), dtype=np.float64).reshape(-1, 4)
    start, goal = np.array(problem.start, float), np.array(problem.goal, float)
    if problem.obstacle_map.boundary is not None:
        b = np.asarray(problem.obstacle_map.boundary)
        box = np.array([b[:, 0].min(), b[:, 1].min(), b[:, 0].max(), b[:, 1].max()])
    else:  # no stated area: the obstacles' extent with room to go round
        xmin, ymin, xmax, ymax = problem.obstacle_map.extent()
        pad = 0.5 * max(xmax - xmin, ymax - ymin, math.dist(start, goal))
        box = np.array(
            [
                min(xmin, *start[:1], goal[0]) - pad,
                min(ymin, start[1], goal[1]) - pad,
                max(xmax, start[0], goal[0]) + pad,
                max(ymax, start[1], goal[1]) + pad,
            ]
        )
    max_iter = params.max_iterations or int(20 * math.dist(start, goal) / params.step) + 1000
    code, n, path = _descend(
        segs,
        start,
        goal,
        box,
        clearance_floor(problem.rho),
        params.lam,
        params.d0,
        params.d_star,
        params.step,
        max_iter,
        params.stall_window,
    )
    path = path[:n].copy()
    if code != 0:
        raise APFFailure(_CODES[code], path, n - 1, params.lam)
    legs = polyline_segments(path)
    clearance = min_distance_to_segments(legs, segs)
    if clearance < clearance_floor(problem.rho):  # a step cut a corner between two samples
        raise APFFailure("collision", path, n - 1, params.lam)
    length = float(np.hypot(legs[:, 2] - legs[:, 0], legs[:, 3] - legs[:, 1]).sum())
    return PlanResult(
        path=tuple(map(tuple, path.tolist())),
        length_m=length,
        flight_time_s=length / problem.speed,
        min_clearance_m=clearance,
        rho=problem.rho,
        speed=problem.speed,
        algorithm=f"apf(lambda={params.lam:g})",
        stats=PlanStats(
            vertices=0,
            interest_points=0,
            dropped_points=0,
            expansions=n - 1,
            edges_tested=0,
            edges_pruned=0,
            plan_seconds=time.perf_counter() - t0,
        ),
    )


LAMBDAS = (1e2, 3e2, 1e3, 3e3, 1e4, 3e4, 1e5)


def apf_tuned(problem: PlanningProblem, params: APFParams = APFParams(), lambdas=LAMBDAS) -> PlanResult:
    """The paper's rule: the shortest rho-keeping APF path over several lambda values.

    ``plan_seconds`` of the result covers all the tries. Raises the failure of the last lambda
    (whose outcome names why) when none reaches the goal.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    params : APFParams
        As for ``apf_plan``; ``lam`` is replaced by each of ``lambdas``.
    lambdas : sequence of float
        The repulsion gains tried.

    Returns
    -------
    PlanResult
        The shortest path that keeps rho over the gains tried.

    Raises
    ------
    APFFailure
        No gain reached the goal keeping rho (the last gain's failure).
    """
    t0 = time.perf_counter()
    best: PlanResult | None = None
    failure: APFFailure | None = None
    for lam in lambdas:
        try:
            r = apf_plan(problem, APFParams(**{**params.__dict__, "lam": lam}))
        except APFFailure as e:
            failure = e
            continue
        if best is None or r.length_m < best.length_m:
            best = r
    if best is None:
        if failure is None:
            raise ValueError("no gain given: lambdas is empty")
        raise failure
    stats = PlanStats(**{**best.stats.__dict__, "plan_seconds": time.perf_counter() - t0})
    return PlanResult(**{**best.__dict__, "stats": stats})
