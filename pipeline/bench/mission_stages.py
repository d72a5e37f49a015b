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
