"""Photos -> the certified free region and conservative obstacle rectangles within the horizon
(paper section III, step 2).

Free space is certified, not obstacles detected (the safety rule of docs/ARCHITECTURE.md, "The data
flow of one mission iteration"): a ray from
the camera (at the flight altitude) to a pixel that shows the ground stays below that altitude
all the way, so no obstacle taller than the UAV's altitude can stand on its ground track, the
*spoke* from the UAV to where the ray meets the ground. Low buildings need no special case:
rays pass over them. The extraction is the union of the spokes, made a region in four steps,
each only ever shrinking it:

1. *Between rays.* Every ground pixel gives spokes through its edges and centre (one that
   survives the sideways erosion straddles no wall: all of it is ground); two neighbouring
   spokes of a row are half a pixel's azimuth apart, and between them an obstacle (assumed to
   subtend more than any such step) can only poke a corner, from beyond the shorter spoke: for a corner of
   interior angle theta no deeper than m tan(alpha / 2) / tan(theta / 2) below the shorter
   length m (``MIN_CORNER_DEG``, 60 degrees). Each row's runs of ground pixels so certify a
   chain of wedges; directions are binned finely (``fine_deg``, half a pixel of azimuth, not
   tied to columns) and a bin takes the least of one run's wedges it overlaps, the most over
   runs and photos. The horizon cuts the result, not the spokes.
2. *Heading.* The whole view may be turned by up to 3 sigma of the heading error: a direction
   keeps the shortest range within that angle of it (a circular sliding minimum).
3. *Bounded size.* A star polygon through every bin edge at the lesser of its two bins'
   ranges loses vertices, the one losing least area first, while the edge replacing it stays
   under every bin it spans, down to ``max_vertices``: the region the planner sees stays a
   polygon of bounded size, and a wall seen at a grazing angle stays a slope, not a staircase.
4. *Position.* The view may be shifted by up to 3 sigma of GNSS error: the polygon is eroded
   by that radius (shapely's inward buffer with mitred joins: the offset edges of a notch
   meet beyond the round arc an exact erosion would draw, so it errs inwards, and it adds no
   arc vertices).

Everything else inside the horizon is blocked. For the paper's rectangle map, each fixed sector
of ``sector_deg`` is covered by OpenCV's minimum-area rectangle of the annular sector beyond
the polygon's nearest approach in it (before step 4), grown by the GNSS radius: so the
rectangles cover everything the region does not certify, the shadows behind what is seen
included. Nothing beyond the horizon is reported. Beside the free space, the extraction carries
the evidence of walls seen (``perception.evidence``), the only proof that a way is closed.
"""

from __future__ import annotations

import functools
import heapq
import math
from dataclasses import dataclass

import cv2
import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from uavplan.mapping.codec import Codec
from uavplan.mapping.errors import InputError
from uavplan.mapping.jit import njit
from uavplan.mapping.known_map import evidence_field, free_region, horizon_disk
from uavplan.mapping.points import xy as point_xy
from uavplan.mapping.rectangle import Rectangle
from uavplan.perception.camera import Camera, corner_depth_share
from uavplan.perception.evidence import capture_evidence
from uavplan.perception.segment import check_image, ground_mask, hsv_image
from uavplan.perception.synthetic import Photo


