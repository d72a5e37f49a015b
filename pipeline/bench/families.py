"""``uavplan bench plan --polygon-sides ... --tiny ...``: the planner's hard families, with the
growth exponent and the peak memory of each row.

- ``--polygon-sides K,...``: one polygon of K sides across the way, three shapes
  (``mapping.scenes.synthetic_worlds.polygon_sides_world``: circle, comb, star);
- ``--tiny N,...``: N squares of 0.5 m (``tiny_obstacles_world``, rho 1 m);
- ``--growth N,...``: N random rectangles covering 10 % of the area (``random_rectangle_world``,
  seed 0), for the plan time and memory against N (``--plot``: ``growth_png``).

Each row plans with A* (the median of up to ``ASTAR_REPEATS`` plans, the first included, while
they take under ``REPEAT_BUDGET_S`` together) and
Dijkstra where it is affordable (lengths compared), in a fresh process, so that its peak
resident memory (``ru_maxrss``) is the row's own: the baseline is the same process after
``warm_up`` (numba loaded), measured in the same run.
"""

from __future__ import annotations

import multiprocessing
import resource
import statistics
import time
from collections.abc import Sequence
from typing import Any

from uavplan.mapping.scenes.synthetic_worlds import (
    POLYGON_SHAPES,
    polygon_sides_world,
    random_rectangle_world,
    tiny_obstacles_world,
)
from uavplan.pipeline.bench.tables import growth_exponent, print_table, seconds
from uavplan.pipeline.progress import progress

DIJKSTRA_MAX_SIDES = 2000  # Dijkstra settles every vertex: beyond, A* alone
ASTAR_REPEATS = 3  # A*'s time is the median of up to this many plans of the row's world (the first included)
REPEAT_BUDGET_S = 5.0  # s: no further plan once the row's plans took this long (10^5 squares: one)


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: kilobytes


def _row(job: tuple) -> dict:
    """One row, run in its own process: build the world, plan, report times and peak memory."""
    from uavplan.planning.errors import NoPathError
    from uavplan.planning.interest_points.planner import plan, warm_up

    family, shape, size = job
    warm_up()
    base_mb = _peak_mb()
    if family == "polygon":
        problem = polygon_sides_world(shape, size)
    elif family == "random":
        problem = random_rectangle_world(size, seed=0)
    else:
        problem = tiny_obstacles_world(size)
    sides = len(problem.obstacle_map.segments())
    out: dict[str, Any] = {"family": family, "shape": shape, "size": size, "sides": sides}
    times: list[float] = []
    while len(times) < ASTAR_REPEATS and sum(times) < REPEAT_BUDGET_S:
        t0 = time.perf_counter()
        try:
            astar = plan(problem, "astar")
            out.update(length_m=astar.length_m, vertices=astar.stats.vertices)
        except NoPathError:
            out.update(length_m=None, vertices=None)
        times.append(time.perf_counter() - t0)
    out["astar_s"] = statistics.median(times)
    if family == "polygon" and sides <= DIJKSTRA_MAX_SIDES:
        t0 = time.perf_counter()
        try:
            d = plan(problem, "dijkstra").length_m
        except NoPathError:
            d = None
        out["dijkstra_s"] = time.perf_counter() - t0
        out["agree"] = d == out["length_m"] or (
            d is not None and out["length_m"] is not None and abs(d - out["length_m"]) <= 1e-9 * d
        )
    out.update(peak_mb=_peak_mb(), baseline_mb=base_mb)
    return out


def run_families(polygon_sides: Sequence[int], tiny: Sequence[int], growth: Sequence[int] = ()) -> list[dict]:
    """Measure and print the families; the rows (for ``--json``).

    Parameters
    ----------
    polygon_sides : list of int
        Side counts of the one-polygon family (circle, comb, star).
    tiny : list of int
        Obstacle counts of the many-small-squares family.
    growth : list of int
        Rectangle counts of the random family.

    Returns
    -------
    list of dict
        One row per world (times, lengths, peak memory).
    """
    jobs = [("polygon", s, k) for s in POLYGON_SHAPES for k in polygon_sides]
    jobs += [("tiny", "squares", n) for n in tiny] + [("random", "rectangles", n) for n in growth]
    if not jobs:
        return []
    ctx = multiprocessing.get_context("spawn")
    rows = []
    with ctx.Pool(1, maxtasksperchild=1) as pool:  # a fresh process per row: its own peak memory
        for job in progress(jobs, desc="bench families", unit="world"):
            rows.append(pool.apply(_row, (job,)))
    table = [["family", "size", "sides", "A*", "Dijkstra", "lengths", "length", "peak memory", "baseline"]]
    for r in rows:
        agree = {True: "equal", False: "DIFFER"}.get(r["agree"], "-") if "agree" in r else "-"
        table.append(
            [
                f"{r['family']} {r['shape']}",
                str(r["size"]),
                str(r["sides"]),
                seconds(r["astar_s"]),
                seconds(r.get("dijkstra_s")),
                agree,
                "no path" if r["length_m"] is None else f"{r['length_m']:.1f} m",
                f"{r['peak_mb']:.0f} MB",
                f"{r['baseline_mb']:.0f} MB",
            ]
        )
    print()
    print_table(table)
    for family, shape in sorted({(r["family"], r["shape"]) for r in rows}):
        mine = [r for r in rows if r["family"] == family and r["shape"] == shape]
        k = growth_exponent([r["size"] for r in mine], [r["astar_s"] for r in mine])
        print(f"growth, {family} {shape} (time ~ size^k): A* k = {k:.2f}")
    return rows


def growth_png(rows: list[dict], png) -> None:
    """Plan time and peak memory against size, log-log, one line per family (``--plot``).

    Parameters
    ----------
    rows : list of dict
        The families' rows (``run_families``).
    png : str or Path
        The PNG to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5), dpi=110)
    for family, shape in sorted({(r["family"], r["shape"]) for r in rows}):
        mine = sorted((r for r in rows if r["family"] == family and r["shape"] == shape), key=lambda r: r["size"])
        sizes = [r["size"] for r in mine]
        k = growth_exponent(sizes, [r["astar_s"] for r in mine])
        label = f"{family} {shape} (k = {k:.2f})" if len(mine) > 1 else f"{family} {shape}"
        left.loglog(sizes, [r["astar_s"] for r in mine], "o-", label=label)
        right.loglog(sizes, [r["peak_mb"] for r in mine], "o-", label=f"{family} {shape}")
    baseline = statistics.median(r["baseline_mb"] for r in rows)
    right.axhline(baseline, color="grey", linestyle="--", label=f"baseline {baseline:.0f} MB (imports, kernels)")
    left.set(xlabel="obstacles (polygon: sides)", ylabel="A* plan time (s)", title="time ~ size^k")
    right.set(xlabel="obstacles (polygon: sides)", ylabel="peak resident memory (MB)", title="memory")
    for ax in (left, right):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("uavplan bench plan: growth (each row in a fresh process)")
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)
