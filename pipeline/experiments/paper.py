"""The paper's comparisons on our code: figures 8, 9, 15 and 16, and an index against the paper.

- ``fig8``: how often APF reaches the target as obstacles grow (4-19), our success beside it.
- ``fig9``: on the runs APF reached, the straight distance, our length and APF's; energy at 80 J/m.
- ``fig15``: plan time vs area size (400 x 600 m to 20000 x 20000 m, 19 obstacles).
- ``fig16``: plan time vs start-goal distance (Table III destinations, start (10, 50)).

A run is a module-level function of one picklable tuple, so ``pipeline.parallel`` can run
them here, in local processes (``--workers``) or on Dask (``--scheduler``). Every path is
checked with GEOS against the obstacles before it counts as a success.
"""

from __future__ import annotations

import math
import statistics
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import shapely  # noqa: E402

from uavplan.mapping.scenes.synthetic_worlds import PAPER_GOALS, obstructed_world, paper_like_world  # noqa: E402
from uavplan.mapping.world_file import PlanningProblem  # noqa: E402
from uavplan.pipeline.exports.plots import save_figure  # noqa: E402
from uavplan.pipeline.files import write_json  # noqa: E402
from uavplan.pipeline.parallel import map_runs  # noqa: E402
from uavplan.planning.baselines.apf import APFFailure, APFParams, apf_tuned  # noqa: E402
from uavplan.planning.baselines.grid_search import grid_plan  # noqa: E402
from uavplan.planning.errors import NoPathError  # noqa: E402
from uavplan.planning.exact.method import plan_exact  # noqa: E402
from uavplan.planning.interest_points.planner import plan, warm_up  # noqa: E402
from uavplan.planning.tolerance import RHO_RTOL  # noqa: E402

ENERGY_J_PER_M = 80.0  # paper section VI-A, after [71]
OBSTACLE_COUNTS = tuple(range(4, 20))
FIG15_AREAS = ((400, 600), (1000, 1000), (2000, 2000), (6000, 6000), (10000, 10000), (20000, 20000))
GRID_CELL_M = 10.0


def apf_params(problem: PlanningProblem) -> APFParams:
    """One APF setting for every world: steps of rho / 4, influence 3 rho.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).

    Returns
    -------
    APFParams
        The setting.
    """
    return APFParams(step=problem.rho / 4, d0=3 * problem.rho, d_star=5 * problem.rho)


def verified(problem: PlanningProblem, path) -> bool:
    """GEOS: the path keeps rho from every obstacle side and area, and ends where it should.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    path : sequence of (x, y)
        The path (m).

    Returns
    -------
    bool
        Whether it is safe and joins start and goal.
    """
    if tuple(path[0]) != tuple(problem.start) or tuple(path[-1]) != tuple(problem.goal):
        return False
    line = shapely.LineString(path)
    geoms = list(problem.obstacle_map.obstacle_geometries())
    geoms += [shapely.LineString([s[:2], s[2:]]) for s in problem.obstacle_map.segments()]
    return min(line.distance(g) for g in geoms) >= problem.rho * (1 - RHO_RTOL) - 1e-9


def solvable(problem: PlanningProblem) -> bool:
    """Independent of every planner: start and goal in one component of the rho-free space.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).

    Returns
    -------
    bool
        Whether a rho-safe way exists.
    """
    m = problem.obstacle_map
    grown = shapely.union_all([g.buffer(problem.rho, quad_segs=32) for g in m.obstacle_geometries()])
    free = shapely.Polygon(m.boundary).buffer(-problem.rho, join_style="mitre").difference(grown)
    a, b = shapely.Point(problem.start), shapely.Point(problem.goal)
    return any(part.covers(a) and part.covers(b) for part in getattr(free, "geoms", [free]))


