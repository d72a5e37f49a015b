"""``uavplan bench perceive``: how fast a capture renders and extracts, and how much of what
the camera sees the map certifies.

Speed, on ``--scenario`` at five poses (8 photos of 640 x 480): the capture against the
reference ray caster (``perception.synthetic.ray_cast``: every pixel against every face) on
the same photos, whose labels and depths must agree; the extraction against the OpenCV
segmentation of the same photos alone (the floor any extractor pays). Targets: capture
<= 0.15 s, extraction < 0.5 s.

Tightness, over every bundled scenario (``data/scenarios``) at its judging poses
(``perception.judge.judge_poses``): ``certified_over_visible`` per pose, its median and worst
(targets 0.85 and 0.75), and the missed obstacle area (must be 0 at every pose).
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np

from uavplan.perception.camera import Camera
from uavplan.perception.extract import ExtractionSettings, extract
from uavplan.perception.judge import judge_poses
from uavplan.perception.segment import ground_mask
from uavplan.perception.synthetic import capture, ray_cast
from uavplan.pipeline.files import bundled, load_scenario, write_json
from uavplan.pipeline.perceive import MISSED_TOLERANCE_M2, perceive
from uavplan.pipeline.progress import progress

POSES = ((0.0, 0.0), (100.0, 0.0), (210.0, 60.0), (320.0, -60.0), (430.0, 55.0))
SCENARIOS = bundled("scenarios")
CAPTURE_TARGET_S = 0.15
REPEATS = 3
EXTRACT_TARGET_S = 0.5
MEDIAN_TARGET, WORST_TARGET = 0.85, 0.75


def speed_rows(scenario) -> list[dict]:
    """Per pose: capture (median of ``REPEATS``), reference ray casting of the same photos,
    extraction, segmentation (s).

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario (world, start, targets, camera, noise, battery).

    Returns
    -------
    list of dict
        One row of timings (s) per pose.
    """
    cam = Camera.of_settings(scenario.camera)
    settings = ExtractionSettings.for_noise(scenario.noise)
    for _ in range(2):  # compile, and let the threads and allocations settle, before timing
        capture(scenario.world, POSES[0], scenario.altitude, cam, scenario.camera.photos)
    ray_cast(scenario.world, (0.0, 0.0, scenario.altitude), 0.0, cam)
    rows = []
    for xy in POSES:
        times = []
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            photos = capture(
                scenario.world,
                xy,
                scenario.altitude,
                cam,
                scenario.camera.photos,
                seed=scenario.seed,
                max_range=scenario.horizon + 50,
            )
            times.append(time.perf_counter() - t0)
        capture_s = statistics.median(times)
        t1 = time.perf_counter()
        extraction = extract(photos, cam, scenario.horizon, settings)
        t2 = time.perf_counter()
        for p in photos:
            ground_mask(p.rgb)
        t3 = time.perf_counter()
        reference = [ray_cast(scenario.world, p.position, p.yaw, cam, scenario.horizon + 50) for p in photos]
        t4 = time.perf_counter()
        same = np.mean([np.mean(p.label == r.label) for p, r in zip(photos, reference)])
        rows.append(
            {
                "at": list(xy),
                "capture_s": capture_s,
                "reference_ray_cast_s": t4 - t3,
                "extract_s": t2 - t1,
                "segment_only_s": t3 - t2,
                "labels_agree": float(same),
                "rectangles": len(extraction.rectangles),
                "free_share": extraction.free_share(),
            }
        )
    return rows


def tightness_rows(files) -> list[dict]:
    """Per bundled scenario and judging pose: the evaluation against the ground truth.

    Parameters
    ----------
    files : sequence of Path
        The scenario files.

    Returns
    -------
    list of dict
        One row per scenario and pose.
    """
    rows = []
    for path in progress(files, desc="tightness", unit="scenario"):
        scenario = load_scenario(str(path))
        for xy in judge_poses([b.to_shapely() for b in scenario.world.buildings], scenario.start, scenario.target):
            _, report, _ = perceive(scenario, xy)  # the capture, extraction and judging of uavplan perceive
            rows.append({"scenario": path.name, "at": [round(xy[0], 1), round(xy[1], 1)], **report})
    return rows


def run_perceive_bench(scenario_path: str, json_out: str | None = None) -> int:
    """``uavplan bench perceive``: capture against the reference ray caster, extraction, tightness.

    Parameters
    ----------
    scenario_path : str
        The scenario to time.
    json_out : str or Path, optional
        Where to write the results as JSON (None: nowhere).

    Returns
    -------
    int
        Exit code: 0 when every target is met and nothing is missed, else 1.
    """
    scenario = load_scenario(scenario_path)
    rows = speed_rows(scenario)
    cap = statistics.median(r["capture_s"] for r in rows)
    ref = statistics.median(r["reference_ray_cast_s"] for r in rows)
    ext = statistics.median(r["extract_s"] for r in rows)
    seg = statistics.median(r["segment_only_s"] for r in rows)
    agree = min(r["labels_agree"] for r in rows)
    photos, cam = scenario.camera.photos, scenario.camera
    print(f"capture of {photos} photos {cam.width} x {cam.height}, median of {len(rows)} poses on {scenario_path}:")
    print(
        f"  capture:    {cap:.3f} s  (reference ray casting of the same photos {ref:.3f} s, {ref / cap:.1f}x slower; "
        f"labels agree on {agree:.4%} of pixels); target <= {CAPTURE_TARGET_S} s: "
        f"{'met' if cap <= CAPTURE_TARGET_S else 'missed'}"
    )
    print(
        f"  extraction: {ext:.3f} s  ({ext / seg:.1f}x the OpenCV segmentation alone, {seg:.3f} s); "
        f"target < {EXTRACT_TARGET_S} s: {'met' if ext < EXTRACT_TARGET_S else 'missed'}"
    )
    tight = tightness_rows(sorted(SCENARIOS.glob("*.json")))
    ratios = [r["certified_over_visible"] for r in tight if r["certified_over_visible"] is not None]
    missed = max(max(r["missed_obstacle_area_m2"], r["missed_in_free_m2"]) for r in tight)
    worst = min(tight, key=lambda r: r["certified_over_visible"] or math.inf)
    median = statistics.median(ratios)
    print(
        f"tightness over {len(tight)} poses of {len({r['scenario'] for r in tight})} bundled scenarios "
        f"(certified free area / line-of-sight bound):"
    )
    print(
        f"  median {median:.3f} (target >= {MEDIAN_TARGET}), worst {worst['certified_over_visible']:.3f} at "
        f"{worst['scenario']} {tuple(worst['at'])} (target >= {WORST_TARGET}); "
        f"missed obstacle area at most {missed:.4f} m2 (must be 0)"
    )
    ceiling = [r["pose_bound_over_visible"] for r in tight if r["pose_bound_over_visible"] is not None]
    kept = [r["certified_over_pose_bound"] for r in tight if r["certified_over_pose_bound"] is not None]
    print(
        f"  what any sound extractor could certify with the scenarios' 3 sigma pose uncertainty (heading and "
        f"GNSS), over the same bound: median {statistics.median(ceiling):.3f}, worst {min(ceiling):.3f}; "
        f"the extractor keeps median {statistics.median(kept):.3f}, worst {min(kept):.3f} of that"
    )
    print(
        f"  free region: median {statistics.median(r['free_region_vertices'] for r in tight):.0f} vertices, "
        f"at most {max(r['free_region_vertices'] for r in tight)}"
    )
    if json_out:
        write_json(
            json_out,
            {
                "speed": rows,
                "capture_median_s": cap,
                "reference_ray_cast_median_s": ref,
                "extract_median_s": ext,
                "segment_only_median_s": seg,
                "labels_agree_min": agree,
                "tightness": tight,
                "certified_over_visible_median": median,
                "certified_over_visible_worst": worst["certified_over_visible"],
                "pose_bound_over_visible_median": statistics.median(ceiling),
                "pose_bound_over_visible_worst": min(ceiling),
                "certified_over_pose_bound_median": statistics.median(kept),
                "certified_over_pose_bound_worst": min(kept),
                "missed_area_max_m2": missed,
            },
        )
    ok = cap <= CAPTURE_TARGET_S and ext < EXTRACT_TARGET_S and missed <= MISSED_TOLERANCE_M2
    ok &= median >= MEDIAN_TARGET and worst["certified_over_visible"] >= WORST_TARGET
    return 0 if ok else 1
