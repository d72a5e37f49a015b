"""A tour on a known map: the planner's rho-safe leg between every pair of places, then the order.

``plan_legs`` plans (``planning.interest_points.planner.plan``) from the start to every destination and
between every two destinations; a leg's way back is the same path reversed (the graph's edges
and their lengths are symmetric), so n destinations cost n (n + 1) / 2 plans. A destination
the start cannot reach is unreachable from every other one as well (admissibility is
symmetric, so reachability is an equivalence), and its legs are not planned. The home is the
start. ``tour_order.best_order`` (or ``given_order``) picks the order from the lengths, and
``assemble`` joins the chosen legs into the tour flown.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from uavplan.mapping.world_file import Destination, PlanningProblem
from uavplan.planning.errors import GoalTooCloseError, NoPathError, OutsideBoundaryError
from uavplan.planning.interest_points.planner import check_endpoints
from uavplan.planning.methods import plan_with
from uavplan.planning.result import Method, PlanResult
from uavplan.planning.tours.tour_order import TourOrder, best_order, given_order

ORDERS = ("best", "given")
NO_PATH = "no admissible path from the start (enclosed, or every way narrower than 2 rho)"
NO_ENERGY = "does not fit the battery with the way home"


@dataclass(frozen=True)
class Legs:
    """Planned legs between the start (node 0), the destinations (1..n) and home (n + 1, the
    start): ``lengths_m`` (n + 2, n + 2) of the polylines flown, ``inf`` where no admissible
    path joins the two;
    ``paths[(a, b)]`` the plan from node a to node b (a != b, both reachable)."""

    lengths_m: np.ndarray
    paths: dict
    plans: int  # how many times the planner ran

    @property
    def unreachable(self) -> tuple[int, ...]:
        """Destinations (0-based) no admissible path joins to the start."""
        return tuple(int(k) - 1 for k in np.flatnonzero(~np.isfinite(self.lengths_m[0, 1:-1])) + 1)


@dataclass(frozen=True)
class TourPlan:
    """The tour: the order, its legs (each the planner's result), the whole path and why some
    destinations are left out (index -> reason)."""

    destinations: tuple[Destination, ...]
    order: TourOrder
    legs: tuple[tuple[int, int, PlanResult], ...]  # (from node, to node, plan); node n + 1 is home
    return_home: bool
    left_out: dict

    @property
    def path(self) -> tuple[tuple[float, float], ...]:
        """The whole tour as one polyline (a leg's first point is the previous leg's last)."""
        out = [self.legs[0][2].path[0]] if self.legs else []
        for _, _, leg in self.legs:
            out.extend(leg.path[1:])
        return tuple(out)

    @property
    def length_m(self) -> float:
        """Of the whole path flown (m): the legs' polylines."""
        return float(sum(leg.polyline_length_m for _, _, leg in self.legs))

    @property
    def min_clearance_m(self) -> float:
        return min((leg.min_clearance_m for _, _, leg in self.legs), default=math.inf)


def check_destinations_clear(problem: PlanningProblem, destinations) -> None:
    """Each destination inside the boundary and rho from every obstacle: the planner's own
    check on the goal, with the error naming the destination by index and name.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    destinations : sequence of Destination
        The places to visit, by name and point (m).

    Raises
    ------
    InputError
        A destination is outside the boundary, inside an obstacle or closer than rho to one
        (named by index and name).
    """
    for i, d in enumerate(destinations):
        label = f"destination {i} ({d.name!r})"
        try:
            check_endpoints(replace(problem, goal=d.point))
        except GoalTooCloseError as e:
            raise GoalTooCloseError(label, e.point, e.obstacle, e.distance, e.rho, e.inside) from None
        except OutsideBoundaryError:
            raise OutsideBoundaryError(
                f"{label} ({d.point[0]:.3f}, {d.point[1]:.3f}) lies outside the map's boundary"
            ) from None


def _reversed(result: PlanResult) -> PlanResult:
    return replace(result, path=tuple(reversed(result.path)))


def plan_legs(
    problem: PlanningProblem,
    destinations,
    algorithm: str = "astar",
    progress=None,
    method: Method = Method.INTEREST_POINTS,
) -> Legs:
    """Every leg of the tour planned (``problem`` gives the map, the start, rho and speed), by
    the paper's interest points (``algorithm`` astar or dijkstra) or the exact method
    (``planning.exact.method``). ``progress(done, total)`` is told after each plan (None: silent).

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    destinations : sequence of Destination
        The places to visit, by name and point (m).
    algorithm : {"astar", "dijkstra"}
        The interest-point search.
    progress : callable, optional
        ``progress(done, total)`` after each plan.
    method : Method
        The planner.

    Returns
    -------
    Legs
        The pairwise paths and their lengths (inf where no path).
    """

    def one(leg_problem):
        return plan_with(method, leg_problem, algorithm)

    points = [tuple(problem.start), *(tuple(d.point) for d in destinations)]
    n = len(destinations)
    lengths = np.full((n + 2, n + 2), np.inf)
    np.fill_diagonal(lengths, 0.0)
    paths: dict = {}
    total, done, planned = n * (n + 1) // 2, 0, 0

    def leg(a: int, b: int) -> None:
        """Plan the leg a -> b, unless an end is unreachable from the start (then from nowhere)."""
        nonlocal done, planned
        if a == 0 or (np.isfinite(lengths[0, a]) and np.isfinite(lengths[0, b])):
            planned += 1
            try:
                r = one(replace(problem, start=points[a], goal=points[b]))
                lengths[a, b] = lengths[b, a] = r.polyline_length_m  # what is flown, and what the battery pays
                paths[(a, b)], paths[(b, a)] = r, _reversed(r)
            except NoPathError:
                pass
        done += 1
        if progress is not None:
            progress(done, total)

    for b in range(1, n + 1):
        leg(0, b)
    for a in range(1, n + 1):
        for b in range(a + 1, n + 1):
            leg(a, b)
    home = n + 1  # the start: the same legs
    lengths[home, :home] = lengths[0, :home]
    lengths[:home, home] = lengths[:home, 0]
    lengths[home, home] = lengths[0, home] = lengths[home, 0] = 0.0
    for b in range(1, n + 1):
        if (b, 0) in paths:
            paths[(b, home)] = paths[(b, 0)]
    return Legs(lengths, paths, planned)


def order_legs(
    legs: Legs, order: str = "best", *, return_home: bool = False, budget_m: float | None = None
) -> TourOrder:
    """The order over the planned lengths: ``best`` (shortest) or ``given``.

    Parameters
    ----------
    legs : Legs
        The planned legs (``plan_legs``).
    order : {"best", "given"}
        Shortest order, or the order given.
    return_home : bool
        Whether the tour ends back at the start.
    budget_m : float, optional
        The most the tour may fly (m), the way home included; None: no limit.

    Returns
    -------
    TourOrder
        The destinations visited in order, the length and how the order was found.
    """
    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS}, got {order!r}")
    choose = best_order if order == "best" else given_order
    return choose(legs.lengths_m, return_home=return_home, budget_m=budget_m)


