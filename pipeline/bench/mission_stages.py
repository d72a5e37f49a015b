"""``uavplan bench mission``: the default mission's wall time, broken down by stage.

Each stage's time is reported with its share of the whole mission measured in the same run
(absolute times on shared machines are noisy; the shares say where the time goes), and the
whole against the flight it simulates: the recorded legs' flight times (``fly``'s
``flight_time_s``) over the mission's wall time. Target: at least 50x faster than flight.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from uavplan.mapping.scenario import parse_scenario
from uavplan.pipeline.bundled_worlds import default_scenario
from uavplan.pipeline.files import write_json
from uavplan.pipeline.log.mcap_log import read_log
from uavplan.pipeline.log.topics import stage_topic
from uavplan.pipeline.mission_run import run_recorded, stage_seconds
from uavplan.planning.interest_points.planner import warm_up

SPEEDUP_TARGET = 50


def run_mission_bench(json_out: str | None = None, runs: int = 3) -> int:
    """``uavplan bench mission``: the default mission's simulated flight time over its wall time.

    Parameters
    ----------
    json_out : str or Path, optional
        Where to write the results as JSON (None: nowhere).
    runs : int
        Missions flown (the median is reported).

    Returns
    -------
    int
        Exit code: 0 when the speed-up meets ``SPEEDUP_TARGET``, else 1.
    """
    raw = default_scenario()
    scenario = parse_scenario(raw)
    warm_up()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(runs):
            summary, timings = run_recorded(scenario, raw, Path(tmp) / f"m{k}.mcap", progress=None)
            results.append(stage_seconds(timings))
            log_mb = (Path(tmp) / f"m{k}.mcap").stat().st_size / 1e6
            flight_s = sum(
                m[2]["data"]["flight_time_s"]
                for m in read_log(Path(tmp) / f"m{k}.mcap").on(stage_topic("fly", "output"))
                if m[2].get("data")
            )
    total = sorted(r["total"] for r in results)[len(results) // 2]
    median = {k: sorted(r[k] for r in results)[len(results) // 2] for k in results[0]}
    print(
        f"default mission: {summary.outcome} in {summary.iterations} iterations; median of {runs} runs: "
        f"{total:.2f} s wall, log {log_mb:.1f} MB"
    )
    for name, t in sorted(median.items(), key=lambda kv: -kv[1]):
        if name != "total":
            print(f"  {name:<16} {t:7.3f} s  {100 * t / total:5.1f} %")
    recorded = total - sum(v for k, v in median.items() if k != "total")
    print(f"  {'recording etc.':<16} {recorded:7.3f} s  {100 * recorded / total:5.1f} %")
    speedup = flight_s / total
    print(
        f"simulated flight {flight_s:.0f} s ({summary.distance_m:.0f} m): the mission runs {speedup:.0f}x faster "
        f"than it flies; target >= {SPEEDUP_TARGET}x: {'met' if speedup >= SPEEDUP_TARGET else 'missed'}"
    )
    if json_out:
        write_json(
            json_out,
            {
                "runs": results,
                "median": median,
                "outcome": summary.outcome,
                "flight_time_s": flight_s,
                "faster_than_flight": speedup,
            },
        )
    return 0 if speedup >= SPEEDUP_TARGET else 1


def buildings_in_view(scenario, positions) -> float:
    """The mean number of buildings within the camera's range (the horizon and 50 m: what a
    capture renders, ``Mission.look``) over the capture positions (m).

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario.
    positions : sequence of (x, y)
        Where the captures were taken (m).

    Returns
    -------
    float
        The mean count.
    """
    counts = [len(scenario.world.around(p, scenario.horizon + 50).buildings) for p in positions]
    return sum(counts) / max(len(counts), 1)


def run_mission_growth(per_block: list[int], seeds: int = 2, json_out=None, plot=None) -> int:
    """``uavplan bench mission --growth``: mission wall time against the buildings in view.

    Towns of ``town_scenario`` with each of ``per_block`` buildings a block (seeds 0 ..
    ``seeds - 1``), each mission flown and recorded as ``uavplan mission`` does; per mission the
    mean number of buildings in the camera's range at its captures, and its wall time per
    iteration (one capture, decision and leg); then the exponent k of time ~ buildings^k.

    Parameters
    ----------
    per_block : list of int
        Buildings a block, one town density each.
    seeds : int
        Towns per density.
    json_out : str or Path, optional
        Where to write the rows as JSON.
    plot : str or Path, optional
        A log-log PNG of the time per iteration against the buildings in view.

    Returns
    -------
    int
        Exit code 0.
    """
    import time

    from uavplan.mapping.scenes.synthetic_worlds import town_scenario
    from uavplan.pipeline.bench.tables import growth_exponent

    warm_up()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        first = town_scenario(0, buildings_per_block=(per_block[0], per_block[0] + 1))
        run_recorded(parse_scenario(first), first, Path(tmp) / "warm.mcap", progress=None)  # not timed: first calls
        for n in per_block:
            for seed in range(seeds):
                raw = town_scenario(seed, buildings_per_block=(n, n + 1))
                scenario = parse_scenario(raw)
                t0 = time.perf_counter()
                summary, _ = run_recorded(scenario, raw, Path(tmp) / f"m{n}_{seed}.mcap", progress=None)
                wall = time.perf_counter() - t0
                captures = [scenario.start, *(track[-1] for track in summary.flown_tracks)][: summary.iterations]
                rows.append(
                    {
                        "per_block": n,
                        "seed": seed,
                        "buildings": len(scenario.world.buildings),
                        "in_view": buildings_in_view(scenario, captures),
                        "iterations": summary.iterations,
                        "outcome": summary.outcome.value,
                        "wall_s": wall,
                        "per_iteration_s": wall / max(summary.iterations, 1),
                    }
                )
                r = rows[-1]
                print(
                    f"  {n} a block, seed {seed}: {r['buildings']} buildings, {r['in_view']:.0f} in view, "
                    f"{r['iterations']} iterations ({r['outcome']}), {wall:.2f} s, {r['per_iteration_s']:.3f} s each"
                )
    k = growth_exponent([r["in_view"] for r in rows], [r["per_iteration_s"] for r in rows])
    print(f"growth: time per iteration ~ (buildings in view)^k, k = {k:.2f}")
    if json_out:
        write_json(json_out, {"rows": rows, "growth_exponent": k})
    if plot:
        _growth_png(rows, k, plot)
    return 0


def _growth_png(rows: list[dict], k: float, png) -> None:
    """Time per iteration against buildings in view, log-log (``--growth --plot``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import ScalarFormatter

    fig, ax = plt.subplots(figsize=(6, 4.5), dpi=110)
    ax.loglog([r["in_view"] for r in rows], [r["per_iteration_s"] for r in rows], "o", label=f"k = {k:.2f}")
    ax.set(
        xlabel="buildings in the camera's range (mean over the captures)",
        ylabel="mission wall time per iteration (s)",
        title="uavplan bench mission --growth",
    )
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(ScalarFormatter())
        axis.set_minor_formatter(ScalarFormatter())
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)
