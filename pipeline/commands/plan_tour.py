"""``uavplan plan`` with several destinations: plan the legs, order them, report and export.

Times the two parts (pairwise planning, ordering) here in the orchestrator, never inside the
planner's functions. JSON keys (README, Tours): the whole tour's ``path``, ``length_m``,
``flight_time_s``, ``min_clearance_m`` as for one goal, and ``order`` (destination indices,
0-based, in visiting order), ``order_names``, ``legs`` (each ``from``, ``to``, ``path``,
``length_m``, ``flight_time_s``, ``min_clearance_m``), ``tour_length_m``, ``order_method``,
``lower_bound_m``, ``gap``, ``left_out`` (``index``, ``name``, ``reason``), ``energy``
(with ``--battery-j``) and ``seconds`` (``pairwise_planning``, ``ordering``).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

from uavplan.mapping.errors import InputError
from uavplan.mapping.world_file import check_destinations, check_scale
from uavplan.pipeline.commands.common import wrote
from uavplan.pipeline.commands.plan_output import (
    clearance_text,
    ground_clearance,
    print_json,
    with_boundary_hint,
    write_exports,
)
from uavplan.pipeline.progress import progress
from uavplan.planning.errors import PlanningError
from uavplan.planning.interest_points.planner import check_endpoints
from uavplan.planning.tours.tour import assemble, check_destinations_clear, order_legs, plan_legs
from uavplan.planning.tours.tour_order import needed_m


def _budget_m(args: argparse.Namespace) -> float | None:
    """The distance (m) the battery allows, or None without ``--battery-j``."""
    from uavplan.mapping.validate import check_number

    epm = check_number(args.energy_per_m, "command line", "--energy-per-m", positive=True)
    if args.battery_j is None:
        return None
    return check_number(args.battery_j, "command line", "--battery-j", positive=True) / epm


def _node_name(tour, node: int) -> str:
    n = len(tour.destinations)
    return "start" if node == 0 else "home" if node == n + 1 else tour.destinations[node - 1].name


def tour_dict(
    tour,
    legs_planned,
    pairwise_s: float,
    ordering_s: float,
    budget_m,
    energy_per_m: float,
    speed: float,
    algorithm: str,
) -> dict:
    """The ``--json`` form of a tour (keys in the module docstring).

    Parameters
    ----------
    tour : TourPlan
        The tour.
    legs_planned : int
        Legs planned.
    pairwise_s : float
        Time planning the legs (s).
    ordering_s : float
        Time ordering them (s).
    budget_m : float or None
        The distance budget (m).
    energy_per_m : float
        J/m.
    speed : float
        Cruise speed (m/s).
    algorithm : str
        The search.

    Returns
    -------
    dict
        The JSON.
    """
    n = len(tour.destinations)
    legs = [
        {
            "from": a - 1 if 0 < a <= n else _node_name(tour, a),
            "to": b - 1 if 0 < b <= n else _node_name(tour, b),
            "from_name": _node_name(tour, a),
            "to_name": _node_name(tour, b),
            "path": [list(p) for p in leg.path],
            "length_m": leg.polyline_length_m,
            "flight_time_s": leg.flight_time_s,
            "min_clearance_m": leg.min_clearance_m,
        }
        for a, b, leg in tour.legs
    ]
    length = tour.length_m
    out = {
        "path": [list(p) for p in tour.path],
        "length_m": length,
        "flight_time_s": length / speed,
        "min_clearance_m": tour.min_clearance_m,
        "rho": tour.legs[0][2].rho,
        "speed": speed,
        "algorithm": algorithm,
        "destinations": [{"index": i, "name": d.name, "point": list(d.point)} for i, d in enumerate(tour.destinations)],
        "order": list(tour.order.order),
        "order_names": [tour.destinations[k].name for k in tour.order.order],
        "legs": legs,
        "tour_length_m": length,
        "return_home": tour.return_home,
        "order_method": tour.order.method,
        "lower_bound_m": tour.order.lower_bound_m,
        "gap": tour.order.gap,
        "left_out": [
            {"index": k, "name": tour.destinations[k].name, "reason": why} for k, why in tour.left_out.items()
        ],
        "plans": legs_planned.plans,
        "seconds": {"pairwise_planning": pairwise_s, "ordering": ordering_s},
    }
    if budget_m is not None:
        need = needed_m(legs_planned.lengths_m, tour.order.order, tour.return_home)
        out["energy"] = {
            "budget_j": budget_m * energy_per_m,
            "energy_per_m": energy_per_m,
            "tour_j": length * energy_per_m,
            "way_home_m": need - length,
            "needed_j": need * energy_per_m,
        }
    return out


def run_tour(args: argparse.Namespace, problem, destinations, frame, extra: dict, summary) -> int:
    """Plan, order, export and report a tour; exit 0 when it visits at least one destination.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    destinations : sequence of Destination
        The places to visit, by name and point (m).
    frame : LocalFrame or None
        The geographic frame.
    extra : dict
        The map's extra keys.
    summary : str or None
        The map's one-line summary.

    Returns
    -------
    int
        0.

    Raises
    ------
    PlanningError
        No destination can be visited (the command line exits 3).
    """
    source = args.geojson or args.world
    destinations = check_destinations(problem.start, list(destinations), source, "goals")
    budget_m = _budget_m(args)
    for i, d in enumerate(destinations):
        try:
            check_scale(replace(problem, goal=d.point), source)
        except InputError as e:
            raise InputError(f"destination {i} ({d.name!r}): {e.reason}", e.source, e.field) from None
    with_boundary_hint(args, lambda: check_endpoints(problem), extra.get("frame"))
    check_destinations_clear(problem, destinations)
    n = len(destinations)
    t0 = time.perf_counter()
    with progress(total=n * (n + 1) // 2, desc="legs", unit="plan") as bar:
        legs = plan_legs(
            problem, destinations, args.algorithm, progress=lambda done, total: bar.update(1), method=args.method
        )
    t1 = time.perf_counter()
    order = order_legs(legs, args.order, return_home=args.return_home, budget_m=budget_m)
    t2 = time.perf_counter()
    tour = assemble(destinations, legs, order, args.return_home)
    if not tour.order.order:
        reasons = "; ".join(f"destination {k} ({destinations[k].name!r}): {why}" for k, why in tour.left_out.items())
        raise PlanningError(f"no destination can be visited: {reasons}")
    places = [
        ({"name": destinations[k].name, "index": k, "visit": i + 1}, destinations[k].point)
        for i, k in enumerate(tour.order.order)
    ]
    exported = write_exports(args, problem.rho, problem.speed, tour.path, frame, places)
    if args.plot:
        from uavplan.pipeline.exports.plots import plot_tour

        title = (
            f"{source}: tour of {len(tour.order.order)} of {n} destinations, {tour.length_m:.1f} m "
            f"({tour.order.method}), min clearance {clearance_text(tour.min_clearance_m, problem.rho, extra, 3)}"
        )
        args.outputs.write(
            "--plot", lambda png: plot_tour(png, problem.obstacle_map, problem.start, tour, problem.rho, title=title)
        )
    if args.json:
        print_json(
            tour_dict(tour, legs, t1 - t0, t2 - t1, budget_m, args.energy_per_m, problem.speed, args.algorithm),
            tour.path,
            frame,
            extra,
        )
        return 0
    if summary:
        print(f"map: {summary}")
    names = " -> ".join(
        ["start", *(destinations[k].name for k in tour.order.order)] + (["home"] if args.return_home else [])
    )
    print(f"tour: {names}")
    print(
        f"length {tour.length_m:.2f} m, {tour.length_m / problem.speed:.1f} s at {problem.speed:g} m/s; "
        f"order {tour.order.method}"
        + (
            ""
            if tour.order.gap == 0
            else f", at most {100 * tour.order.gap:.2f} % above the lower bound {tour.order.lower_bound_m:.1f} m"
        )
    )
    for a, b, leg in tour.legs:
        print(
            f"  {_node_name(tour, a)} -> {_node_name(tour, b)}: {leg.polyline_length_m:.2f} m, "
            f"min clearance {ground_clearance(leg.min_clearance_m, extra):.3f} m"
        )
    for k, why in tour.left_out.items():
        print(f"left out: destination {k} ({destinations[k].name!r}): {why}")
    if budget_m is not None:
        need = needed_m(legs.lengths_m, tour.order.order, args.return_home)
        print(
            f"energy: {need * args.energy_per_m:.0f} J of {budget_m * args.energy_per_m:.0f} J for the tour "
            f"and the way home ({args.energy_per_m:g} J/m)"
        )
    print(f"time: {t1 - t0:.3f} s planning {legs.plans} legs, {t2 - t1:.4f} s ordering")
    wrote(args.plot, *exported)
    return 0
