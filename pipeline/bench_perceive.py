"""``uavplan bench perceive``: rendering and extraction of an 8-photo 640 x 480 capture.

Baselines measured in the same run: for rendering, plain vectorised numpy ray casting of the
same walls and ground, per ray (its depth map must agree with ours); for extraction, the OpenCV segmentation of the same
photos alone (the floor any extractor pays). Target: extraction under 0.5 s.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from pipeline.files import load_scenario, write_json
from perception.camera import Camera
from perception.extract import ExtractionSettings
from perception.extract import extract
from perception.segment import ground_mask
from perception.synthetic import capture

POSES = ((0.0, 0.0), (100.0, 0.0), (210.0, 60.0), (320.0, -60.0), (430.0, 55.0))


def numpy_depth(scenario, xy, cam, yaw: float = 0.0, rows_per_chunk: int = 40) -> np.ndarray:
    """The baseline: plain vectorised numpy ray casting of the same walls and ground (no roofs)."""
    from perception.synthetic import pack_buildings

    pos = np.array([xy[0], xy[1], scenario.altitude])
    walls, owner, heights, *_ = pack_buildings(scenario.world, pos[:2], scenario.horizon + 50)
    dirs = cam.rays(yaw)
    out = np.empty(dirs.shape[:2])
    a, e = walls[:, :2], walls[:, 2:] - walls[:, :2]
    for r0 in range(0, cam.height, rows_per_chunk):
        d = dirs[r0:r0 + rows_per_chunk].reshape(-1, 1, 3)
        with np.errstate(divide="ignore", invalid="ignore"):
            ground = np.where(d[:, 0, 2] < 0, -pos[2] / d[:, 0, 2], np.inf)
            den = d[..., 0] * e[:, 1] - d[..., 1] * e[:, 0]
            t = ((a[:, 0] - pos[0]) * e[:, 1] - (a[:, 1] - pos[1]) * e[:, 0]) / den
            s = ((a[:, 0] - pos[0]) * d[..., 1] - (a[:, 1] - pos[1]) * d[..., 0]) / den
            z = pos[2] + t * d[..., 2]
            ok = (t > 1e-9) & (s >= 0) & (s <= 1) & (z >= 0) & (z <= heights[owner])
            t = np.where(ok, t, np.inf).min(axis=1)
        out[r0:r0 + rows_per_chunk] = np.minimum(t, ground).reshape(-1, cam.width)
    return out


def run_perceive_bench(scenario_path: str, json_out: str | None = None) -> int:
    scenario = load_scenario(scenario_path)
    cam = Camera.of_settings(scenario.camera)
    settings = ExtractionSettings.for_noise(scenario.noise)
    capture(scenario.world, POSES[0], scenario.altitude, cam, 2)  # compile before timing
    rows = []
    for xy in POSES:
        t0 = time.perf_counter()
        photos = capture(scenario.world, xy, scenario.altitude, cam, scenario.camera.photos, seed=scenario.seed)
        t1 = time.perf_counter()
        extraction = extract(photos, cam, scenario.horizon, settings)
        t2 = time.perf_counter()
        for p in photos:
            ground_mask(p.rgb)
        t3 = time.perf_counter()
        rows.append({"at": list(xy), "render_s": t1 - t0, "extract_s": t2 - t1, "segment_only_s": t3 - t2,
                     "rectangles": len(extraction.rectangles), "free_share": extraction.free_share()})
    rays = cam.width * cam.height * scenario.camera.photos
    render = statistics.median(r["render_s"] for r in rows)
    ext = statistics.median(r["extract_s"] for r in rows)
    seg = statistics.median(r["segment_only_s"] for r in rows)
    t0 = time.perf_counter()
    base = numpy_depth(scenario, POSES[0], cam)
    numpy_per_ray = (time.perf_counter() - t0) / (cam.width * cam.height)
    ours = capture(scenario.world, POSES[0], scenario.altitude, cam, 1, pixel_sigma=0.0)[0]
    walls_or_ground = ours.label == -1
    walls_or_ground |= np.isin(ours.label, [i for i, b in enumerate(scenario.world.buildings) if b.height >= scenario.altitude])
    agree = bool(np.allclose(base[walls_or_ground], ours.depth[walls_or_ground], rtol=1e-9))
    print(f"capture of {scenario.camera.photos} photos {cam.width} x {cam.height} ({rays} rays), median of {len(rows)} poses:")
    print(f"  render:     {render:.3f} s  ({render / rays * 1e9:.0f} ns per ray; plain numpy ray casting "
          f"{numpy_per_ray * 1e9:.0f} ns per ray, {numpy_per_ray * rays / render:.1f}x slower; depth maps agree: {agree})")
    print(f"  extraction: {ext:.3f} s  ({ext / seg:.1f}x the OpenCV segmentation alone, {seg:.3f} s); "
          f"target < 0.5 s: {'met' if ext < 0.5 else 'missed'}")
    if json_out:
        write_json(json_out, {"rows": rows, "render_median_s": render, "extract_median_s": ext,
                              "segment_only_median_s": seg, "numpy_ns_per_ray": numpy_per_ray * 1e9,
                              "depth_agrees_with_numpy": agree})
    return 0 if ext < 0.5 and agree else 1