@dataclass(frozen=True)
class ExtractionSettings:
    """How the extractor bins directions and how uncertain the pose is (degrees, metres)."""

    fine_deg: float | None = None  # None: half a pixel of azimuth at the image centre
    sector_deg: float = 6.0  # the rectangles' sectors
    gnss_sigma_m: float = 0.5
    heading_sigma_deg: float = 1.0
    erode_px: int = 1  # columns each side (perception.segment)
    blur_px: int = 0
    pixel_sigma: float = 4.0  # grey levels of sensor noise (perception.evidence: one surface per run)
    max_vertices: int = 320  # the free region's vertices at most (step 3)

    @classmethod
    def for_noise(cls, noise) -> ExtractionSettings:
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
        return cls(
            gnss_sigma_m=noise.gnss_sigma_m, heading_sigma_deg=noise.heading_sigma_deg, pixel_sigma=noise.pixel_sigma
        )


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
    free: BaseGeometry | None = None  # None: the star of the sector ranges (logs before it)

    def __post_init__(self):
        if self.free is None:
            star = free_region(self.center, np.minimum(self.sector_ranges_m, self.horizon_m), self.sector_deg)
            object.__setattr__(self, "free", star)

    @property
    def certified_region(self) -> BaseGeometry:
        """``free``, typed as what it always is once the extraction exists (a log from before
        the field gets the star of its sector ranges, ``__post_init__``)."""
        assert self.free is not None
        return self.free

    def free_share(self) -> float:
        """Share of the horizon disk certified free.

        Returns
        -------
        float
            The share, 0-1.
        """
        disk = horizon_disk(self.center, self.horizon_m)
        return float(self.certified_region.intersection(disk).area / disk.area)

    def free_of_rectangles(self) -> BaseGeometry:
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


