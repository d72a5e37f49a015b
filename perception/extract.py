"""Photos -> conservative obstacle rectangles within the horizon (paper section III, step 2).

Free space is certified, not obstacles detected (docs/ARCHITECTURE.md, the safety rule): a ray from
the camera (at the flight altitude) to a pixel that shows the ground stays below that altitude
all the way, so no obstacle taller than the UAV's altitude can stand on its ground track. Each
ground pixel below the horizon row therefore certifies the segment from the UAV to where its
ray meets the ground (using the pixel's near edge: quantisation only shortens it). Low
buildings need no special case: rays pass over them.

Directions are binned finely (``fine_deg``); a bin's certified range is its farthest ground
ray. A sector of ``sector_deg`` is free out to the smallest fine-bin range in it (and in its
neighbours within the heading uncertainty), less a margin for GNSS error and for a building
corner poking between two rays. Everything else inside the horizon is blocked, and each
sector's blocked part, out to the horizon, is covered by OpenCV's minimum-area rectangle of
it: so the map's free space is free for certain, and the shadows behind what is seen are
covered too. Nothing beyond the horizon is reported. Beside the free space, the extraction
carries the evidence of walls seen (``perception.evidence``), the only proof that a way is
closed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from mapping.errors import InputError
from mapping.known_map import no_evidence
from mapping.rectangle import Rectangle
from perception.camera import Camera, ground_point
from perception.evidence import capture_evidence
from perception.segment import check_image, ground_mask
from perception.synthetic import Photo


@dataclass(frozen=True)
class ExtractionSettings:
    """How the extractor bins directions and how uncertain the pose is (degrees, metres)."""

    fine_deg: float | None = None  # None: 2.5 pixels of azimuth (finer bins alias between columns)
    sector_deg: float = 6.0
    gnss_sigma_m: float = 0.5
    heading_sigma_deg: float = 1.0
    erode_px: int = 3
    blur_px: int = 5
    corner_margin_m: float = 1.0
    pixel_sigma: float = 4.0  # grey levels of sensor noise (perception.evidence: one surface per run)

    @classmethod
    def for_noise(cls, noise) -> "ExtractionSettings":
        """The pose and pixel uncertainty of a scenario's ``NoiseSettings``; the rest as default."""
        return cls(gnss_sigma_m=noise.gnss_sigma_m, heading_sigma_deg=noise.heading_sigma_deg,
                   pixel_sigma=noise.pixel_sigma)


