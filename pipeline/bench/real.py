"""``uavplan bench real``: plan time on real building footprints and on a synthetic city.

Rows: the Helsinki OSM footprints (``data/maps``) as polygons for both start/goal pairs of its
README, as minimum rotated rectangles (where the answer is "no path": the time to prove it),
and a synthetic city of 2000 rectangles. Each row times A* and Dijkstra, and checks their
length against A* without the visibility bound (the search over the full edge set, every
candidate tested exactly) measured in the same run.
"""

from __future__ import annotations

import json
import statistics
import time

from uavplan.mapping.geodesy import LocalFrame
from uavplan.mapping.geojson import footprints_from_geojson
from uavplan.mapping.scenes.synthetic_worlds import synthetic_city
from uavplan.mapping.world_file import PlanningProblem
from uavplan.pipeline.bench.tables import print_table
from uavplan.pipeline.files import bundled, write_json
from uavplan.pipeline.progress import progress
from uavplan.planning.errors import NoPathError
from uavplan.planning.interest_points.planner import plan, warm_up

DATA = bundled("maps")
REPEATS = 3


def _time(problem, algorithm: str, prune: bool = True):
    """(median seconds, length m or None when there is no path, stats of one run)."""
    times, length, stats = [], None, None
    for _ in range(REPEATS if prune else 1):
        t0 = time.perf_counter()
        try:
            r = plan(problem, algorithm, prune=prune)
            length, stats = r.length_m, r.stats
        except NoPathError:
            length = None
        times.append(time.perf_counter() - t0)
    return statistics.median(times), length, stats


def helsinki_problems():
    """The bundled Helsinki footprints as planning problems (polygons and rectangles, each start-goal pair).

    Returns
    -------
    iterator of tuple
        (name, problem, buildings, import seconds).
    """
    data = json.loads((DATA / "helsinki_centre_buildings.geojson").read_text())
    pairs = json.loads((DATA / "helsinki_centre_stats.json").read_text())["start_goal_pairs"]
    for model in ("polygons", "rectangles"):
        for name, facts in sorted(pairs.items()):
            pad = 20.0 if name == "NW_to_SE" else 0.0  # that start is 3.3 m inside the footprints' box
            frame = LocalFrame(*facts["start_lonlat"])
            t0 = time.perf_counter()
            fm = footprints_from_geojson(data, frame, model=model, pad=pad)
            import_s = time.perf_counter() - t0
            yield (
                f"helsinki {model} {name}",
                PlanningProblem(fm.obstacle_map, (0.0, 0.0), frame.xy(facts["goal_lonlat"]), 10.0),
                fm.buildings,
                import_s,
            )


def run_real_bench(json_out: str | None = None) -> int:
    """``uavplan bench real``: A* and Dijkstra on real footprints and a synthetic city.

    Parameters
    ----------
    json_out : str or Path, optional
        Where to write the results as JSON (None: nowhere).

    Returns
    -------
    int
        Exit code: 0 when A* and Dijkstra agree everywhere, else 1.
    """
    warm_up()
    jobs = list(helsinki_problems()) + [("synthetic city 2000", synthetic_city(2000), 2000, 0.0)]
    rows = []
    for name, problem, buildings, import_s in progress(jobs, desc="bench real", unit="map"):
        a_s, a_len, a_stats = _time(problem, "astar")
        d_s, d_len, _ = _time(problem, "dijkstra")
        f_s, f_len, _ = _time(problem, "astar", prune=False)
        rows.append(
            {
                "map": name,
                "buildings": buildings,
                "sides": len(problem.obstacle_map.segments()),
                "vertices": a_stats.vertices if a_stats else None,
                "import_s": import_s,
                "astar_s": a_s,
                "dijkstra_s": d_s,
                "full_edges_s": f_s,
                "length_m": a_len,
                "agree": a_len == d_len == f_len
                or (None not in (a_len, d_len, f_len) and max(abs(a_len - d_len), abs(a_len - f_len)) <= 1e-9 * a_len),
            }
        )
    head = ["map", "buildings", "sides", "import", "A*", "Dijkstra", "A* unpruned", "unpruned/A*", "length", "lengths"]
    table = [head] + [
        [
            r["map"],
            str(r["buildings"]),
            str(r["sides"]),
            f"{r['import_s'] * 1e3:.0f} ms",
            f"{r['astar_s']:.3f} s",
            f"{r['dijkstra_s']:.3f} s",
            f"{r['full_edges_s']:.3f} s",
            f"{r['full_edges_s'] / r['astar_s']:.1f}x",
            "no path" if r["length_m"] is None else f"{r['length_m']:.1f} m",
            "equal" if r["agree"] else "DIFFER",
        ]
        for r in rows
    ]
    print()
    print_table(table)
    print("\nmap data: (c) OpenStreetMap contributors, ODbL 1.0")
    if json_out:
        write_json(json_out, {"rows": rows})
    return 0 if all(r["agree"] for r in rows) else 1
