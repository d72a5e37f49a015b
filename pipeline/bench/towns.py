"""``uavplan bench towns``: the mission over seeded real-like towns of thousands of footprints.

Per seed, a town (``mapping.scenes.real_like_town``: party walls, courtyards, slivers, repaired
rings, heights tagged every way) goes through ``uavplan mission --geojson``'s own reading
(``pipeline.town_scenario``), and two missions start at its first street crossing:

- **far**: to the crossing nearest ``distance_m`` away along the diagonal (a kilometre and more);
- **courtyard**: into the walled-in courtyard nearest the start (a hole of the tall footprints'
  union, at least 1.5 rho from its walls).

Each is labelled by GEOS on the true footprints (``mapping.scenes.labels``, in
``pipeline.bench.missions.one_mission``) and flown by each strategy. The table gives the ending
against the label, the clearance, and the wall time beside the mission's own duration (flying and
photographing): how many times faster than it flies the whole loop runs (the loop's own wall
time: the labels and the omniscient optimum are not counted). Writes ``DIR/towns.json``.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import shapely

from uavplan.mapping.geodesy import LocalFrame
from uavplan.mapping.scenes.real_like_town import real_like_town
from uavplan.pipeline.bench.missions import QUICK_CAMERA, mission_item, one_mission, right
from uavplan.pipeline.bench.tables import print_table
from uavplan.pipeline.files import write_json
from uavplan.pipeline.parallel import map_runs
from uavplan.pipeline.town_scenario import town_scenario

COURTYARD_CLEARANCE_RHO = 1.5  # the courtyard target's distance from its walls, in rho
BATTERY_J = 1_000_000.0  # ample for 1.2 km: the labels need no optimum (too many corners at this size)


def far_crossing(crossings_xy, distance_m: float) -> int:
    """The crossing nearest the point ``distance_m`` along the diagonal from the first.

    Parameters
    ----------
    crossings_xy : sequence of (x, y)
        The crossings (m), the first the start.
    distance_m : float
        How far (m).

    Returns
    -------
    int
        Its index.
    """
    x0, y0 = crossings_xy[0]
    aim = (x0 + distance_m / math.sqrt(2), y0 + distance_m / math.sqrt(2))
    return min(range(len(crossings_xy)), key=lambda k: math.dist(crossings_xy[k], aim))


def nearest_courtyard(world, altitude: float, rho: float, start=(0.0, 0.0)):
    """A point of the walled-in courtyard nearest ``start``: a hole of the union of the tall
    footprints, at least ``COURTYARD_CLEARANCE_RHO`` rho from its walls (None if there is none).

    Parameters
    ----------
    world : World
        The true town (m).
    altitude : float
        Flight altitude (m): lower buildings do not wall anything in.
    rho : float
        The safety distance (m).
    start : (float, float)
        Where the UAV starts (m).

    Returns
    -------
    (float, float) or None
        The point (m).
    """
    union = shapely.union_all([b.to_shapely() for b in world.buildings if b.height >= altitude])
    yards = []
    for poly in getattr(union, "geoms", [union]):
        if isinstance(poly, shapely.Polygon):
            for hole in poly.interiors:
                inner = shapely.Polygon(hole).buffer(-COURTYARD_CLEARANCE_RHO * rho)
                if not inner.is_empty:
                    yards.append(inner)
    if not yards:
        return None
    yard = min(yards, key=lambda y: y.distance(shapely.Point(start)))
    p = yard.representative_point()
    return float(p.x), float(p.y)


def town_items(
    seeds: list[int], buildings: int, strategies: list[str], quick: bool, distance_m: float, settings: dict
) -> list[dict]:
    """The runs: per seed, the far and the courtyard mission, flown by each strategy.

    Parameters
    ----------
    seeds : list of int
        The towns' seeds.
    buildings : int
        Footprints per town.
    strategies : list of str
        ``Strategy`` values.
    quick : bool
        Photos of 320 x 240 pixels.
    distance_m : float
        The far mission's distance (m).
    settings : dict
        The scenario's settings (rho, speed, altitude, battery, ...).

    Returns
    -------
    list of dict
        Items for ``one_mission`` with the ``kind`` of mission.
    """
    items = []
    for seed in seeds:
        town = real_like_town(buildings, seed=seed)
        start = town.crossings[0]
        frame = LocalFrame(*start)
        xy = [frame.xy(c) for c in town.crossings]
        far = town.crossings[far_crossing(xy, distance_m)]
        source = f"real-like town {seed}"
        raw_far, read = town_scenario(town.geojson, source, start, [far], settings)
        goals = [("far", raw_far)]
        yard = nearest_courtyard(read.world, raw_far["altitude"], raw_far["rho"])
        if yard is not None:
            goals.append(("courtyard", town_scenario(town.geojson, source, start, [frame.lonlat(yard)], settings)[0]))
        for kind, raw in goals:
            if quick:
                raw = {**raw, "camera": dict(QUICK_CAMERA)}
            for st in strategies:
                items.append(
                    mission_item(f"town_{seed}_{kind}", "real-like town", raw, "real_like_town", seed, st, kind=kind)
                )
    return items


def one_town_mission(item: dict) -> dict:
    """One run: ``one_mission``'s row with its kind (module level: picklable).

    Parameters
    ----------
    item : dict
        An item of ``town_items``.

    Returns
    -------
    dict
        The row.
    """
    return {**one_mission(item), "kind": item["kind"]}


def run_towns_bench(
    seeds: list[int],
    buildings: int = 2000,
    strategies: list[str] | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    out: str = "out/bench_towns",
    quick: bool = False,
    distance_m: float = 1200.0,
) -> int:
    """``uavplan bench towns``: missions over seeded real-like towns, against GEOS labels.

    Parameters
    ----------
    seeds : list of int
        The towns' seeds.
    buildings : int
        Footprints per town.
    strategies : list of str, optional
        The strategies (default free-space).
    workers : int
        Worker processes (1: in this process).
    scheduler : str, optional
        A Dask scheduler address to run on; None: local.
    out : str
        The folder for ``towns.json``.
    quick : bool
        Photos of 320 x 240 pixels.
    distance_m : float
        The far mission's distance (m).

    Returns
    -------
    int
        0 when no mission made a wrong claim and none touched a wall, else 1.
    """
    from uavplan.mission.navigation import Strategy
    from uavplan.pipeline.bundled_worlds import default_scenario

    strategies = strategies or [Strategy.FREE_SPACE.value]
    default = default_scenario()
    settings = {**default, "battery_j": max(BATTERY_J, 2 * 4 * distance_m * default["energy_per_m"] * 1.05)}
    items = town_items(seeds, buildings, strategies, quick, distance_m, settings)
    t0 = time.perf_counter()
    rows = map_runs(one_town_mission, items, workers=workers, scheduler=scheduler, desc="towns")
    wall = time.perf_counter() - t0
    table = [
        ["town", "mission", "strategy", "label", "outcome", "right", "flown m", "clearance m", "wall s", "x faster"]
    ]
    for r in rows:
        speedup = r["mission_s"] / r["mission_wall_s"] if r["mission_wall_s"] > 0 else math.nan
        r["times_faster"] = speedup
        clearance = "-" if r["min_clearance_m"] is None else f"{r['min_clearance_m']:.1f}"
        table.append(
            [str(r["seed"]), r["kind"], r["strategy"], r["label"], r["outcome"], "yes" if right(r) else "NO"]
            + [f"{r['distance_m']:.0f}", clearance, f"{r['mission_wall_s']:.1f}", f"{speedup:.0f}"]
        )
    print_table(table)
    claims = sum(1 for r in rows if r["outcome"] in ("reached", "no_path") and not right(r))
    contacts = sum(1 for r in rows if r["min_clearance_m"] is not None and r["min_clearance_m"] <= 0)
    by_kind = {}
    for kind in ("far", "courtyard"):
        sel = [r for r in rows if r["kind"] == kind]
        if sel:
            by_kind[kind] = {
                "missions": len(sel),
                "right": sum(right(r) for r in sel),
                "endings": {e: sum(r["outcome"] == e for r in sel) for e in sorted({r["outcome"] for r in sel})},
                "median_times_faster": float(np.median([r["times_faster"] for r in sel])),
            }
            print(
                f"{kind}: {by_kind[kind]['right']}/{len(sel)} right, endings {by_kind[kind]['endings']}, "
                f"median {by_kind[kind]['median_times_faster']:.0f}x faster than flown"
            )
    print(f"wrong claims {claims}, contacts {contacts}; wall time {wall:.0f} s for {len(rows)} missions")
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    write_json(
        folder / "towns.json",
        {
            "rows": rows,
            "by_kind": by_kind,
            "seeds": seeds,
            "buildings": buildings,
            "quick": quick,
            "distance_m": distance_m,
            "wrong_claims": claims,
            "contacts": contacts,
            "wall_s": wall,
        },
    )
    print(f"wrote: {folder / 'towns.json'}")
    return 0 if claims == 0 and contacts == 0 else 1
