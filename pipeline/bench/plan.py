"""``uavplan bench plan``: plan time of the interest-point planner, as ratios to baselines.

Every figure is measured in the same run as its baseline (absolute times on shared machines
are noisy): the exhaustive full-graph build (``planning.baselines.exhaustive``) where it is affordable,
otherwise our own Dijkstra against our A*. Lengths are checked to agree to 1e-9 wherever two
methods ran. With ``--peers``, extremitypathfinder plans the same worlds on mitre offsets.
"""

from __future__ import annotations

import math
import statistics
import time
import warnings
from collections.abc import Sequence
from typing import Any

from uavplan.mapping.scenes.synthetic_worlds import PAPER_GOALS, paper_like_world, random_rectangle_world
from uavplan.pipeline.bench.tables import growth_exponent as loglog_slope
from uavplan.pipeline.bench.tables import print_table as text_table
from uavplan.pipeline.bench.tables import seconds
from uavplan.pipeline.files import write_json
from uavplan.pipeline.progress import progress
from uavplan.planning.baselines.exhaustive import exhaustive_plan
from uavplan.planning.interest_points.planner import plan, warm_up

REPEATS_SMALL = 7  # worlds that plan in milliseconds are timed several times (median)


def _seconds(plan_seconds: float | None) -> float:
    if plan_seconds is None:
        raise ValueError("a plan timed with timed=False in a timing benchmark")
    return plan_seconds


def _timed_plan(problem, algorithm: str, repeats: int):
    results = [plan(problem, algorithm) for _ in range(repeats)]
    return results[0], statistics.median(_seconds(r.stats.plan_seconds) for r in results)


def _agree(a: float, b: float) -> bool:
    return a == b or abs(a - b) <= 1e-9 * max(1.0, abs(b))


def _peer(problem):
    from uavplan.pipeline.bench.peers import extremitypathfinder_plan

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return extremitypathfinder_plan(problem)


def _timed_exact(problem, repeats: int):
    from uavplan.planning.exact.method import plan_exact

    results = [plan_exact(problem) for _ in range(repeats)]
    return results[0], statistics.median(_seconds(r.plan_seconds) for r in results)


BRACKET_TOLERANCE_PCT = 0.005  # issue 15: the exact length within this of the true optimum


def _measure(
    world: str,
    n: int,
    problem,
    *,
    dijkstra: bool,
    exhaustive: bool,
    peers: bool,
    exact: bool = False,
    bracket: bool = False,
) -> dict:
    astar, t_astar = _timed_plan(problem, "astar", REPEATS_SMALL if n <= 100 else 1)
    row = {
        "world": world,
        "n": n,
        "vertices": astar.stats.vertices,
        "length_m": astar.length_m,
        "astar_s": t_astar,
        "astar_expanded": astar.stats.expansions / astar.stats.vertices,
        "astar_edges_tested": astar.stats.edges_tested,
        "astar_edges_pruned": astar.stats.edges_pruned,
    }
    if dijkstra:
        dij, t_dij = _timed_plan(problem, "dijkstra", REPEATS_SMALL if n <= 100 else 1)
        row.update(dijkstra_s=t_dij, dijkstra_agrees=_agree(dij.length_m, astar.length_m))
    if exhaustive:
        ref = exhaustive_plan(problem)
        row.update(exhaustive_s=ref.seconds, exhaustive_agrees=_agree(ref.length_m, astar.length_m))
    if peers:
        length, peer_seconds = _peer(problem)
        row.update(peer_s=peer_seconds, peer_length_m=length, peer_not_shorter=astar.length_m <= length + 1e-6)
    if exact:  # the exact method (planning.exact.method): never longer than the interest points
        ex, t_ex = _timed_exact(problem, REPEATS_SMALL if n <= 100 else 1)
        row.update(
            exact_s=t_ex, exact_length_m=ex.length_m, exact_not_longer=ex.length_m <= astar.length_m * (1 + 1e-9)
        )
        if bracket:  # the true optimum lies in [lower, upper]: how far above the lower bound is ours?
            from uavplan.pipeline.bench.peers import optimum_bracket

            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                lower, upper, t_bracket = optimum_bracket(problem)
            row.update(
                bracket_lower_m=lower,
                bracket_upper_m=upper,
                bracket_s=t_bracket,
                exact_in_bracket=lower * (1 - 1e-9) <= ex.length_m <= upper * (1 + 1e-9),
                exact_over_lower_pct=100.0 * (ex.length_m - lower) / lower,
            )
    return row


def _ratio(num, den) -> str:
    return "-" if num is None or den is None else f"{num / den:.1f}x"


def _median_rows(rows: list[dict]) -> dict:
    """One row per size: medians of the times, all() of the agreement flags."""
    out = dict(rows[0])
    for key in rows[0]:
        values: list[Any] = [r.get(key) for r in rows]
        if key == "exact_over_lower_pct":
            out[key] = max(values)  # the worst seed
        elif key.endswith("_s") or key in ("vertices", "length_m", "astar_expanded", "peer_length_m", "exact_length_m"):
            out[key] = statistics.median(values)
        elif isinstance(values[0], bool):
            out[key] = all(values)
    out["seeds"] = len(rows)
    return out


