"""Several destinations in an unknown town: the order from what the UAV knows, within the battery.

The ``order_tour`` stage runs before every leg of a tour (``mission.mission_loop``). Its leg
lengths are estimates from the known map (``mission.strategies.free_space.optimistic_lengths``: the
straight distance, or the way round the walls seen), so the order starts from straight lines
and changes as the map fills in. The destination being flown to stays first (no switching
back and forth between two destinations as the estimates move); the others are ordered by
``planning.tours.tour_order.best_order``, the UAV home at the end. The estimate of the rest of the
tour and the way home must fit in the energy left (paper step 4): the most destinations that
fit, then the shortest such tour; the others are *not attempted* (energy), and say so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uavplan.mapping.codec import Codec
from uavplan.mapping.known_map import KnownMap
from uavplan.mapping.world_file import Destination
from uavplan.mission.strategies.free_space import optimistic_lengths
from uavplan.planning.tours.tour_order import best_order


@dataclass(frozen=True)
class TourInput(Codec):
    """Where the UAV is and what it knows, the tour's destinations (m) and the energy left (J)."""

    known: KnownMap | None
    position: tuple[float, float]
    home: tuple[float, float]
    destinations: tuple[Destination, ...]
    pending: tuple[int, ...]  # destinations neither reached nor given up, by index
    current: int | None  # the one being flown to (kept first while it fits)
    rho: float
    energy_left_j: float
    energy_per_m: float


@dataclass(frozen=True)
class TourChoice(Codec):
    """The order of the pending destinations (indices), those the energy cannot take, the
    estimated rest of the tour with the way home (m), and why."""

    order: tuple[int, ...]
    not_attempted: tuple[int, ...]
    estimated_m: float
    method: str
    reason: str


def _sub(d: np.ndarray, first: int, others: list[int]) -> np.ndarray:
    """The legs among ``first`` (as node 0), ``others`` and home (the last node of ``d``)."""
    nodes = [first, *others, len(d) - 1]
    return d[np.ix_(nodes, nodes)]


def order_tour(inputs: TourInput) -> TourChoice:
    """The rest of the tour: the current destination first if it fits, then the best order.

    Parameters
    ----------
    inputs : TourInput
        The known map (its evidence of walls), the UAV's position and home (m), the
        destinations, which are pending and which is being flown to, rho (m), the energy left
        (J) and its cost (J/m).

    Returns
    -------
    TourChoice
        ``order`` (destination indices, the current one first), ``not_attempted`` (what the
        estimated tour and way home cannot fit), ``estimated_m``, ``method`` and ``reason``.
    """
    pending = list(inputs.pending)
    if not pending:
        return TourChoice((), (), 0.0, "none", "no destination left")
    evidence = inputs.known.evidence if inputs.known is not None else np.zeros((0, 3))
    points = [inputs.position, *(inputs.destinations[k].point for k in pending), inputs.home]
    d = optimistic_lengths(evidence, points, inputs.rho)
    budget = inputs.energy_left_j / inputs.energy_per_m
    kept: list[int] = []
    if inputs.current in pending:
        c = pending.index(inputs.current) + 1
        first = float(d[0, c])
        if first + float(d[c, -1]) <= budget:
            others = [k for k in range(1, len(pending) + 1) if k != c]
            rest = best_order(_sub(d, c, others), return_home=True, budget_m=budget - first)
            kept = [inputs.current, *(pending[others[k] - 1] for k in rest.order)]
            estimate, method = first + rest.length_m, rest.method
    if not kept:  # no current destination, or it no longer fits: the best order from here
        tour = best_order(d, return_home=True, budget_m=budget)
        kept = [pending[k] for k in tour.order]
        estimate, method = tour.length_m, tour.method
    left = tuple(k for k in pending if k not in kept)
    names = ", ".join(inputs.destinations[k].name for k in kept) or "none"
    why = f"order {names} then home, about {estimate:.0f} m for {budget:.0f} m of energy"
    if left:
        why += f"; not attempted (energy): {', '.join(inputs.destinations[k].name for k in left)}"
    return TourChoice(tuple(kept), left, float(estimate), method, why)
