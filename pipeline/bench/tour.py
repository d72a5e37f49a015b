"""``uavplan bench tour``: tour length and time against brute force over every order.

Worlds: the paper's 19 obstacles (``data/worlds``), random rectangles (300, seeded) and the
Helsinki OSM footprints as polygons. Per world and number of destinations, seeded random
destinations that keep 2 rho from every obstacle and that the start can reach; the legs are
planned once (``planning.tours.tour.plan_legs``, timed) and the same lengths are ordered by
Held-Karp and by brute force over every order (both timed, same run), and by the order
given and nearest neighbour (to show what ordering buys). Brute force runs up to
``BRUTE_MAX`` destinations; beyond, Held-Karp's time and, past its limit, the heuristic's gap
to its lower bound.
"""

from __future__ import annotations

import json
import statistics
import time

import numpy as np
import shapely

from uavplan.mapping.geodesy import LocalFrame
from uavplan.mapping.geojson import footprints_from_geojson
from uavplan.mapping.scenes.synthetic_worlds import random_rectangle_world
from uavplan.mapping.world_file import Destination, PlanningProblem
from uavplan.pipeline.bench.tables import print_table, seconds
from uavplan.pipeline.files import bundled, load_world, write_json
from uavplan.pipeline.progress import progress
from uavplan.planning.interest_points.planner import warm_up
from uavplan.planning.tours.tour import plan_legs
from uavplan.planning.tours.tour_order import EXACT_MAX, brute_force_order, exact_order, given_order, heuristic_order

BRUTE_MAX = 8
ORDER_REPEATS = 5  # ordering takes micro- to milliseconds: the median of a few


def worlds():
    """(name, problem) of every bench world; the problem's start is the tour's home."""
    yield "paper 19 obstacles", load_world(bundled("worlds/paper19_to_19000_19000.json"))
    yield "300 random rectangles", random_rectangle_world(300, seed=1)
    facts = json.loads(bundled("maps/helsinki_centre_stats.json").read_text())["start_goal_pairs"]
    frame = LocalFrame(*facts["SW_to_NE"]["start_lonlat"])
    data = json.loads(bundled("maps/helsinki_centre_buildings.geojson").read_text())
    fm = footprints_from_geojson(data, frame)
    yield (
        "Helsinki footprints",
        PlanningProblem(fm.obstacle_map, (0.0, 0.0), frame.xy(facts["SW_to_NE"]["goal_lonlat"]), 10.0),
    )


def random_destinations(problem: PlanningProblem, n: int, seed: int) -> tuple[Destination, ...]:
    """n points keeping 2 rho from every obstacle and the boundary (GEOS), seeded.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    n : int
        How many.
    seed : int
        The random seed (nothing else random is read).

    Returns
    -------
    tuple of Destination
        The destinations.
    """
    m = problem.obstacle_map
    blocked = shapely.union_all(list(m.obstacle_geometries()))
    pts = np.vstack([m.segments()[:, :2], [problem.start, problem.goal]])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    area = shapely.Polygon(m.boundary) if m.boundary is not None else shapely.box(*lo, *hi)
    room = area.buffer(-2 * problem.rho).difference(blocked.buffer(2 * problem.rho))
    rng = np.random.default_rng(seed)
    out: list[Destination] = []
    while len(out) < n:
        x, y = rng.uniform(lo, hi)
        if room.contains(shapely.Point(x, y)):
            out.append(Destination(f"d{len(out)}", (float(x), float(y))))
    return tuple(out)


def _median_s(fn, repeats: int = ORDER_REPEATS):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return out, statistics.median(times)