@functools.cache  # a search over some 2000 bin counts, asked twice per capture with the same camera
def fine_bin_deg(camera: Camera, settings: ExtractionSettings) -> float:
    """The fine direction bin (deg): as set (rounded to a whole number of bins in 360
    degrees), or at most half a pixel of azimuth at the image centre, chosen among the next
    widths down so that 3 sigma of heading spans as nearly a whole number of bins as can be
    (step 2 turns the view by whole bins: a part bin left over would be margin for nothing).
    Bins are not tied to columns (step 1 fills each bin from the wedges it overlaps): finer
    bins only lose less at the edge of a view's occlusion.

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
    if settings.fine_deg:
        return 360.0 / math.ceil(360.0 / settings.fine_deg)
    first = math.ceil(360.0 / (0.5 * math.degrees(math.atan(1.0 / camera.focal))))
    window = 3 * settings.heading_sigma_deg
    if window <= 0:
        return 360.0 / first

    def waste(n: int) -> float:  # degrees turned beyond 3 sigma
        return (heading_bins(window, 360.0 / n) - window * n / 360.0) * 360.0 / n

    return 360.0 / min(range(first, first + first // 2), key=lambda n: (waste(n), n))


def heading_bins(window_deg: float, bin_deg: float) -> int:
    """How many bins each side the view turns by (step 2): ``window_deg`` in bins, rounded up
    (a whole number within rounding, 1e-9 of a bin, counts as whole).

    Parameters
    ----------
    window_deg : float
        3 sigma of heading (deg).
    bin_deg : float
        The bins' width (deg).

    Returns
    -------
    int
        The bins each side.
    """
    return int(math.ceil(window_deg / bin_deg - 1e-9))


@functools.lru_cache(maxsize=8)
def pixel_geometry(camera: Camera) -> tuple[np.ndarray, np.ndarray]:
    """The spokes of an image taken at yaw 0, at every half pixel of a row (a pixel's left
    edge, centre and right edge: spoke ``j`` of row v is the ray through ``(j / 2, v + 0.5)``):
    each one's direction over the ground (rad, CCW from the view's axis, falling along a row),
    and per pair of neighbouring spokes how far per metre of altitude the wedge between them
    is certified (``certified_ranges``: the least lower-edge range, at ``(j / 2, v + 1)``, of
    the four spokes around it, less the depth of a corner between the two pixel centres around
    it; 0 at or above the horizon). The same for every photo of a camera.

    Parameters
    ----------
    camera : Camera
        The camera's intrinsics and mounting.

    Returns
    -------
    azimuth : ndarray, shape (H, 2 W + 1)
        The spokes' directions (rad).
    wedge_per_m : ndarray, shape (H, 2 W)
        The wedges' certified range per metre of altitude.
    """
    v, j = np.mgrid[0 : camera.height, 0 : 2 * camera.width + 1]
    u = j / 2.0
    centre = camera.rays(0.0, u.ravel(), (v + 0.5).ravel())
    edge = camera.rays(0.0, u.ravel(), (v + 1.0).ravel())
    down = -edge[:, 2]
    shape = u.shape
    with np.errstate(divide="ignore", invalid="ignore"):
        reach = np.where(down > 0, np.hypot(edge[:, 0], edge[:, 1]) / down, 0.0).reshape(shape)
    azimuth = np.arctan2(centre[:, 1], centre[:, 0]).reshape(shape)
    # a half-pixel wedge lies inside the wedge between the two pixel centres around it, which
    # is all a camera that samples each pixel at its centre certifies: take that one's angle
    # (the larger of the two spans of two spokes' steps around it) and its least range
    pad_a = np.pad(azimuth, ((0, 0), (1, 1)), mode="reflect", reflect_type="odd")
    pad_r = np.pad(reach, ((0, 0), (1, 1)), mode="edge")
    alpha = np.maximum(np.abs(pad_a[:, :-3] - pad_a[:, 2:-1]), np.abs(pad_a[:, 1:-2] - pad_a[:, 3:]))
    nearest = np.minimum(np.minimum(pad_r[:, :-3], pad_r[:, 1:-2]), np.minimum(pad_r[:, 2:-1], pad_r[:, 3:]))
    depth = corner_depth_share(alpha)
    wedge = nearest * np.maximum(0.0, 1.0 - depth)
    azimuth.setflags(write=False)  # shared by every photo of the camera (cached)
    wedge.setflags(write=False)
    return azimuth, wedge


@functools.lru_cache(maxsize=8)
def azimuth_range(camera: Camera) -> tuple[float, float]:
    """The least and the most spoke direction of ``pixel_geometry(camera)``'s azimuths (rad):
    the span of bins one photo can cover (``_fill_wedges``). The same for every photo of a
    camera, so computed once.

    Parameters
    ----------
    camera : Camera
        The camera's intrinsics and mounting.

    Returns
    -------
    tuple of float
        (least, most) direction (rad).
    """
    azimuth, _ = pixel_geometry(camera)
    return float(azimuth.min()), float(azimuth.max())


@njit(cache=True)
def _first_wedge_below(azimuth, v, lo, hi, bound):
    """The first wedge k in [lo, hi] whose far spoke (k + 1) points below ``bound``
    (directions fall along a row); hi + 1 if none."""
    while lo <= hi:
        mid = (lo + hi) // 2
        if azimuth[v, mid + 1] < bound:
            hi = mid - 1
        else:
            lo = mid + 1
    return lo


@njit(cache=True)
def _fill_wedges(out, mask, azimuth, wedge_per_m, altitude, turn, width, az_range):
    """Step 1 for one photo (see ``certified_ranges``): rows top down, each row's runs of
    ground pixels, a run of pixels u..e spanning the spokes 2 u .. 2 e + 2 (left edge to right
    edge); a bin a run covers wholly, and no run of a higher row did, takes the least reach of
    the run's wedges overlapping it (a higher row sees farther in the same direction); ``out``
    keeps per bin the most over photos. ``az_range`` is (least, most) of ``azimuth``: over the
    bins between, a "next bin not yet taken" list lets a run pass the bins higher rows took at
    once instead of one by one (every row's run spans hundreds of them)."""
    n = len(out)
    rows, cols = mask.shape
    got = np.full(n, -1.0)
    base = int(math.floor((az_range[0] + turn) / width)) - 1
    span = int(math.ceil((az_range[1] + turn) / width)) + 2 - base
    skip = span < n  # the bins a photo can cover, numbered from base, are distinct bins
    nxt = np.arange(span + 1) if skip else np.zeros(1, np.int64)
    for v in range(rows):
        u = 0
        while u < cols:
            if not mask[v, u]:
                u += 1
                continue
            end = u
            while end + 1 < cols and mask[v, end + 1]:
                end += 1
            j0, j1 = 2 * u, 2 * end + 2
            # directions fall along a row (u grows to the right): the run spans [a(j1), a(j0)]
            first = int(math.ceil((azimuth[v, j1] + turn) / width))
            last = int(math.floor((azimuth[v, j0] + turn) / width)) - 1
            q = first
            while q <= last:  # each stretch of bins no higher row covered
                if got[q % n] >= 0:
                    if not skip:
                        q += 1
                        continue
                    i = q - base  # the next bin not yet taken, halving the list's paths
                    while nxt[i] != i:
                        nxt[i] = nxt[nxt[i]]
                        i = nxt[i]
                    q = base + i
                    continue
                qa = q
                while q < last and got[(q + 1) % n] < 0:
                    q += 1
                # the wedges overlapping bins qa..q: from the first whose far side is below q + 1
                k = _first_wedge_below(azimuth, v, j0, j1 - 1, (q + 1) * width - turn)
                for b in range(qa, q + 1):
                    got[b % n] = np.inf
                    if skip:
                        nxt[b - base] = b - base + 1
                while k < j1 and azimuth[v, k] + turn >= qa * width:
                    lo = max(qa, int(math.floor((azimuth[v, k + 1] + turn) / width)))
                    hi = min(q, int(math.floor((azimuth[v, k] + turn) / width)))
                    r = altitude * wedge_per_m[v, k]
                    for b in range(lo, hi + 1):
                        got[b % n] = min(got[b % n], r)
                    k += 1
                q += 1
            u = end + 1
    for q in range(n):
        if got[q] > out[q]:
            out[q] = got[q]


def certain_ground(
    photos: list[Photo], camera: Camera, settings: ExtractionSettings, hsvs: list | None = None
) -> list[np.ndarray]:
    """Each photo's pixels certainly showing the ground (``perception.segment.ground_mask``),
    nothing at or above the horizon; the photos checked.

    Parameters
    ----------
    photos : list of Photo
        The photos of one capture (pixels, position and yaw each).
    camera : Camera
        The camera's intrinsics and mounting.
    settings : ExtractionSettings
        The extractor's margins and limits.
    hsvs : list, optional
        Filled with each photo in HSV (``perception.segment.hsv_image``), for the evidence's
        facade masks to read again.

    Returns
    -------
    list of ndarray of bool, shape (H, W)
        One mask per photo.

    Raises
    ------
    InputError
        A photo that is not a camera image, or a pose not finite or not above the ground (named).
    """
    masks = []
    horizon_row = camera.horizon_row()
    for k, photo in enumerate(photos):
        rgb = check_image(photo.rgb, f"photos[{k}]", (camera.height, camera.width))
        if not all(math.isfinite(x) for x in (*photo.position, photo.yaw)) or photo.position[2] <= 0:
            raise InputError(
                f"pose must be finite and above the ground, got {photo.position}, yaw {photo.yaw}", None, f"photos[{k}]"
            )
        hsv = hsv_image(rgb)
        if hsvs is not None:
            hsvs.append(hsv)
        mask = ground_mask(rgb, blur_px=settings.blur_px, erode_px=settings.erode_px, hsv=hsv)
        mask[np.arange(camera.height) <= horizon_row + 1] = False  # above (and at) the horizon nothing is ground
        masks.append(mask)
    return masks


def certified_ranges(
    photos: list[Photo], grounds: list[np.ndarray], camera: Camera, horizon: float, settings: ExtractionSettings
) -> np.ndarray:
    """Steps 0 and 1: per fine direction bin (from east, CCW), how far the photos certify it
    (m, at most the horizon; 0 where no photo certifies the whole bin).

    Every ground pixel gives spokes, rays through its left edge, centre and right edge, each
    to where the pixel's near (lower) edge meets the ground, so quantisation only shortens
    them. A pixel that survives the sideways erosion straddles no wall (its neighbours are
    ground), so with a camera that averages over each pixel all of it is ground; with one
    that samples each pixel's centre (the synthetic one), the two centres around a half-pixel
    wedge are ground, one pixel's azimuth apart, and their spokes leave room for an obstacle
    only as a corner poking in from beyond the shorter one (obstacles are assumed to subtend
    more than the widest such step, 0.36 degrees for the default camera, at the bottom
    centre: 0.95 m at 150 m). Each wedge is given the least reach of the spokes around it
    and the depth of that corner, so both readings hold: a corner of interior angle >= ``MIN_CORNER_DEG``
    reaches no deeper than ``m tan(alpha / 2) / tan(theta / 2)`` below the shorter length m
    (the symmetric corner whose sides pass the spokes' ends; a tilted one reaches less). A
    row's run of ground pixels so certifies its wedges; a bin takes the least of the wedges of
    one run that it overlaps, and the most over runs and photos (a union of certified regions
    is certified). The horizon cuts the result, not the spokes: spokes reaching far beyond it
    leave no room for a corner inside it.

    Parameters
    ----------
    photos : list of Photo
        The photos of one capture (pixels, position and yaw each).
    grounds : list of ndarray of bool
        Their certain ground (``certain_ground``).
    camera : Camera
        The camera's intrinsics and mounting.
    horizon : float
        The distance (m) within which perception certifies anything.
    settings : ExtractionSettings
        The extractor's margins and limits.

    Returns
    -------
    ndarray, shape (N,)
        The range per bin (m).
    """
    fine = math.radians(fine_bin_deg(camera, settings))
    best = np.zeros(int(round(2 * math.pi / fine)))
    azimuth, wedge_per_m = pixel_geometry(camera)
    az_range = azimuth_range(camera)
    for photo, mask in zip(photos, grounds):
        turn = math.remainder(photo.yaw, 2 * math.pi) % (2 * math.pi)
        _fill_wedges(best, mask, azimuth, wedge_per_m, float(photo.position[2]), turn, fine, az_range)
    return np.minimum(best, horizon)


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


MAX_EDGE_DEG = 30.0  # the widest angle one edge of the free region spans


def inside_polygon(
    center, ranges: np.ndarray, bin_rad: float, max_vertices: int
) -> tuple[shapely.Polygon, np.ndarray, np.ndarray]:
    """Step 3: a star polygon of at most ``max_vertices`` (when it can) inside the region that
    certifies bin k out to ``ranges[k]`` (m) on every ray in it.

    It starts from the polygon through every bin edge at the lesser of its two bins' ranges
    (each edge then lies under its bin's arc: a segment's distance from the centre along
    the directions it spans is largest at an end), and removes vertices, the one losing least
    area first (Visvalingam's order), whenever the edge that replaces it stays under every bin
    it spans. The edges follow a wall seen at a grazing angle as a slope, not a staircase of
    sectors: the offset of step 4 then erodes it by the GNSS radius across the wall, not up to
    1.4 times that (radially and sideways).

    Parameters
    ----------
    center : tuple of float
        The view's centre (x, y), m.
    ranges : ndarray, shape (N,)
        Range per bin (m), bins of ``bin_rad`` from east, counter-clockwise.
    bin_rad : float
        The bins' width (rad).
    max_vertices : int
        The most vertices kept.

    Returns
    -------
    polygon : shapely.Polygon
        The region (m).
    angles : ndarray
        Its vertices' directions (rad, ascending from east).
    radii : ndarray
        Their distances from the centre (m).
    """
    r = np.asarray(ranges, dtype=float)
    at_edge = np.minimum(r, np.roll(r, 1))  # bin edge k: the lesser of bins k - 1 and k
    keep = _simplify_inside(
        r, at_edge, float(bin_rad), max(3, int(max_vertices)), max(1, int(math.radians(MAX_EDGE_DEG) / bin_rad))
    )
    edge = np.flatnonzero(keep)
    radius = at_edge[edge]
    angle = edge * bin_rad
    pts = np.column_stack([center[0] + radius * np.cos(angle), center[1] + radius * np.sin(angle)])
    poly = shapely.Polygon(pts)
    return (poly if poly.is_valid else shapely.make_valid(poly).buffer(0)), angle, radius


@njit(cache=True)
def _reach_along(ax, ay, bx, by, angle):
    """Distance from the origin along direction ``angle`` to the line through a and b."""
    dx, dy = bx - ax, by - ay
    if ax == bx and ay == by:
        return math.hypot(ax, ay)  # a point: only the origin (two ranges of 0) ever repeats
    c, s = math.cos(angle), math.sin(angle)
    den = c * dy - s * dx
    if den <= 0.0:
        return np.inf
    return (ax * dy - ay * dx) / den


@njit(cache=True)
def _edge_fits(a, b, xs, ys, ranges, width, widest):
    """Whether the edge from vertex a to vertex b (bin edges, CCW, circular) stays under
    every bin between them: at each bin edge strictly between, no farther than either bin."""
    n = len(ranges)
    span = (b - a) % n
    if span > widest:
        return False
    for step in range(1, span):
        k = (a + step) % n
        if _reach_along(xs[a], ys[a], xs[b], ys[b], k * width) > min(ranges[k], ranges[(k - 1) % n]) + 1e-9:
            return False
    return True


@njit(cache=True)
def _loss(p, a, b, xs, ys):
    """Area between a-p-b and a-b (m^2; negative when p lies inside the edge a-b)."""
    return 0.5 * ((xs[p] - xs[a]) * (ys[b] - ys[a]) - (ys[p] - ys[a]) * (xs[b] - xs[a]))


@njit(cache=True)
def _simplify_inside(ranges, radius, width, max_vertices, widest):
    n = len(ranges)
    xs = radius * np.cos(np.arange(n) * width)
    ys = radius * np.sin(np.arange(n) * width)
    alive = np.ones(n, np.bool_)
    nxt = (np.arange(n) + 1) % n
    prv = (np.arange(n) - 1) % n
    stamp = np.zeros(n, np.int64)
    heap = [(0.0, 0, 0) for _ in range(0)]
    for p in range(n):
        if _edge_fits(prv[p], nxt[p], xs, ys, ranges, width, widest):
            heap.append((_loss(p, prv[p], nxt[p], xs, ys), p, 0))
    heapq.heapify(heap)
    count = n
    while len(heap) > 0:
        cost, p, st = heapq.heappop(heap)
        if count <= max_vertices and cost >= 0.0:
            break  # within the budget, only removals that gain area go on
        if not alive[p] or st != stamp[p]:
            continue
        a, b = prv[p], nxt[p]
        alive[p] = False
        nxt[a], prv[b] = b, a
        count -= 1
        for q in (a, b):
            stamp[q] += 1
            if _edge_fits(prv[q], nxt[q], xs, ys, ranges, width, widest):
                heapq.heappush(heap, (_loss(q, prv[q], nxt[q], xs, ys), q, stamp[q]))
    return alive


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
    return Rectangle(
        (float(cx) + center[0], float(cy) + center[1]), float(w) + 2 * pad, float(h) + 2 * pad, math.radians(float(deg))
    )


def fixed_sector_ranges(angles: np.ndarray, radii: np.ndarray, sector_deg: float) -> np.ndarray:
    """Per fixed sector of ``sector_deg``, the nearest the star polygon with vertices at
    ``angles`` (rad, ascending from east, counter-clockwise) and ``radii`` (m) comes to its
    centre within the sector (m): along an edge, the distance is least at the foot of the
    perpendicular from the centre when that falls inside, else at an end.

    Parameters
    ----------
    angles : ndarray
        The vertices' directions (rad).
    radii : ndarray
        Their distances from the centre (m).
    sector_deg : float
        The fixed sectors' width (deg).

    Returns
    -------
    ndarray
        One range per fixed sector (m).
    """
    n = int(round(360.0 / sector_deg))
    width = math.radians(sector_deg)
    a0 = np.asarray(angles, dtype=float)
    a1 = np.append(a0[1:], a0[0] + 2 * math.pi)
    r0, r1 = np.asarray(radii, dtype=float), np.roll(radii, -1).astype(float)
    x0, y0, x1, y1 = r0 * np.cos(a0), r0 * np.sin(a0), r1 * np.cos(a1), r1 * np.sin(a1)
    dx, dy = x1 - x0, y1 - y0
    length = np.hypot(dx, dy)
    point = length == 0
    safe = np.where(point, 1.0, length)
    p = np.where(point, r0, (x0 * dy - y0 * dx) / safe)  # the edge's line: p from the centre along theta_n
    theta_n = np.where(point, a0, np.arctan2(dy, dx) - math.pi / 2)
    first = np.floor(a0 / width).astype(int)
    count = np.maximum(1, np.ceil(a1 / width).astype(int) - first)
    edge = np.repeat(np.arange(len(a0)), count)  # one row per (edge, sector it overlaps)
    sector = first[edge] + np.arange(len(edge)) - np.repeat(np.cumsum(count) - count, count)
    lo = np.maximum(a0[edge], sector * width)
    hi = np.minimum(a1[edge], (sector + 1) * width)
    ok = hi >= lo
    edge, sector, lo, hi = edge[ok], sector[ok], lo[ok], hi[ok]
    pe, te = p[edge], theta_n[edge]
    with np.errstate(divide="ignore"):
        at_lo = np.where(lo == a0[edge], r0[edge], pe / np.cos(lo - te))
        at_hi = np.where(hi == a1[edge], r1[edge], pe / np.cos(hi - te))
    foot = te + 2 * math.pi * np.round((lo - te) / (2 * math.pi))  # theta_n nearest the span
    reach = np.minimum(at_lo, at_hi)
    reach = np.where((foot >= lo) & (foot <= hi), np.minimum(reach, pe), reach)
    out = np.full(n, np.inf)
    np.minimum.at(out, sector % n, np.maximum(0.0, reach))
    return out


def extract(
    photos: list[Photo], camera: Camera, horizon: float, settings: ExtractionSettings = ExtractionSettings()
) -> Extraction:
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
    center = point_xy(photos[0].position)
    fine_deg = fine_bin_deg(camera, settings)
    hsvs: list = []
    grounds = certain_ground(photos, camera, settings, hsvs)
    ranges = certified_ranges(photos, grounds, camera, horizon, settings)
    ranges = heading_window(ranges, heading_bins(3 * settings.heading_sigma_deg, fine_deg))
    gnss = 3 * settings.gnss_sigma_m
    star, angles, radii = inside_polygon(center, ranges, math.radians(fine_deg), settings.max_vertices)
    free = star.buffer(-gnss, join_style="mitre", mitre_limit=5.0) if gnss > 0 else star
    fixed = fixed_sector_ranges(angles, radii, settings.sector_deg)
    rects = []
    for s, r in enumerate(fixed):
        if r < horizon:
            a0, a1 = math.radians(s * settings.sector_deg), math.radians((s + 1) * settings.sector_deg)
            rects.append(sector_rectangle(center, max(0.0, r), horizon + gnss, a0, a1, grow=gnss))
    evidence = capture_evidence(photos, camera, settings, horizon, grounds, hsvs)
    return Extraction(
        center,
        float(horizon),
        tuple(rects),
        tuple(np.maximum(0.0, fixed - gnss).tolist()),
        settings.sector_deg,
        evidence,
        free,
    )
