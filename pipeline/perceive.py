"""``uavplan perceive``: one capture at a pose, the extracted rectangles, and how they compare
with the ground truth (safety: missed obstacle area; tightness: covered area / true area)."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import shapely

from uavplan.mapping.known_map import horizon_disk
from uavplan.mapping.scenario import Scenario
from uavplan.perception.camera import Camera
from uavplan.perception.extract import Extraction, ExtractionSettings, extract
from uavplan.perception.judge import coverage, line_of_sight_bound, pose_uncertainty_bound
from uavplan.perception.raster import GROUND_LABEL, SKY_LABEL
from uavplan.perception.synthetic import capture

MISSED_TOLERANCE_M2 = 1e-6  # missed obstacle area that still counts as none (rounding)


def evaluate(scenario: Scenario, extraction: Extraction, photos) -> dict:
    """Against the ground truth: missed obstacle area by the rectangles and by the free region
    (both must be 0), covered / true area, the line-of-sight bound's share of the horizon disk
    and the certified free area over it (``perception.judge``), the share of that bound any
    sound extractor could keep with the scenario's 3 sigma pose uncertainty
    (``pose_bound_over_visible``) and the certified area over that (``certified_over_pose_bound``),
    buildings seen.

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario (world, start, targets, camera, noise, battery).
    extraction : Extraction
        What the capture certified.
    photos : list of Photo
        The photos of one capture (pixels, position and yaw each).

    Returns
    -------
    dict
        The evaluation (keys as ``uavplan perceive --json`` prints them).
    """
    disk = horizon_disk(extraction.center, extraction.horizon_m)
    tall = [b.to_shapely() for b in scenario.world.buildings if b.height >= scenario.altitude]
    truth = shapely.union_all(tall).intersection(disk) if tall else shapely.Polygon()
    cover = shapely.union_all([shapely.Polygon(r.corners()) for r in extraction.rectangles]).intersection(disk)
    seen = set(np.unique(np.concatenate([p.label.ravel() for p in photos])).tolist()) - {GROUND_LABEL, SKY_LABEL}
    in_disk = [
        i
        for i, b in enumerate(scenario.world.buildings)
        if b.height >= scenario.altitude and b.to_shapely().intersects(disk)
    ]
    visible = line_of_sight_bound(
        [b.to_shapely() for b in scenario.world.buildings], extraction.center, extraction.horizon_m
    )
    noise = scenario.noise  # what any sound extractor could keep with the scenario's pose uncertainty
    ceiling = pose_uncertainty_bound(
        visible, extraction.center, math.radians(3 * noise.heading_sigma_deg), 3 * noise.gnss_sigma_m
    )
    cov = coverage(extraction.certified_region, visible, disk)
    certified = cov["certified_share"] * disk.area
    return {
        "missed_obstacle_area_m2": float(truth.difference(cover).area),
        "missed_in_free_m2": float(truth.intersection(extraction.certified_region).area),
        "true_obstacle_area_m2": float(truth.area),
        "covered_area_m2": float(cover.area),
        "covered_over_true": float(cover.area / truth.area) if truth.area else None,
        "free_share": cov["certified_share"],
        **cov,  # the same share: the free region within the disk
        "pose_bound_over_visible": float(ceiling.area / visible.area) if visible.area else None,
        "certified_over_pose_bound": float(certified / ceiling.area) if ceiling.area else None,
        "free_region_vertices": int(len(shapely.get_coordinates(extraction.free))),
        "tall_buildings_in_horizon": len(in_disk),
        "tall_buildings_seen": len([i for i in in_disk if i in seen]),
    }


def perceive(scenario: Scenario, at=None, save_images: str | None = None) -> tuple[Extraction, dict, list]:
    """``uavplan perceive``: capture and extract at one pose, judged against the ground truth.

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario (world, start, targets, camera, noise, battery).
    at : tuple of float, optional
        The pose (x, y), m (default: the scenario's start).
    save_images : str, optional
        A folder to write the photos to (PNG).

    Returns
    -------
    extraction : Extraction
        What was certified.
    report : dict
        The evaluation and the timings (s).
    photos : list of Photo
        The photos.
    """
    xy = scenario.start if at is None else at
    cam = Camera.of_settings(scenario.camera)
    t0 = time.perf_counter()
    photos = capture(
        scenario.world,
        xy,
        scenario.altitude,
        cam,
        scenario.camera.photos,
        pixel_sigma=scenario.noise.pixel_sigma,
        seed=scenario.seed,
        max_range=scenario.horizon + 50,
    )
    t1 = time.perf_counter()
    extraction = extract(photos, cam, scenario.horizon, ExtractionSettings.for_noise(scenario.noise))
    t2 = time.perf_counter()
    report = evaluate(scenario, extraction, photos)
    report.update(render_s=t1 - t0, extract_s=t2 - t1)
    if save_images:
        import cv2

        folder = Path(save_images)
        folder.mkdir(parents=True, exist_ok=True)
        for k, p in enumerate(photos):
            cv2.imwrite(
                str(folder / f"photo_{k}_yaw{math.degrees(p.yaw):03.0f}.png"), cv2.cvtColor(p.rgb, cv2.COLOR_RGB2BGR)
            )
    return extraction, report, photos


def plot_perception(png, scenario: Scenario, extraction: Extraction, title: str) -> None:
    """A PNG of the town, the certified free region and the rectangles.

    Parameters
    ----------
    png : str or Path
        The file.
    scenario : Scenario
        The parsed scenario (world, start, targets, camera, noise, battery).
    extraction : Extraction
        What was certified.
    title : str
        The plot's title.
    """
    import matplotlib.pyplot as plt

    from uavplan.pipeline.exports.plots import fill_shape, save_figure

    fig, ax = plt.subplots(figsize=(8, 8), dpi=120)
    cx, cy = extraction.center
    for r in extraction.rectangles:
        c = np.vstack([r.corners(), r.corners()[:1]])
        ax.fill(c[:, 0], c[:, 1], color="red", alpha=0.08, zorder=1)
        ax.plot(c[:, 0], c[:, 1], color="red", linewidth=0.5, zorder=2)
    for b in scenario.world.buildings:
        tall = b.height >= scenario.altitude
        fill_shape(ax, b.to_shapely(), facecolor="#3d5a80" if tall else "#c9d6e3", edgecolor="none", zorder=3)
    t = np.linspace(0, 2 * np.pi, 361)
    ax.plot(
        cx + extraction.horizon_m * np.cos(t),
        cy + extraction.horizon_m * np.sin(t),
        "k--",
        linewidth=0.8,
        label="horizon",
    )
    ax.plot([], [], color="red", label="extracted rectangles")
    ax.fill([], [], color="#3d5a80", label=f"buildings >= {scenario.altitude:g} m (obstacles)")
    ax.fill([], [], color="#c9d6e3", label="lower buildings")
    ax.plot(cx, cy, "o", color="orange", zorder=5, label="UAV")
    pad = extraction.horizon_m * 1.25
    ax.set_xlim(cx - pad, cx + pad)
    ax.set_ylim(cy - pad, cy + pad)
    ax.set_aspect("equal")
    save_figure(fig, ax, png, xlabel="east (m)", ylabel="north (m)", title=title, legend_size=7)