def assemble(destinations, legs: Legs, order: TourOrder, return_home: bool) -> TourPlan:
    """The chosen legs in order, and why each destination not visited is left out.

    Parameters
    ----------
    destinations : sequence of Destination
        The places to visit, by name and point (m).
    legs : Legs
        The planned legs.
    order : TourOrder
        The chosen order (``order_legs``).
    return_home : bool
        Whether the tour ends back at the start.

    Returns
    -------
    TourPlan
        The legs in order, the whole path, and a reason per destination left out.
    """
    n = len(destinations)
    nodes = [0, *(k + 1 for k in order.order)] + ([n + 1] if return_home and order.order else [])
    chosen = tuple((a, b, legs.paths[(a, b)]) for a, b in zip(nodes, nodes[1:]))
    unreachable = set(legs.unreachable)
    left = {k: NO_PATH if k in unreachable else NO_ENERGY for k in sorted(unreachable | set(order.left_out))}
    return TourPlan(tuple(destinations), order, chosen, return_home, left)


def plan_tour(
    problem: PlanningProblem,
    destinations,
    *,
    order: str = "best",
    return_home: bool = False,
    budget_m: float | None = None,
    algorithm: str = "astar",
    method: Method = Method.INTEREST_POINTS,
) -> TourPlan:
    """The tour over ``destinations`` from ``problem.start``: planned legs, then the order.

    Parameters
    ----------
    problem : PlanningProblem
        The map, the start (also home), rho (m) and speed (m/s); its goal is not used.
    destinations : sequence of Destination
        The places to visit (name, (x, y) m), checked by ``check_destinations`` first.
    order : {"best", "given"}
        The shortest order over the planned lengths, or the order given.
    return_home : bool
        The tour ends back at the start.
    budget_m : float, optional
        The distance the battery allows (m), the way home from the last destination included.
    algorithm : {"astar", "dijkstra"}
        The interest-point search for each leg.
    method : Method
        The paper's planner or ``planning.exact.method`` for each leg.

    Returns
    -------
    TourPlan
        The order, the legs (each the planner's result), the whole path, and why each
        destination left out was.

    Raises
    ------
    GoalTooCloseError, OutsideBoundaryError
        A destination inside an obstacle, closer than rho to one, or outside the boundary,
        named by index and name.
    StartTooCloseError
        The start itself breaks assumption 5.
    """
    check_endpoints(problem)
    check_destinations_clear(problem, destinations)
    legs = plan_legs(problem, destinations, algorithm, method=method)
    return assemble(
        destinations, legs, order_legs(legs, order, return_home=return_home, budget_m=budget_m), return_home
    )