def measure(world: str, problem: PlanningProblem, n: int, seed: int) -> dict:
    """One row: planned legs, then every ordering on the same lengths.

    Parameters
    ----------
    world : str
        The world's name.
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    n : int
        Destinations.
    seed : int
        The random seed (nothing else random is read).

    Returns
    -------
    dict
        The row.
    """
    destinations = random_destinations(problem, n, seed)
    t0 = time.perf_counter()
    legs = plan_legs(problem, destinations)
    planning_s = time.perf_counter() - t0
    reach = [k for k in range(n) if k not in legs.unreachable]
    d = legs.lengths_m[np.ix_([0, *(k + 1 for k in reach), n + 1], [0, *(k + 1 for k in reach), n + 1])]
    row = {
        "world": world,
        "destinations": n,
        "reachable": len(reach),
        "seed": seed,
        "plans": legs.plans,
        "pairwise_planning_s": planning_s,
    }
    if len(reach) <= EXACT_MAX:
        exact, row["held_karp_s"] = _median_s(lambda: exact_order(d, return_home=True))
        row["tour_m"] = exact.length_m
    else:
        exact = None
    heuristic, row["heuristic_s"] = _median_s(lambda: heuristic_order(d, return_home=True))
    row.update(
        heuristic_m=heuristic.length_m, heuristic_gap=heuristic.gap, given_m=given_order(d, return_home=True).length_m
    )
    if exact is None:
        row["tour_m"] = heuristic.length_m
    if len(reach) <= BRUTE_MAX:
        brute, row["brute_force_s"] = _median_s(lambda: brute_force_order(d, return_home=True), 1)
        row["brute_force_m"] = brute.length_m
        row["equal"] = abs(brute.length_m - row["tour_m"]) <= 1e-9 * brute.length_m
    return row


def run_tour_bench(sizes=(3, 5, 8, 12, 16, 24), seeds: int = 2, json_out: str | None = None) -> int:
    """Print the table (ratios against brute force and the given order, same run); exit 1 if
    Held-Karp and brute force ever disagree.

    Parameters
    ----------
    sizes : sequence of int
        Destination counts.
    seeds : int
        Tours per count.
    json_out : str or Path, optional
        Where to write the results as JSON (None: nowhere).

    Returns
    -------
    int
        Exit code: 1 when Held-Karp and brute force disagree, else 0.
    """
    warm_up()
    exact_order(np.zeros((4, 4)), return_home=True)  # compile Held-Karp before anything is timed
    jobs = [(w, p, n, s) for w, p in worlds() for n in sizes for s in range(seeds)]
    rows = [measure(*job) for job in progress(jobs, desc="bench tour", unit="tour")]
    head = [
        "world",
        "n",
        "plans",
        "pairwise planning",
        "Held-Karp",
        "brute force",
        "HK / brute length",
        "given / best",
        "heuristic / best",
        "heuristic gap",
    ]
    table = [head]
    for r in rows:
        table.append(
            [
                r["world"],
                f"{r['reachable']}/{r['destinations']}",
                str(r["plans"]),
                seconds(r["pairwise_planning_s"]),
                seconds(r.get("held_karp_s")),
                seconds(r.get("brute_force_s")),
                f"{r['tour_m'] / r['brute_force_m']:.3f}" if "brute_force_m" in r else "-",
                f"{r['given_m'] / r['tour_m']:.3f}",
                f"{r['heuristic_m'] / r['tour_m']:.3f}",
                f"{100 * r['heuristic_gap']:.2f} %",
            ]
        )
    print()
    print_table(table)
    split = [
        r["pairwise_planning_s"] / (r["pairwise_planning_s"] + r.get("held_karp_s", r["heuristic_s"])) for r in rows
    ]
    print(
        f"\npairwise planning is {100 * statistics.median(split):.1f} % of a tour's time (median); "
        f"Held-Karp equals brute force on {sum(r.get('equal', False) for r in rows)} of "
        f"{sum('equal' in r for r in rows)} tours"
    )
    print("map data: (c) OpenStreetMap contributors, ODbL 1.0")
    if json_out:
        write_json(json_out, {"rows": rows})
    return 0 if all(r.get("equal", True) for r in rows) else 1
