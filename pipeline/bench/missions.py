"""``uavplan bench missions``: every bundled scenario and N seeded towns, strategies side by side.

Per scenario and strategy: the outcome, iterations, distance flown, energy, the omniscient
optimum (the same planner on the true buildings, with nothing unknown), the ratio flown /
optimum, the UAV's smallest distance to a real building (a contact is <= 0), and whether a
rho-safe way exists in the true world, judged independently with GEOS (the true tall
buildings grown by rho; start and target in one piece of what is left). Writes
``DIR/missions.json`` and ``DIR/missions.png`` (the ratio by scenario class) and prints a
table with, per strategy, how often it was right (reached where a way exists and the battery
allows, ``no_path`` only where none exists) and the median and worst ratio.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import shapely

from uavplan.mapping.scenario import parse_scenario
from uavplan.mapping.scenes.labels import BAND_WAY, CLOSED, WAY, joined, label_scene, tall_buildings
from uavplan.mapping.world_file import PlanningProblem
from uavplan.mission.mission_loop import MISSION_METHOD, Outcome
from uavplan.mission.navigation import Strategy
from uavplan.mission.stages import PLAN_STAGES, MapSource
from uavplan.pipeline.bundled_worlds import scenario_class
from uavplan.pipeline.files import bundled, write_json
from uavplan.pipeline.parallel import map_runs
from uavplan.planning.result import Method

QUICK_CAMERA = {"width": 320, "height": 240}
OUTSIDE_BAND = (WAY, CLOSED)  # labels a sensor with the stated margins can decide (mapping.scenes.labels)


def way_exists(scenario) -> bool:
    """Is there a rho-safe way from start to target among the true tall buildings? (GEOS)

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario (world, start, targets, camera, noise, battery).

    Returns
    -------
    bool
        Whether start and target lie in one piece of the rho-free space.
    """
    return joined(tall_buildings(scenario), scenario.start, scenario.target, scenario.rho)


def omniscient_length(scenario) -> float | None:
    """The exact method's length (m) on the true tall buildings: the shortest rho-safe way with
    nothing unknown, or None without one.

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario (world, start, targets, camera, noise, battery).

    Returns
    -------
    float or None
        The length (m).
    """
    from uavplan.planning.errors import PlanningError
    from uavplan.planning.exact.method import plan_exact

    problem = PlanningProblem(
        scenario.world.obstacles(scenario.altitude),
        tuple(scenario.start),
        tuple(scenario.target),
        scenario.rho,
        scenario.speed,
    )
    try:
        return plan_exact(problem, timed=False).length_m
    except PlanningError:
        return None


def mission_item(name: str, table_class: str, raw: dict, family: str, seed: int, strategy: str, **extra) -> dict:
    """One run of ``one_mission`` with the mission's defaults (the free-region map, the mission's
    planning method), and ``extra`` keys a sweep keeps beside it (a gate's width).

    Parameters
    ----------
    name : str
        The scene's name.
    table_class : str
        Its class in the table.
    raw : dict
        The scenario in its file form.
    family : str
        The family it was drawn from.
    seed : int
        Its seed.
    strategy : str
        A ``Strategy`` value.
    **extra
        More keys for the item.

    Returns
    -------
    dict
        The item.
    """
    return {
        "name": name,
        "class": table_class,
        "scenario": raw,
        "family": family,
        "seed": seed,
        "strategy": strategy,
        "map": MapSource.FREE_REGION.value,
        "method": MISSION_METHOD.value,
        **extra,
    }


def one_mission(item: dict) -> dict:
    """One (scenario, strategy) run: the row of the table (module level: picklable).

    Parameters
    ----------
    item : dict
        ``name``, ``class``, ``scenario`` (raw), ``strategy``, ``map`` (a ``MapSource`` value) and
        ``method`` (a ``Method`` value).

    Returns
    -------
    dict
        Outcome, lengths, ratio to the optimum, contacts, time.
    """
    from uavplan.mapping.errors import InputError
    from uavplan.pipeline.mission_run import SIMULATED, run_recorded
    from uavplan.planning.interest_points.planner import warm_up

    warm_up()
    raw = item["scenario"]
    try:
        scenario = parse_scenario(raw, item["name"])
    except InputError as e:  # a scene a generator got wrong: its row says so, the sweep goes on
        return error_row(item, str(e))
    t0 = time.perf_counter()
    summary, timings = run_recorded(
        scenario,
        raw,
        None,
        strategy=item["strategy"],
        map_source=MapSource(item["map"]),
        method=Method(item["method"]),
        progress=None,
    )
    optimum = omniscient_length(scenario) if len(scenario.destinations) == 1 else None
    reached = summary.outcome == Outcome.REACHED
    label = label_scene(raw)
    path_clearance = planned_clearance_m(scenario, summary.planned_paths, summary.escaped_legs)
    return {
        "scenario": item["name"],
        "class": item["class"],
        "family": item.get("family"),
        "seed": item.get("seed"),
        "label": label["label"],
        "expected": label["expected"],
        "margin_m": label["margin_m"],
        "proof_margin_m": label["proof_margin_m"],
        "uncertain_places": len(summary.uncertain_places),
        "strategy": item["strategy"],
        "map": item["map"],
        "method": item["method"],
        "variant": variant(item["strategy"], item["map"], item["method"]),
        "plan_s": sum(timings.get(stage.value, 0.0) for stage in PLAN_STAGES),
        "outcome": summary.outcome.value,
        "reason": summary.reason,
        "iterations": summary.iterations,
        "distance_m": summary.distance_m,
        "energy_used_j": summary.energy_used_j,
        "battery_j": scenario.battery_j,
        "optimum_m": optimum,
        "ratio": summary.distance_m / optimum if reached and optimum else None,
        "min_clearance_m": None if not math.isfinite(summary.min_clearance_m) else summary.min_clearance_m,
        "path_min_clearance_m": path_clearance,
        "rho": scenario.rho,
        "noise_model": scenario.noise.model,
        "way_exists": label["label"] in (WAY, BAND_WAY),
        "wall_s": time.perf_counter() - t0,
        "mission_s": timings[SIMULATED],
        "mission_wall_s": timings["total"],
    }


def planned_clearance_m(scenario, paths: list, escaped=()) -> float | None:
    """The planned paths' least distance to the true tall buildings (m; None: nothing planned
    or no building), by GEOS: the paper's contract is that the requested position keeps rho
    from every obstacle (the UAV stays within rho of it), so this is at least rho where the
    flown ``min_clearance_m`` is at least 0. A leg that begins with an escape (``escaped``)
    is measured from the escape's end: its first stretch is the UAV leaving where the last
    flight left it, a little inside rho, not a way planned there.

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario (its true buildings and altitude).
    paths : list
        The mission's planned paths (``MissionSummary.planned_paths``), points (m).
    escaped : sequence of int
        The indices of those that begin with an escape (``MissionSummary.escaped_legs``).

    Returns
    -------
    float or None
        The distance (m).
    """
    tall = tall_buildings(scenario)
    skip = set(escaped)
    starts = [1 if k in skip else 0 for k in range(len(paths))]
    lines = [shapely.LineString(np.asarray(p, dtype=float)[a:, :2]) for p, a in zip(paths, starts) if len(p) - a >= 2]
    if tall.is_empty or not lines:
        return None
    return float(min(shapely.distance(tall, lines)))


def error_row(item: dict, reason: str) -> dict:
    """The row of a scene that could not be flown (its scenario refused): outcome ``error``,
    never right, nothing flown.

    Parameters
    ----------
    item : dict
        As for ``one_mission``.
    reason : str
        Why it was refused.

    Returns
    -------
    dict
        The row, with every key ``one_mission``'s rows have.
    """
    return {
        "scenario": item["name"],
        "class": item["class"],
        "family": item.get("family"),
        "seed": item.get("seed"),
        "label": "error",
        "expected": [],
        "margin_m": None,
        "proof_margin_m": None,
        "uncertain_places": 0,
        "strategy": item["strategy"],
        "map": item["map"],
        "method": item["method"],
        "variant": variant(item["strategy"], item["map"], item["method"]),
        "plan_s": 0.0,
        "outcome": "error",
        "reason": reason,
        "iterations": 0,
        "distance_m": 0.0,
        "energy_used_j": 0.0,
        "battery_j": None,
        "optimum_m": None,
        "ratio": None,
        "min_clearance_m": None,
        "path_min_clearance_m": None,
        "rho": None,
        "noise_model": None,
        "way_exists": False,
        "wall_s": 0.0,
        "mission_s": 0.0,
        "mission_wall_s": 0.0,
    }


def variant(strategy: str, map_source: str, method: str = MISSION_METHOD.value) -> str:
    """The table's name for a strategy on a map source with a planning method: the strategy
    alone for the defaults.

    Parameters
    ----------
    strategy : str
        A ``Strategy`` value.
    map_source : str
        A ``MapSource`` value.
    method : str
        A ``Method`` value.

    Returns
    -------
    str
        ``bug1``, ``bug1 (rectangles)``, ``bug1 (interest-points)`` or ``bug1 (rectangles, interest-points)``.
    """
    notes = [
        n for n, default in ((map_source, MapSource.FREE_REGION.value), (method, MISSION_METHOD.value)) if n != default
    ]
    return f"{strategy} ({', '.join(notes)})" if notes else strategy


def right(row: dict) -> bool:
    """Whether the mission ended as its GEOS label says a right mission does
    (``mapping.scenes.labels``): ``reached`` wherever a certifiable way exists and the battery
    allows, ``no_path`` wherever it is provable, ``energy`` where the battery is short; in the
    band, no wrong claim (and an ``unresolved`` names its places).

    Parameters
    ----------
    row : dict
        A row of ``one_mission``.

    Returns
    -------
    bool
        Whether the mission did what it should.
    """
    if row["outcome"] not in row["expected"]:
        return False
    return not (row["outcome"] == "unresolved" and row["uncertain_places"] == 0)


def family_scenes(families: list[str], count: int, seed_base: int) -> list[tuple[str, str, dict, str, int]]:
    """(name, class, raw scenario, family, seed): ``count`` scenes dealt round ``families``,
    scene k of a family drawn with seed ``seed_base + k``.

    Parameters
    ----------
    families : list of str
        Names in ``mapping.scenes.families.FAMILIES``.
    count : int
        Scenes in all.
    seed_base : int
        The first seed.

    Returns
    -------
    list of tuple
        The scenes.
    """
    from uavplan.mapping.scenes.families import FAMILIES

    out = []
    for k in range(count):
        family, seed = families[k % len(families)], seed_base + k // len(families)
        raw = FAMILIES[family](seed)
        out.append((f"{family}_{seed}", family, raw, family, seed))
    return out


def scenarios(towns: int, quick: bool) -> list[tuple[str, str, dict]]:
    """(name, class, raw scenario): the bundled files, then ``towns`` seeded random towns.

    Parameters
    ----------
    towns : int
        How many random towns after the bundled files.
    quick : bool
        Photos of 320 x 240 pixels (about 4x faster).

    Returns
    -------
    list of tuple
        (name, class, raw scenario).
    """
    from uavplan.mapping.scenes.trap_scenarios import DENSITIES, random_town

    out = []
    for f in sorted(bundled("scenarios").glob("*.json")):
        out.append((f.stem, scenario_class(f.name), json.loads(f.read_text(encoding="utf-8"))))
    densities = list(DENSITIES)
    for k in range(towns):
        out.append((f"seeded_town_{k}", "random town", random_town(1000 + k, densities[k % len(densities)])))
    if quick:
        out = [(n, c, {**raw, "camera": {**raw.get("camera", {}), **QUICK_CAMERA}}) for n, c, raw in out]
    return out


def plot(rows: list[dict], png: Path) -> None:
    """The ratio flown / optimum by scenario class, one marker colour per strategy; misses on top.

    Parameters
    ----------
    rows : list of dict
        Rows of ``one_mission``.
    png : Path
        The PNG to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    classes = sorted({r["class"] for r in rows})
    strategies = sorted({r["variant"] for r in rows})
    fig, ax = plt.subplots(figsize=(10, 5), dpi=120)
    for j, st in enumerate(strategies):
        for i, c in enumerate(classes):
            sel = [r for r in rows if r["class"] == c and r["variant"] == st]
            x = i + (j - (len(strategies) - 1) / 2) * 0.25
            ratios = [r["ratio"] for r in sel if r["ratio"] is not None]
            ax.plot([x] * len(ratios), ratios, "o", color=f"C{j}", alpha=0.7, label=st if i == 0 else None)
            wrong = sum(not right(r) for r in sel)
            if wrong:
                ax.annotate(
                    f"{wrong} wrong",
                    (x, 1.0),
                    textcoords="offset points",
                    xytext=(0, -14),
                    ha="center",
                    fontsize=7,
                    color=f"C{j}",
                )
    ax.set_xticks(range(len(classes)), classes, rotation=20, fontsize=8)
    ax.axhline(1.0, color="0.5", linewidth=0.8)
    ax.set_ylabel("distance flown / omniscient optimum")
    ax.set_title("uavplan bench missions: the ratio by scenario class (reached missions)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


def _percentile(values: list[float], q: float) -> float | None:
    return float(np.percentile(values, q)) if values else None


def summarise(rows: list[dict], key: str) -> dict:
    """Per value of ``key`` (the variant, or variant and family): missions, right, contacts,
    and the ratio flown / omniscient exact optimum (median, 95th percentile, worst) of the
    missions that reached.

    Parameters
    ----------
    rows : list of dict
        Rows of ``one_mission``.
    key : str
        The row key to group by.

    Returns
    -------
    dict
        Group -> figures.
    """
    out = {}
    for group in dict.fromkeys(r[key] for r in rows):
        sel = [r for r in rows if r[key] == group]
        ratios = sorted(r["ratio"] for r in sel if r["ratio"] is not None)
        beyond = [r["min_clearance_m"] - r["rho"] for r in sel if r["min_clearance_m"] is not None]
        out[group] = {
            "missions": len(sel),
            "right": sum(right(r) for r in sel),
            "right_outside_band": sum(right(r) for r in sel if r["label"] in OUTSIDE_BAND),
            "outside_band": sum(1 for r in sel if r["label"] in OUTSIDE_BAND),
            "band": sum(1 for r in sel if r["label"] not in (*OUTSIDE_BAND, "error")),
            "errors": sum(1 for r in sel if r["outcome"] == "error"),
            "band_reached": sum(1 for r in sel if r["label"] == BAND_WAY and r["outcome"] == "reached"),
            "band_way": sum(1 for r in sel if r["label"] == BAND_WAY),
            "contacts": sum(1 for r in sel if r["min_clearance_m"] is not None and r["min_clearance_m"] <= 0),
            # planned closer than rho to a true wall (the guarantee broken; rounding aside)
            "paths_within_rho": sum(
                1 for r in sel if r["path_min_clearance_m"] is not None and r["path_min_clearance_m"] < r["rho"] - 1e-6
            ),
            # flew more energy than the battery held: a UAV short of home
            "overdrawn": sum(1 for r in sel if r["battery_j"] is not None and r["energy_used_j"] > r["battery_j"]),
            "least_clearance_m": min(
                (r["min_clearance_m"] for r in sel if r["min_clearance_m"] is not None), default=None
            ),
            "least_path_clearance_m": min(
                (r["path_min_clearance_m"] for r in sel if r["path_min_clearance_m"] is not None), default=None
            ),
            # the flights' own clearance beyond rho (m; the tracking and the fix's error in it)
            "least_flown_beyond_rho_m": min(beyond, default=None),
            "p5_flown_beyond_rho_m": _percentile(beyond, 5),
            "flown_within_rho": sum(b < 0 for b in beyond),
            "flown_near_walls": len(beyond),  # missions with a tall wall in range of a leg
            "median_ratio": _percentile(ratios, 50),
            "p95_ratio": _percentile(ratios, 95),
            "worst_ratio": ratios[-1] if ratios else None,
            "iterations": int(sum(r["iterations"] for r in sel)),
            "distance_m": float(sum(r["distance_m"] for r in sel)),
            "plan_s": float(sum(r["plan_s"] for r in sel)),
            "wall_s": float(sum(r["wall_s"] for r in sel)),
        }
    return out


def run_missions_bench(
    strategies=None,
    towns: int = 10,
    workers: int = 1,
    scheduler: str | None = None,
    out: str = "out/bench_missions",
    quick: bool = False,
    maps=None,
    methods=None,
    families: list[str] | None = None,
    count: int = 32,
    seed_base: int = 0,
    bundled: bool = True,
    noise_model: str | None = None,
) -> int:
    """``uavplan bench missions``: every strategy on every scene, against GEOS labels and the
    omniscient exact optimum.

    Parameters
    ----------
    strategies : list of str, optional
        The strategies (default free-space and bug1).
    towns : int
        Random towns besides the bundled scenarios.
    workers : int
        Worker processes (1: in this process).
    scheduler : str, optional
        A Dask scheduler address (``tcp://host:8786``) to run on; None: local.
    out : str
        The folder for the JSON and the PNG.
    quick : bool
        Photos of 320 x 240 pixels (about 4x faster).
    maps : list of str, optional
        The map sources (``MapSource`` values; default the free region only): with several,
        every strategy runs on each, side by side.
    methods : list of str, optional
        The planning methods (``Method`` values; default the mission's, ``MISSION_METHOD``, only), side by
        side in the same way.
    families : list of str, optional
        Scene families (``mapping.scenes.families``) to draw ``count`` scenes from.
    count : int
        Family scenes in all.
    seed_base : int
        The families' first seed.
    bundled : bool
        Whether the bundled scenarios (and ``towns`` random towns) run too.
    noise_model : str, optional
        Every scene's ``noise.model`` (``independent`` or ``gauss-markov``); None: each its own.

    Returns
    -------
    int
        Exit code: 0 when every mission was right and none touched a building, else 1.
    """
    strategies = strategies or [Strategy.FREE_SPACE.value, Strategy.BUG1.value]
    maps = maps or [MapSource.FREE_REGION.value]
    methods = methods or [MISSION_METHOD.value]
    scenes: list[tuple[str, str, dict, str | None, int | None]]  # name, class, scenario, family, seed
    scenes = [(n, c, raw, None, None) for n, c, raw in scenarios(towns, quick)] if bundled else []
    if families:
        drawn = family_scenes(families, count, seed_base)
        if quick:
            drawn = [
                (n, c, {**raw, "camera": {**raw.get("camera", {}), **QUICK_CAMERA}}, f, sd)
                for n, c, raw, f, sd in drawn
            ]
        scenes += drawn
    if noise_model is not None:
        scenes = [
            (n, c, {**raw, "noise": {**raw.get("noise", {}), "model": noise_model}}, f, sd)
            for n, c, raw, f, sd in scenes
        ]
    items = [
        {"name": n, "class": c, "scenario": raw, "family": fam, "seed": sd, "strategy": st, "map": m, "method": k}
        for n, c, raw, fam, sd in scenes
        for st in strategies
        for m in maps
        for k in methods
    ]
    t0 = time.perf_counter()
    rows = map_runs(one_mission, items, workers=workers, scheduler=scheduler, desc="missions")
    wall = time.perf_counter() - t0
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    width = max(12, *(len(r["variant"]) + 2 for r in rows))
    print(
        f"{'scene':<22}{'strategy':<{width}}{'label':<12}{'outcome':<17}{'iter':>5}{'flown m':>9}{'optimum m':>10}"
        f"{'ratio':>7}{'clear m':>8}{'path m':>7}{'right':>6}"
    )
    for r in rows:
        opt = f"{r['optimum_m']:.0f}" if r["optimum_m"] else "-"
        ratio = f"{r['ratio']:.2f}" if r["ratio"] else "-"
        clear = f"{r['min_clearance_m']:.1f}" if r["min_clearance_m"] is not None else "-"
        path = f"{r['path_min_clearance_m']:.1f}" if r["path_min_clearance_m"] is not None else "-"
        print(
            f"{r['scenario']:<22}{r['variant']:<{width}}{r['label']:<12}{r['outcome']:<17}{r['iterations']:>5}"
            f"{r['distance_m']:>9.0f}{opt:>10}{ratio:>7}{clear:>8}{path:>7}{'yes' if right(r) else 'NO':>6}"
        )
    summary = summarise(rows, "variant")
    for r in rows:
        r["variant_family"] = f"{r['variant']} / {r['class']}"
    by_family = summarise(rows, "variant_family")
    print()
    print(
        f"{'variant / family':<40}{'right':>8}{'outside band':>14}{'band reached':>14}{'contacts':>9}"
        f"{'path<rho':>9}{'overdrawn':>10}{'median':>8}{'p95':>7}{'worst':>7}"
    )
    for group, s in {**by_family, **summary}.items():

        def f(v):
            return "-" if v is None else f"{v:.2f}"

        print(
            f"{group:<40}{s['right']:>4}/{s['missions']:<3}{s['right_outside_band']:>9}/{s['outside_band']:<4}"
            f"{s['band_reached']:>9}/{s['band_way']:<4}{s['contacts']:>9}{s['paths_within_rho']:>9}"
            f"{s['overdrawn']:>10}{f(s['median_ratio']):>8}"
            f"{f(s['p95_ratio']):>7}{f(s['worst_ratio']):>7}"
        )
    for variant, s in summary.items():
        if s["flown_near_walls"]:
            print(
                f"{variant}: least flown clearance {s['least_flown_beyond_rho_m']:+.2f} m beyond rho, "
                f"5th percentile {s['p5_flown_beyond_rho_m']:+.2f} m, "
                f"{s['flown_within_rho']} of {s['flown_near_walls']} flown within rho"
            )
    print(f"wall time {wall:.0f} s for {len(rows)} missions ({workers} workers)")
    write_json(
        folder / "missions.json",
        {
            "rows": rows,
            "summary": summary,
            "by_family": by_family,
            "quick": quick,
            "families": families,
            "count": count,
            "seed_base": seed_base,
            "wall_s": wall,
        },
    )
    plot(rows, folder / "missions.png")
    print(f"wrote: {folder / 'missions.json'}, {folder / 'missions.png'}")
    broken = any(s["contacts"] or s["paths_within_rho"] or s["overdrawn"] for s in summary.values())
    return 0 if all(right(r) for r in rows) and not broken else 1