def run_obstructed(args: tuple[int, int]) -> dict:
    """One figure 8/9 run: n obstacles, a seed; ours (Dijkstra, as the paper) and tuned APF.

    Parameters
    ----------
    args : tuple of int
        (n obstacles, seed).

    Returns
    -------
    dict
        The row.
    """
    n, seed = args
    warm_up()
    problem = obstructed_world(n, seed)
    row: dict[str, Any] = {
        "n": n,
        "seed": seed,
        "sdd_m": math.dist(problem.start, problem.goal),
        "solvable": solvable(problem),
    }
    try:
        ours = plan(problem, "dijkstra")
        row.update(ours_ok=verified(problem, ours.path), ours_length_m=ours.length_m, ours_s=ours.stats.plan_seconds)
    except NoPathError:
        row.update(ours_ok=False, ours_length_m=None, ours_s=None)
    try:  # the exact method (planning.exact.method): complete, and the shortest path keeping rho
        exact = plan_exact(problem)
        row.update(exact_ok=verified(problem, exact.path), exact_length_m=exact.length_m, exact_s=exact.plan_seconds)
    except NoPathError:
        row.update(exact_ok=False, exact_length_m=None, exact_s=None)
    try:
        apf = apf_tuned(problem, apf_params(problem))
        row.update(
            apf_outcome="reached" if verified(problem, apf.path) else "collision",
            apf_length_m=apf.length_m,
            apf_s=apf.stats.plan_seconds,
        )
    except APFFailure as e:
        row.update(apf_outcome=e.outcome, apf_length_m=None, apf_s=None)
    return row


def _timed_methods(problem: PlanningProblem, repeats: int) -> dict:
    out = {}
    for name, fn in (
        ("ours_dijkstra", lambda: plan(problem, "dijkstra")),
        ("ours_astar", lambda: plan(problem, "astar")),
        ("apf", lambda: apf_tuned(problem, apf_params(problem))),
        ("grid_astar", lambda: grid_plan(problem, GRID_CELL_M, "astar")),
    ):
        times: list[float] = []
        length: float | None = None
        ok: bool | str = False
        for _ in range(repeats):
            try:
                r = fn()
                times.append(math.nan if r.stats.plan_seconds is None else r.stats.plan_seconds)
                length, ok = r.length_m, verified(problem, r.path)
            except (APFFailure, NoPathError) as e:
                times.append(float("nan"))
                length, ok = None, getattr(e, "outcome", "no path")
        finite = [t for t in times if not math.isnan(t)]
        out[name] = {
            "median_s": statistics.median(finite) if finite else None,
            "std_s": statistics.pstdev(finite) if len(finite) > 1 else 0.0,
            "length_m": length,
            "ok": ok,
        }
    return out


def run_area(args: tuple[float, float, int]) -> dict:
    """One figure 15 run: plan times on the paper world scaled to an area.

    Parameters
    ----------
    args : tuple
        (width m, height m, repeats).

    Returns
    -------
    dict
        The row.
    """
    width, height, repeats = args
    warm_up()
    problem = paper_like_world(area=float(width), height=float(height))
    return {"width_m": width, "height_m": height, **_timed_methods(problem, repeats)}


def run_destination(args: tuple[float, float, int]) -> dict:
    """One figure 16 run: plan times to one Table III destination.

    Parameters
    ----------
    args : tuple
        (goal x m, goal y m, repeats).

    Returns
    -------
    dict
        The row.
    """
    gx, gy, repeats = args
    warm_up()
    problem = paper_like_world((gx, gy))
    return {"goal": [gx, gy], "distance_m": math.dist(problem.start, (gx, gy)), **_timed_methods(problem, repeats)}