def print_table(rows: list[dict], peers: bool, exact: bool = False) -> None:
    """Print the random-world rows: times, ratios against A* measured in the same run, lengths.

    Parameters
    ----------
    rows : list of dict
        The measured rows.
    peers : bool
        Include the exact peer's columns.
    exact : bool
        Include the exact method's columns.
    """
    head = [
        "world",
        "N",
        "vertices",
        "A*",
        "Dijkstra",
        "Dijkstra/A*",
        "exhaustive",
        "exhaustive/A*",
        "expanded",
        "lengths",
    ]
    if peers:
        head += ["peer", "peer/A*"]
    if exact:
        head += ["exact", "exact/A*", "exact shorter by"]
    lines = [head]
    for r in rows:
        agree = [r.get("dijkstra_agrees"), r.get("exhaustive_agrees")]
        ok = "equal" if all(a in (None, True) for a in agree) else "DIFFER"
        line = [
            r["world"],
            str(r["n"]),
            f"{r['vertices']:.0f}",
            seconds(r["astar_s"]),
            seconds(r.get("dijkstra_s")),
            _ratio(r.get("dijkstra_s"), r["astar_s"]),
            seconds(r.get("exhaustive_s")),
            _ratio(r.get("exhaustive_s"), r["astar_s"]),
            f"{100 * r['astar_expanded']:.1f} %",
            ok,
        ]
        if peers:
            tag = "" if r.get("peer_not_shorter", True) else " (ours longer!)"
            line += [seconds(r.get("peer_s")) + tag, _ratio(r.get("peer_s"), r["astar_s"])]
        if exact:
            shorter = r["length_m"] - r["exact_length_m"] if "exact_length_m" in r else None
            line += [
                seconds(r.get("exact_s")),
                _ratio(r.get("exact_s"), r["astar_s"]),
                "-" if shorter is None else f"{shorter:.2f} m",
            ]
        lines.append(line)
    text_table(lines)


def growth_exponent(rows: list[dict], key: str = "astar_s", min_n: int = 100) -> float:
    """Least-squares slope of log(time) against log(N) over the random worlds with N >= min_n.

    Parameters
    ----------
    rows : list of dict
        The measured rows.
    key : str
        The time column.
    min_n : int
        The smallest N fitted.

    Returns
    -------
    float
        The exponent k of time ~ N^k.
    """
    mine = [r for r in rows if r["world"] == "random" and r["n"] >= min_n]
    return loglog_slope([r["n"] for r in mine], [r.get(key) for r in mine])


