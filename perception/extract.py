"""Photos -> the certified free region and conservative obstacle rectangles within the horizon
(paper section III, step 2).

Free space is certified, not obstacles detected (docs/ARCHITECTURE.md, the safety rule): a ray from
the camera (at the flight altitude) to a pixel that shows the ground stays below that altitude
all the way, so no obstacle taller than the UAV's altitude can stand on its ground track, the
*spoke* from the UAV to where the ray meets the ground. Low buildings need no special case:
rays pass over them. The extraction is the union of the spokes, made a region in four steps,
each only ever shrinking it:

1. *Between rays.* Directions are binned finely (``fine_deg``, 1.5 pixels of azimuth); a bin's
   range is its longest spoke. Between two neighbouring spokes a building corner can poke in
   without touching either: by at most the gap between them over 2 tan(theta / 2) for a corner
   of interior angle theta. The bin keeps the shortest of its and its two neighbours' ranges,
   less that depth for corners of ``MIN_CORNER_DEG`` (60 degrees) or wider at a two-bin gap.
2. *Heading.* The whole view may be turned by up to 3 sigma of the heading error: a direction
   keeps the shortest range within that angle of it (a circular sliding minimum).
3. *Bounded size.* Neighbouring bins are merged, each merge the one losing least area, until
   at most ``max_sectors`` sectors remain, each free out to its bins' shortest range (the
   chord under its arc): the region the planner sees stays a polygon of bounded size.
4. *Position.* The view may be shifted by up to 3 sigma of GNSS error: the star polygon is
   eroded by that radius (shapely's inward buffer with mitred joins: the offset edges of a
   notch meet beyond the round arc an exact erosion would draw, so it errs inwards, and it
   adds no arc vertices).

Everything else inside the horizon is blocked. For the paper's rectangle map, each fixed sector
of ``sector_deg`` is covered by OpenCV's minimum-area rectangle of the annular sector beyond
its certified range, grown by the GNSS radius: so the rectangles cover everything the region
does not certify, the shadows behind what is seen included. Nothing beyond the horizon is
reported. Beside the free space, the extraction carries the evidence of walls seen
(``perception.evidence``), the only proof that a way is closed.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import cv2
import numpy as np
import shapely
from numba import njit

from mapping.codec import Codec
from mapping.errors import InputError
from mapping.known_map import evidence_field, free_region, horizon_disk
from mapping.rectangle import Rectangle
from perception.camera import Camera, ground_point
from perception.evidence import capture_evidence
from perception.segment import check_image, ground_mask
from perception.synthetic import Photo

MIN_CORNER_DEG = 60.0  # the sharpest obstacle corner assumed (rectangles have 90)


@dataclass(frozen=True)
class ExtractionSettings:
    """How the extractor bins directions and how uncertain the pose is (degrees, metres)."""

    fine_deg: float | None = None  # None: 1.5 pixels of azimuth at the image centre
    sector_deg: float = 6.0  # the rectangles' sectors
    gnss_sigma_m: float = 0.5
    heading_sigma_deg: float = 1.0
    erode_px: int = 1  # columns each side (perception.segment)
    blur_px: int = 0
    corner_margin_m: float = 1.0  # perception.evidence: a corner poking between its two rays
    pixel_sigma: float = 4.0  # grey levels of sensor noise (perception.evidence: one surface per run)
    max_sectors: int = 160  # the free region's sectors at most (step 3)

    @classmethod
    def for_noise(cls, noise) -> "ExtractionSettings":
        """The pose and pixel uncertainty of a scenario's ``NoiseSettings``; the rest as default.

        Parameters
        ----------
        noise : NoiseSettings
            The scenario's noise block (GNSS, heading, pixel sigma).

        Returns
        -------
        ExtractionSettings
            The settings.
        """
        return cls(gnss_sigma_m=noise.gnss_sigma_m, heading_sigma_deg=noise.heading_sigma_deg,
                   pixel_sigma=noise.pixel_sigma)


@dataclass(frozen=True, eq=False)
class Extraction(Codec):
    """What one capture certifies round ``center`` (m): the free region (a polygon inside the
    horizon disk), per fixed sector of ``sector_deg`` its certified range and the rectangles
    covering the rest (the paper's map), and the evidence of walls seen."""

    center: tuple[float, float]
    horizon_m: float
    rectangles: tuple[Rectangle, ...]
    sector_ranges_m: tuple[float, ...]
    sector_deg: float
    evidence: np.ndarray = evidence_field()  # (K, 3) x, y, u: walls seen
    free: shapely.Geometry | None = None  # None: the star of the sector ranges (logs before it)

    def __post_init__(self):
        if self.free is None:
            star = free_region(self.center, np.minimum(self.sector_ranges_m, self.horizon_m), self.sector_deg)
            object.__setattr__(self, "free", star)

    def free_share(self) -> float:
        """Share of the horizon disk certified free.

        Returns
        -------
        float
            The share, 0-1.
        """
        disk = horizon_disk(self.center, self.horizon_m)
        return float(self.free.intersection(disk).area / disk.area)

    def free_of_rectangles(self) -> shapely.Geometry:
        """What the paper's map certifies free: the horizon disk (an inscribed polygon) less
        the rectangles. Every rectangle covers what its sector does not certify, so this lies
        inside ``free``; it gives away the corners of the rectangles' bounding boxes.

        Returns
        -------
        shapely.Geometry
            The region (m).
        """
        disk = horizon_disk(self.center, self.horizon_m)
        boxes = [shapely.Polygon(r.corners()) for r in self.rectangles]
        return disk.difference(shapely.union_all(boxes)) if boxes else disk

    def json_extras(self) -> dict:
        """Derived values its JSON carries for a reader: ``free_share``.

        Returns
        -------
        dict
            ``{"free_share": ...}``.
        """
        return {"free_share": self.free_share()}


def fine_bin_deg(camera: Camera, settings: ExtractionSettings) -> float:
    """The fine direction bin (deg): as set, or 1.5 pixels of azimuth at the image centre (the
    widest pixel: every bin holds a column), rounded to a whole number of bins in 360 degrees.

    Parameters
    ----------
    camera : Camera
        The camera's intrinsics and mounting.
    settings : ExtractionSettings
        The extractor's margins and limits.

    Returns
    -------
    float
        The bin's width (deg).
    """
    fine = settings.fine_deg or 1.5 * math.degrees(math.atan(1.0 / camera.focal))
    return 360.0 / math.ceil(360.0 / fine)


def certified_ranges(photos: list[Photo], camera: Camera, horizon: float, settings: ExtractionSettings) -> np.ndarray:
    """Per fine direction bin (from east, CCW), the longest certified spoke (m, at most the horizon).

    A spoke follows its pixel's centre ray (the one the pixel's colour certifies) and ends
    where the pixel's near (lower) edge meets the ground: quantisation only shortens it.

    Parameters
    ----------
    photos : list of Photo
        The photos of one capture (pixels, position and yaw each).
    camera : Camera
        The camera's intrinsics and mounting.
    horizon : float
        The distance (m) within which perception certifies anything.
    settings : ExtractionSettings
        The extractor's margins and limits.

    Returns
    -------
    ndarray, shape (N,)
        The range per bin (m; 0 where no photo certifies anything).
    """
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
        # only the topmost ground pixel of a column matters: its spoke is the column's longest
        has = mask.any(axis=0)
        u = np.flatnonzero(has)
        if len(u) == 0:
            continue
        v = np.argmax(mask[:, u], axis=0)
        origin = np.asarray(photo.position[:2])
        centre = ground_point(photo.position, camera.rays(photo.yaw, u + 0.5, v + 0.5)) - origin
        edge = ground_point(photo.position, camera.rays(photo.yaw, u + 0.5, v + 1.0)) - origin
        dist = np.minimum(np.hypot(edge[:, 0], edge[:, 1]), horizon)
        az = np.mod(np.degrees(np.arctan2(centre[:, 1], centre[:, 0])), 360.0)
        b = np.minimum((az / fine_deg).astype(int), n_fine - 1)
        np.maximum.at(best, b, dist)
    return best


def between_rays(ranges: np.ndarray, fine_deg: float) -> np.ndarray:
    """Step 1: per bin, the shortest of its and its neighbours' ranges, less the depth a corner
    of ``MIN_CORNER_DEG`` can poke between two spokes up to two bins apart (m).

    Parameters
    ----------
    ranges : ndarray, shape (N,)
        Range per fine bin (m).
    fine_deg : float
        The bins' width (deg).

    Returns
    -------
    ndarray, shape (N,)
        The ranges (m).
    """
    r = np.minimum(ranges, np.minimum(np.roll(ranges, 1), np.roll(ranges, -1)))
    gap = r * 2 * math.radians(fine_deg)
    return np.maximum(0.0, r - gap / (2 * math.tan(math.radians(MIN_CORNER_DEG) / 2)))


def heading_window(ranges: np.ndarray, half_bins: int) -> np.ndarray:
    """Step 2: the circular sliding minimum over ``half_bins`` bins each side.

    Parameters
    ----------
    ranges : ndarray, shape (N,)
        Range per fine bin (m).
    half_bins : int
        The heading uncertainty in bins.

    Returns
    -------
    ndarray, shape (N,)
        The ranges (m).
    """
    out = ranges.copy()
    for k in range(1, half_bins + 1):
        out = np.minimum(out, np.minimum(np.roll(ranges, k), np.roll(ranges, -k)))
    return out


MAX_SECTOR_DEG = 30.0  # a merged sector's widest: its chord stays within 3.5 % of its arc


def merge_sectors(ranges: np.ndarray, max_sectors: int, bin_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Step 3: merge neighbouring bins (circularly) into at most ``max_sectors`` sectors of at
    most ``MAX_SECTOR_DEG``, each free out to its bins' shortest range, each merge the one that
    loses least of the polygon's area (a sector is the triangle under its chord).

    Returns the first bin of every sector (ascending) and the sectors' ranges (m).

    Parameters
    ----------
    ranges : ndarray, shape (N,)
        Range per fine bin (m).
    max_sectors : int
        The most sectors kept.
    bin_deg : float
        The bins' width (deg).

    Returns
    -------
    starts_deg : ndarray
        Each sector's first direction (deg from east).
    sector_ranges : ndarray
        Each sector's range (m).
    """
    alive, low = _merge(np.asarray(ranges, dtype=float), max(1, int(max_sectors)), math.radians(bin_deg),
                        max(1, int(MAX_SECTOR_DEG // bin_deg)))
    firsts = np.flatnonzero(alive)
    return firsts, low[firsts]


@njit(cache=True)
def _merge_loss(a, nxt, count, low, width, widest):
    b = nxt[a]
    if count[a] + count[b] > widest:
        return np.inf
    m = min(low[a], low[b])
    return 0.5 * (low[a] ** 2 * math.sin(count[a] * width) + low[b] ** 2 * math.sin(count[b] * width)
                  - m * m * math.sin((count[a] + count[b]) * width))


@njit(cache=True)
def _merge(ranges, max_sectors, width, widest):
    """Greedy merging with a heap of (loss, sector, stamp); stale entries are skipped."""
    n = len(ranges)
    count = np.ones(n, np.int64)
    low = ranges.copy()
    nxt = (np.arange(n) + 1) % n
    prv = (np.arange(n) - 1) % n
    alive = np.ones(n, np.bool_)
    stamp = np.zeros(n, np.int64)
    heap = [(_merge_loss(a, nxt, count, low, width, widest), a, 0) for a in range(n)]
    heapq.heapify(heap)
    sectors = n
    while sectors > max_sectors and len(heap) > 0:
        cost, a, st = heapq.heappop(heap)
        if cost == np.inf:
            break
        if not alive[a] or st != stamp[a] or not alive[nxt[a]]:
            continue
        b = nxt[a]
        low[a] = min(low[a], low[b])
        count[a] += count[b]
        alive[b] = False
        nxt[a] = nxt[b]
        prv[nxt[a]] = a
        sectors -= 1
        for s in (a, prv[a]):
            stamp[s] += 1
            heapq.heappush(heap, (_merge_loss(s, nxt, count, low, width, widest), s, stamp[s]))
    return alive, low


def sector_rectangle(center, r_near: float, r_far: float, a0: float, a1: float, grow: float = 0.0) -> Rectangle:
    """OpenCV's minimum-area rectangle around the annular sector [r_near, r_far] x [a0, a1] (rad),
    grown by ``grow`` (m) on every side.

    Parameters
    ----------
    center : tuple of float
        The view's centre (x, y), m.
    r_near, r_far : float
        The sector's radial extent (m).
    a0, a1 : float
        Its directions (rad).
    grow : float
        Grown by this on every side (m).

    Returns
    -------
    Rectangle
        The rectangle.
    """
    angles = np.linspace(a0, a1, 9)
    pts = np.vstack([np.column_stack([r * np.cos(angles), r * np.sin(angles)]) for r in (r_near, r_far)])
    pts = pts / np.cos((a1 - a0) / 16)  # the far arc bulges between samples: cover it
    (cx, cy), (w, h), deg = cv2.minAreaRect(pts.astype(np.float32))
    pad = 1e-3 * r_far + grow  # float32 rounding inside OpenCV: never let it shave the cover
    return Rectangle((float(cx) + center[0], float(cy) + center[1]), float(w) + 2 * pad, float(h) + 2 * pad,
                     math.radians(float(deg)))


def fixed_sector_ranges(starts_deg: np.ndarray, ranges: np.ndarray, sector_deg: float) -> np.ndarray:
    """Per fixed sector of ``sector_deg``, the shortest range the merged sectors' chords reach in it.

    Parameters
    ----------
    starts_deg : ndarray
        The merged sectors' first directions (deg).
    ranges : ndarray
        Their ranges (m).
    sector_deg : float
        The fixed sectors' width (deg).

    Returns
    -------
    ndarray
        One range per fixed sector (m).
    """
    ends = np.append(starts_deg[1:], starts_deg[0] + 360.0)
    chord = ranges * np.cos(np.radians(ends - starts_deg) / 2)
    n = int(round(360.0 / sector_deg))
    out = np.full(n, np.inf)
    for a0, a1, r in zip(starts_deg, ends, chord):
        first, last = int(math.floor(a0 / sector_deg)), int(math.ceil(a1 / sector_deg))
        for s in range(first, max(first + 1, last)):
            out[s % n] = min(out[s % n], r)
    return out


def extract(photos: list[Photo], camera: Camera, horizon: float,
            settings: ExtractionSettings = ExtractionSettings()) -> Extraction:
    """The certified free region, rectangles and evidence inside the horizon from one capture
    (all photos from one place).

    Parameters
    ----------
    photos : list of Photo
        The photos of one capture (pixels, position and yaw each).
    camera : Camera
        The camera's intrinsics and mounting.
    horizon : float
        The distance (m) within which perception certifies anything.
    settings : ExtractionSettings
        The extractor's margins and limits.

    Returns
    -------
    Extraction
        The free region, the rectangles and the evidence.

    Raises
    ------
    InputError
        No photos, a horizon that is not finite and > 0, or a photo that is not a camera
        image (named).
    """
    if not photos:
        raise InputError("no photos to extract from", None, "photos")
    if not (math.isfinite(horizon) and horizon > 0):
        raise InputError(f"must be finite and > 0, got {horizon!r}", None, "horizon")
    center = tuple(float(c) for c in photos[0].position[:2])
    fine_deg = fine_bin_deg(camera, settings)
    ranges = between_rays(certified_ranges(photos, camera, horizon, settings), fine_deg)
    ranges = heading_window(ranges, int(math.ceil(3 * settings.heading_sigma_deg / fine_deg)))
    first, merged = merge_sectors(ranges, settings.max_sectors, fine_deg)
    starts_deg = first * fine_deg
    gnss = 3 * settings.gnss_sigma_m
    star = free_region(center, merged, starts_deg=starts_deg)
    free = star.buffer(-gnss, join_style="mitre", mitre_limit=5.0) if gnss > 0 else star
    fixed = fixed_sector_ranges(starts_deg, merged, settings.sector_deg)
    rects = []
    for s, r in enumerate(fixed):
        if r < horizon:
            a0, a1 = math.radians(s * settings.sector_deg), math.radians((s + 1) * settings.sector_deg)
            rects.append(sector_rectangle(center, max(0.0, r), horizon + gnss, a0, a1, grow=gnss))
    evidence = capture_evidence(photos, camera, settings, horizon)
    return Extraction(center, float(horizon), tuple(rects), tuple(np.maximum(0.0, fixed - gnss).tolist()),
                      settings.sector_deg, evidence, free)