# ---- the experiments ------------------------------------------------------------------------
def _obstructed_runs(runs: int, seed: int, workers: int, scheduler: str | None) -> list[dict]:
    per_n = max(1, runs // len(OBSTACLE_COUNTS))
    items = [(n, seed + k) for n in OBSTACLE_COUNTS for k in range(per_n)]
    return map_runs(run_obstructed, items, workers=workers, scheduler=scheduler, desc="obstructed worlds")


def fig8(out: Path, rows: list[dict]) -> dict:
    """Figure 8: success against the number of obstacles (ours, tuned APF, exact), on GEOS-solvable worlds.

    Parameters
    ----------
    out : Path
        The folder the figures and JSON go to.
    rows : list of dict
        The runs (``run_obstructed``).

    Returns
    -------
    dict
        The figure's numbers and claims.
    """
    table: list[dict[str, Any]] = []
    for n in OBSTACLE_COUNTS:
        mine = [r for r in rows if r["n"] == n]
        solv = [r for r in mine if r["solvable"]]
        table.append(
            {
                "n": n,
                "runs": len(mine),
                "solvable": len(solv),
                "apf_success": sum(r["apf_outcome"] == "reached" for r in solv) / max(len(solv), 1),
                "ours_success": sum(r["ours_ok"] for r in solv) / max(len(solv), 1),
                "apf_outcomes": {
                    o: sum(r["apf_outcome"] == o for r in solv) for o in sorted({r["apf_outcome"] for r in solv})
                },
            }
        )
    fig, ax = plt.subplots(figsize=(7, 4), dpi=120)
    ax.plot([t["n"] for t in table], [t["apf_success"] for t in table], "o-", color="red", label="APF (tuned lambda)")
    ax.plot(
        [t["n"] for t in table], [t["ours_success"] for t in table], "s-", color="green", label="interest points (ours)"
    )
    ax.set_ylim(-0.05, 1.05)
    save_figure(
        fig,
        ax,
        out / "fig8_success.png",
        xlabel="number of obstacles",
        ylabel="probability of reaching the target",
        title="Measured probability to reach the target (paper figure 8)",
    )
    result = {
        "rows": table,
        "runs": len(rows),
        "solvable_runs": sum(r["solvable"] for r in rows),
        "ours_success_on_solvable": _share([r["ours_ok"] for r in rows if r["solvable"]]),
        "apf_success_on_solvable": _share([r["apf_outcome"] == "reached" for r in rows if r["solvable"]]),
        # solvable (the rho-free space connects start and goal) yet no interest-point path:
        # every such world seen so far hinges on a passage barely wider than 2 rho, where
        # no eq. (13) point lies; listed so that anyone can look at them
        "ours_missed": [[r["n"], r["seed"]] for r in rows if r["solvable"] and not r["ours_ok"]],
        "exact_success_on_solvable": _share([r["exact_ok"] for r in rows if r["solvable"]]),
        "exact_missed": [[r["n"], r["seed"]] for r in rows if r["solvable"] and not r["exact_ok"]],
        "exact_found_unsolvable": [[r["n"], r["seed"]] for r in rows if not r["solvable"] and r["exact_ok"]],
        "exact_shorter_by_m_median": _median(
            [r["ours_length_m"] - r["exact_length_m"] for r in rows if r["ours_ok"] and r["exact_ok"]]
        ),
    }
    write_json(out / "fig8.json", result)
    print(
        f"fig8: {result['runs']} runs, {result['solvable_runs']} solvable; success on solvable worlds: "
        f"ours {result['ours_success_on_solvable']:.3f}, exact {result['exact_success_on_solvable']:.3f}, "
        f"APF {result['apf_success_on_solvable']:.3f}"
    )
    return result


def _median(values) -> float:
    values = sorted(values)
    return float(values[len(values) // 2]) if values else float("nan")


def _share(flags) -> float:
    flags = list(flags)
    return sum(flags) / len(flags) if flags else float("nan")


def fig9(out: Path, rows: list[dict]) -> dict:
    """Figure 9: path length against APF's where both reached the goal.

    Parameters
    ----------
    out : Path
        The folder the figures and JSON go to.
    rows : list of dict
        The runs (``run_obstructed``).

    Returns
    -------
    dict
        The figure's numbers and claims.
    """
    both = sorted((r for r in rows if r["apf_outcome"] == "reached" and r["ours_ok"]), key=lambda r: r["ours_length_m"])
    sdd = [r["sdd_m"] for r in both]
    ours = [r["ours_length_m"] for r in both]
    apf = [r["apf_length_m"] for r in both]
    fig, ax = plt.subplots(figsize=(7, 4), dpi=120)
    ax.plot(sdd, color="blue", label="shortest direct distance")
    ax.plot(ours, color="green", label="interest points (ours)")
    ax.plot(apf, color="red", linewidth=0.8, label="APF")
    save_figure(
        fig,
        ax,
        out / "fig9_lengths.png",
        xlabel="experiment (ordered by our path length)",
        ylabel="path length (m)",
        title="Path lengths where APF succeeds (paper figure 9)",
    )
    mean = lambda xs: float(np.mean(xs)) if xs else float("nan")  # noqa: E731
    result = {
        "runs": len(both),
        "sdd_m": sdd,
        "ours_m": ours,
        "apf_m": apf,
        "mean_sdd_m": mean(sdd),
        "mean_ours_m": mean(ours),
        "mean_apf_m": mean(apf),
        "energy_ours_j": ENERGY_J_PER_M * mean(ours),
        "energy_apf_j": ENERGY_J_PER_M * mean(apf),
        "ours_never_longer": all(o <= a + 1e-6 for o, a in zip(ours, apf)),
    }
    write_json(out / "fig9.json", result)
    print(
        f"fig9: {len(both)} runs where both succeed; mean length ours {result['mean_ours_m']:.1f} m, "
        f"APF {result['mean_apf_m']:.1f} m; energy at 80 J/m ours {result['energy_ours_j']:.0f} J, "
        f"APF {result['energy_apf_j']:.0f} J"
    )
    return result


def _time_plot(rows, x, xlabel, png, title, log_x=False):
    fig, ax = plt.subplots(figsize=(7, 4), dpi=120)
    for key, style in (("ours_dijkstra", "s-"), ("ours_astar", "d-"), ("apf", "o-"), ("grid_astar", "^-")):
        ys = [r[key]["median_s"] if r[key]["median_s"] is not None else np.nan for r in rows]
        ax.plot(x, ys, style, label=key.replace("_", " "))
    ax.set_yscale("log")
    if log_x:
        ax.set_xscale("log")
    save_figure(fig, ax, png, xlabel=xlabel, ylabel="execution time (s)", title=title)


def _time_table(rows, label):
    keys = ("ours_dijkstra", "ours_astar", "apf", "grid_astar")
    print(f"{label:>16}  " + "  ".join(f"{k:>14}" for k in keys))
    for r, name in rows:
        cells = [
            f"{r[k]['median_s'] * 1e3:11.2f} ms" if r[k]["median_s"] is not None else f"{str(r[k]['ok']):>14}"
            for k in keys
        ]
        print(f"{name:>16}  " + "  ".join(cells))


def fig15(out: Path, repeats: int, workers: int, scheduler: str | None, quick: bool) -> dict:
    """Figure 15: plan time against the area.

    Parameters
    ----------
    out : Path
        The folder the figures and JSON go to.
    repeats : int
        Timings per area (the median is kept).
    workers : int
        Worker processes (1: in this process).
    scheduler : str, optional
        A Dask scheduler address (``tcp://host:8786``) to run on; None: local.
    quick : bool
        Fewer and smaller runs (for CI and a first look).

    Returns
    -------
    dict
        The figure's numbers and claims.
    """
    areas = FIG15_AREAS[::2] if quick else FIG15_AREAS
    rows = map_runs(
        run_area, [(w, h, repeats) for w, h in areas], workers=workers, scheduler=scheduler, desc="fig15 areas"
    )
    x = [r["width_m"] * r["height_m"] for r in rows]
    _time_plot(
        rows,
        x,
        "area (m^2)",
        out / "fig15_time_vs_area.png",
        "Execution time vs area size, 19 obstacles (paper figure 15)",
        log_x=True,
    )
    ours = [r["ours_dijkstra"]["median_s"] for r in rows]
    grid = [r["grid_astar"]["median_s"] for r in rows if r["grid_astar"]["median_s"]]
    result = {
        "rows": rows,
        "ours_max_over_min": max(ours) / min(ours),
        "grid_max_over_min": max(grid) / min(grid) if grid else None,
    }
    write_json(out / "fig15.json", result)
    _time_table([(r, f"{r['width_m']}x{r['height_m']}") for r in rows], "area (m)")
    print(f"fig15: ours max/min over areas {result['ours_max_over_min']:.2f}; grid {result['grid_max_over_min']:.0f}")
    return result


def fig16(out: Path, repeats: int, workers: int, scheduler: str | None, quick: bool) -> dict:
    """Figure 16: plan time against the distance to the destination.

    Parameters
    ----------
    out : Path
        The folder the figures and JSON go to.
    repeats : int
        Timings per destination (the median is kept).
    workers : int
        Worker processes (1: in this process).
    scheduler : str, optional
        A Dask scheduler address (``tcp://host:8786``) to run on; None: local.
    quick : bool
        Fewer and smaller runs (for CI and a first look).

    Returns
    -------
    dict
        The figure's numbers and claims.
    """
    goals = PAPER_GOALS[::3] if quick else PAPER_GOALS
    rows = map_runs(
        run_destination,
        [(g[0], g[1], repeats) for g in goals],
        workers=workers,
        scheduler=scheduler,
        desc="fig16 destinations",
    )
    _time_plot(
        rows,
        [r["distance_m"] for r in rows],
        "start-destination distance (m)",
        out / "fig16_time_vs_distance.png",
        "Execution time vs distance, 20000 x 20000 m, 19 obstacles (paper figure 16)",
    )
    ours = [r["ours_dijkstra"]["median_s"] for r in rows]
    apf = [r["apf"]["median_s"] for r in rows if r["apf"]["median_s"]]
    result = {
        "rows": rows,
        "ours_mean_s": float(np.mean(ours)),
        "ours_std_s": float(np.std(ours)),
        "apf_mean_s": float(np.mean(apf)) if apf else None,
        "apf_std_s": float(np.std(apf)) if apf else None,
        "apf_reached": sum(bool(r["apf"]["median_s"]) for r in rows),
    }
    write_json(out / "fig16.json", result)
    _time_table([(r, f"{r['distance_m']:.0f} m") for r in rows], "distance")
    return result


def index(out: Path, results: dict) -> None:
    """index.md: our numbers next to the paper's, figure by figure.

    Parameters
    ----------
    out : Path
        The folder the figures and JSON go to.
    results : dict
        Every figure's numbers and claims.
    """
    f8, f9, f15, f16 = (results.get(k) for k in ("fig8", "fig9", "fig15", "fig16"))
    lines = [
        "# The paper's comparisons, reproduced",
        "",
        "Numbers from `uavplan experiments all`; the paper's from Bashir et al., section VI.",
        "",
        "| figure | the paper | ours | agrees |",
        "| --- | --- | --- | --- |",
    ]
    if f8:
        missed = len(f8["ours_missed"])
        verdict = (
            "yes"
            if missed == 0
            else f"partly: APF falls as the paper says, but ours missed {missed} solvable worlds "
            "(`ours_missed` in fig8.json: passages barely wider than 2 rho hold no interest point)"
        )
        lines.append(
            f"| 8 | APF's success falls as obstacles grow; ours always reached the target | ours "
            f"{f8['ours_success_on_solvable']:.3f}, APF {f8['apf_success_on_solvable']:.3f} on "
            f"{f8['solvable_runs']} solvable worlds | {verdict} |"
        )
        lines.append(
            f"| 8, exact method | (beyond the paper) | exact {f8['exact_success_on_solvable']:.3f} on the same "
            f"worlds, missed {len(f8['exact_missed'])}; shorter than the interest points by "
            f"{f8['exact_shorter_by_m_median']:.2f} m (median) | "
            f"{'complete' if not f8['exact_missed'] else 'NO: see exact_missed'} |"
        )
    if f9:
        cheaper = f9["energy_ours_j"] <= f9["energy_apf_j"]
        lines.append(
            f"| 9 | energy at 80 J/m: 701.2 J (ours) vs 3155.2 J (APF) | {f9['energy_ours_j']:.0f} J vs "
            f"{f9['energy_apf_j']:.0f} J over {f9['runs']} runs | "
            f"{'direction yes, size no (our APF is tuned per world)' if cheaper else 'no'} |"
        )
    if f15:
        lines.append(
            f"| 15 | our time unaffected by area; APF slower beyond 6000 x 6000 | ours max/min "
            f"{f15['ours_max_over_min']:.2f} across areas, grid {f15['grid_max_over_min'] or float('nan'):.0f} | "
            f"{'yes' if f15['ours_max_over_min'] < 3 else 'no'} |"
        )
    if f16:
        apf = f"{f16['apf_mean_s']:.3f} s" if f16["apf_mean_s"] else "never reached"
        lines.append(
            f"| 16 | ours 2.22 (std 0.07), APF 163.96 (std 4.67), paper's units | "
            f"ours {f16['ours_mean_s'] * 1e3:.2f} ms "
            f"(std {f16['ours_std_s'] * 1e3:.2f}), APF {apf} | ours is the faster: "
            f"{'yes' if not f16['apf_mean_s'] or f16['ours_mean_s'] < f16['apf_mean_s'] else 'no'} |"
        )
    lines += ["", "Plots: " + ", ".join(sorted(p.name for p in out.glob("fig*.png"))), ""]
    (out / "index.md").write_text("\n".join(lines))