@dataclass(frozen=True, eq=False)
class Extraction:
    """Rectangles covering every possible obstacle position inside the horizon, and the
    certified free range per sector (m; the UAV at ``center``)."""

    center: tuple[float, float]
    horizon_m: float
    rectangles: tuple[Rectangle, ...]
    sector_ranges_m: tuple[float, ...]
    sector_deg: float
    evidence: np.ndarray = field(default_factory=no_evidence)  # (K, 3) x, y, u: walls seen

    def free_share(self) -> float:
        """Share of the horizon disk certified free (sectors out to their ranges)."""
        r = np.minimum(np.asarray(self.sector_ranges_m), self.horizon_m)
        return float(np.mean((r / self.horizon_m) ** 2))

    def to_dict(self) -> dict:
        return {"rectangles": [r.to_dict() for r in self.rectangles], "horizon_m": self.horizon_m,
                "center": list(self.center), "sector_deg": self.sector_deg,
                "sector_ranges_m": list(self.sector_ranges_m), "free_share": self.free_share(),
                "evidence": np.asarray(self.evidence).round(3).tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> "Extraction":
        return cls(tuple(data["center"]), data["horizon_m"], tuple(Rectangle.from_dict(r) for r in data["rectangles"]),
                   tuple(data["sector_ranges_m"]), data["sector_deg"],
                   np.asarray(data.get("evidence", []), dtype=float).reshape(-1, 3))


def fine_bin_deg(camera: Camera, settings: ExtractionSettings) -> float:
    """The fine direction bin (deg): as set, or 2.5 pixels of azimuth at the image centre,
    rounded so that a whole number of bins makes a sector."""
    fine = settings.fine_deg or 2.5 * math.degrees(camera.hfov) / camera.width
    return settings.sector_deg / max(1, round(settings.sector_deg / fine))


def certified_ranges(photos: list[Photo], camera: Camera, horizon: float, settings: ExtractionSettings) -> np.ndarray:
    """Per fine direction bin (from east, CCW), the farthest certified ground range (m)."""
    fine_deg = fine_bin_deg(camera, settings)
    n_fine = int(round(360.0 / fine_deg))
    best = np.zeros(n_fine)
    horizon_row = camera.horizon_row()
    for k, photo in enumerate(photos):
        rgb = check_image(photo.rgb, f"photos[{k}]", (camera.height, camera.width))
        if not all(math.isfinite(x) for x in (*photo.position, photo.yaw)):
            raise InputError(f"pose must be finite, got {photo.position}, yaw {photo.yaw}", None, f"photos[{k}]")
        mask = ground_mask(rgb, blur_px=settings.blur_px, erode_px=settings.erode_px)
        rows = np.arange(camera.height)
        mask[rows <= horizon_row + 1] = False  # above (and at) the horizon nothing is ground
        v, u = np.nonzero(mask)
        if len(v) == 0:
            continue
        rays = camera.rays(photo.yaw, u + 0.5, v + 1.0)  # the pixel's near (lower) edge
        ground = ground_point(photo.position, rays)
        rel = ground - np.asarray(photo.position[:2])
        dist = np.minimum(np.hypot(rel[:, 0], rel[:, 1]), horizon)
        az = np.mod(np.degrees(np.arctan2(rel[:, 1], rel[:, 0])), 360.0)
        b = np.minimum((az / fine_deg).astype(int), n_fine - 1)
        np.maximum.at(best, b, dist)
    return best


def sector_rectangle(center, r_near: float, r_far: float, a0: float, a1: float) -> Rectangle:
    """OpenCV's minimum-area rectangle around the annular sector [r_near, r_far] x [a0, a1] (rad)."""
    angles = np.linspace(a0, a1, 9)
    pts = np.vstack([np.column_stack([r * np.cos(angles), r * np.sin(angles)]) for r in (r_near, r_far)])
    pts = pts / np.cos((a1 - a0) / 16)  # the far arc bulges between samples: cover it
    (cx, cy), (w, h), deg = cv2.minAreaRect(pts.astype(np.float32))
    pad = 1e-3 * r_far  # float32 rounding inside OpenCV: never let it shave the cover
    return Rectangle((float(cx) + center[0], float(cy) + center[1]), float(w) + 2 * pad, float(h) + 2 * pad,
                     math.radians(float(deg)))


def extract(photos: list[Photo], camera: Camera, horizon: float,
            settings: ExtractionSettings = ExtractionSettings()) -> Extraction:
    """Conservative rectangles inside the horizon from one capture (all photos from one place)."""
    if not photos:
        raise InputError("no photos to extract from", None, "photos")
    if not (math.isfinite(horizon) and horizon > 0):
        raise InputError(f"must be finite and > 0, got {horizon!r}", None, "horizon")
    center = np.asarray(photos[0].position[:2], dtype=float)
    fine = certified_ranges(photos, camera, horizon, settings)
    fine_deg = fine_bin_deg(camera, settings)
    n_fine = len(fine)
    per_sector = int(round(settings.sector_deg / fine_deg))
    spread = int(math.ceil((settings.heading_sigma_deg * 3) / fine_deg)) + 1
    ranges, rects = [], []
    for s in range(n_fine // per_sector):
        idx = np.arange(s * per_sector - spread, (s + 1) * per_sector + spread) % n_fine
        r = float(fine[idx].min())
        # between two rays a corner can poke in; GNSS error moves everything by up to 3 sigma
        r = max(0.0, r - settings.corner_margin_m - 3 * settings.gnss_sigma_m
                - r * math.radians(4 * fine_deg + 3 * settings.heading_sigma_deg))
        ranges.append(r)
        if r < horizon:
            a0 = math.radians(s * settings.sector_deg - 3 * settings.heading_sigma_deg)
            a1 = math.radians((s + 1) * settings.sector_deg + 3 * settings.heading_sigma_deg)
            rects.append(sector_rectangle(center, r, horizon + 3 * settings.gnss_sigma_m, a0, a1))
    evidence = capture_evidence(photos, camera, settings, horizon)
    return Extraction(tuple(map(float, center)), float(horizon), tuple(rects), tuple(ranges), settings.sector_deg,
                      evidence)