def run_plan_bench(
    sizes: list[int],
    *,
    seeds: int = 3,
    peers: bool = False,
    baseline_max_n: int = 100,
    dijkstra_max_n: int = 1000,
    json_out: str | None = None,
    exact: bool = False,
    exact_max_n: int = 3000,
    polygon_sides: Sequence[int] = (),
    tiny: Sequence[int] = (),
    bracket: bool = False,
    bracket_max_n: int = 30,
    growth: Sequence[int] = (),
    plot: str | None = None,
) -> int:
    """``uavplan bench plan``: A* on the paper world and random worlds against Dijkstra, the
    exhaustive graph and the peers, in one run.

    Parameters
    ----------
    sizes : list of int
        Rectangle counts of the random worlds.
    seeds : int
        Worlds per size.
    peers : bool
        Time extremitypathfinder too.
    baseline_max_n : int
        The exhaustive baseline only up to this N.
    dijkstra_max_n : int
        Dijkstra only up to this N.
    json_out : str or Path, optional
        Where to write the results as JSON (None: nowhere).
    exact : bool
        Time the exact method too.
    exact_max_n : int
        The exact method only up to this N.
    polygon_sides : list of int
        The one-polygon family's side counts.
    tiny : list of int
        The small-squares family's counts.
    bracket : bool
        Bracket the true optimum with extremitypathfinder (``pipeline.bench.peers.optimum_bracket``)
        on the random worlds up to ``bracket_max_n`` and the paper world's farthest goal, and
        check the exact method's length against it (implies ``exact``).
    bracket_max_n : int
        The bracket only up to this N.
    growth : list of int
        Random rectangle counts measured each in a fresh process (time and peak memory).
    plot : str or Path, optional
        Where to write the families' growth plot (``growth_png``; None: nowhere).

    Returns
    -------
    int
        Exit code: 0 when every length agrees, 1 otherwise, 2 when a peer is missing.
    """
    exact = exact or bracket
    if peers or bracket:
        try:
            import extremitypathfinder  # noqa: F401  (only: is it installed?)
        except ImportError:
            print(
                "--peers and --bracket need extremitypathfinder: pip install --no-deps extremitypathfinder "
                "(its numpy<2 pin is stricter than it needs; pip install '.[bench]' resolves to numpy 1.x)"
            )
            return 2
    t0 = time.perf_counter()
    warm_up()
    jobs: list[tuple[str, int, tuple[float, float] | None, float | None]]
    jobs = [("paper", 19, g, None) for g in PAPER_GOALS]
    jobs += [("random", n, None, s) for n in sizes for s in range(seeds)]
    jobs += [("paper-area", 19, None, area) for area in (1000.0, 2000.0, 5000.0, 10000.0, 20000.0)]
    measured: list[dict] = []
    for world, n, goal, extra in progress(jobs, desc="bench plan", unit="world"):
        if world == "paper":
            problem, label = paper_like_world(goal), f"paper to {int(goal[0])}"
        elif world == "random":
            problem, label = random_rectangle_world(n, seed=extra), "random"
        else:
            problem, label = paper_like_world(area=extra), f"paper {int(extra)} m"
        in_bracket = bracket and (n <= bracket_max_n if world == "random" else goal == PAPER_GOALS[-1])
        row = _measure(
            label,
            n,
            problem,
            dijkstra=n <= dijkstra_max_n,
            exhaustive=n <= baseline_max_n,
            peers=peers and n <= 300,
            exact=exact and n <= exact_max_n,
            bracket=in_bracket,
        )
        row["kind"] = world
        measured.append(row)
    rows = [r for r in measured if r["kind"] != "random"]
    for n in sizes:
        rows.append(_median_rows([r for r in measured if r["kind"] == "random" and r["n"] == n]))
    rows.sort(key=lambda r: ({"paper": 0, "random": 1, "paper-area": 2}[r["kind"]], r["n"]))
    print()
    print_table(rows, peers, exact)
    exp_astar = growth_exponent(rows)
    exp_dij = growth_exponent(rows, "dijkstra_s")
    print()
    if math.isfinite(exp_astar):
        print(f"growth, random worlds N >= 100 (time ~ N^k): A* k = {exp_astar:.2f}, Dijkstra k = {exp_dij:.2f}")
    else:
        print("growth, random worlds: needs two --sizes of 100 or more (or --growth N,...)")
    area_rows = [r for r in rows if r["kind"] == "paper-area"]
    if area_rows:
        ts = [r["astar_s"] for r in area_rows]
        print(f"area 1 km -> 20 km (same 19-obstacle layout scaled): A* time max/min = {max(ts) / min(ts):.2f}")
    bracketed = [r for r in rows if "bracket_lower_m" in r]
    if bracketed:
        from uavplan.pipeline.bench.peers import BRACKET_QUAD_SEGS

        print(
            f"optimality bracket (extremitypathfinder on rho-offsets with {BRACKET_QUAD_SEGS} segments a quarter "
            f"circle, inscribed = lower, circumscribed = upper bound):"
        )
        for r in bracketed:
            if r.get("seeds", 1) > 1:  # medians over seeds: the lengths are not one world's
                print(
                    f"  {r['world']} N = {r['n']}, {r['seeds']} seeds: exact above the lower bound by at most "
                    f"{r['exact_over_lower_pct']:.2e} %; inside every bracket: {r['exact_in_bracket']}; "
                    f"bracket {seconds(r['bracket_s'])} (median)"
                )
            else:
                print(
                    f"  {r['world']} N = {r['n']}: lower {r['bracket_lower_m']:.4f} m, exact {r['exact_length_m']:.4f} "
                    f"m (+{r['exact_over_lower_pct']:.2e} %), upper {r['bracket_upper_m']:.4f} m; inside: "
                    f"{r['exact_in_bracket']}; bracket {seconds(r['bracket_s'])}"
                )
        print(f"  target: within {BRACKET_TOLERANCE_PCT} % of the optimum")
    bad = [
        r
        for r in rows
        if r.get("dijkstra_agrees") is False
        or r.get("exhaustive_agrees") is False
        or r.get("peer_not_shorter") is False
        or r.get("exact_not_longer") is False
        or r.get("exact_in_bracket") is False
        or r.get("exact_over_lower_pct", 0.0) > BRACKET_TOLERANCE_PCT
    ]
    from uavplan.pipeline.bench.families import growth_png, run_families

    families = run_families(list(polygon_sides), list(tiny), list(growth))
    if plot and families:
        growth_png(families, plot)
    bad += [r for r in families if r.get("agree") is False]
    print(
        f"lengths: {'all agree' if not bad else f'{len(bad)} rows DIFFER'}; "
        f"bench wall time {time.perf_counter() - t0:.0f} s"
    )
    if json_out:
        write_json(
            json_out,
            {
                "rows": rows,
                "growth_exponent_astar": exp_astar,
                "growth_exponent_dijkstra": exp_dij,
                "families": families,
            },
        )
    return 1 if bad else 0
