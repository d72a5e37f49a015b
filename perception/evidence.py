"""Evidence of obstacles: where a certified range ends at a wall the camera saw, not at a blind spot.

The certified free space (``perception.extract``) says where the UAV may fly; it cannot say
where it may not, because a range ends for many reasons: a wall, the image's edge, the
horizon, the shadow of a building, an uncertain pixel. Only a wall seen is evidence that a
way is closed, and the mission's no-path proof (``mission.no_path``) needs exactly that.

Per image column, from the bottom up: the topmost ground pixel (of the eroded ground mask)
at row ``v_g``, then transition rows (blur and erosion: neither roof- nor sky-like), then
rows that certainly show a facade (neither ground-like, nor sky-like, nor roof-like) all the
way up to above the horizon row. Then:

- the centre ray of row ``v_f`` (the lowest certain facade row) met the facade at a horizontal
  distance of at most where it would have met the ground, ``r(v_f)``, and at least as far as
  the ground spokes of row ``v_g`` around it leave no room for a wall (``free_along``: its
  direction lies between the spoke of its own column and a neighbour's, all three over ground
  once the column survives the sideways erosion, and between two such spokes a corner pokes in
  only a share of the shorter one's length, as in the extractor);
- the neighbouring columns continue the same wall foot (``continuous``: no vertical edge
  next to the column, where the ground below a facade can lie beside it);
- the facade reaches above the horizon row, i.e. above the flight altitude: a tall building
  (an obstacle), not a low one flown over. A roof-coloured pixel anywhere in the column
  rejects it (a low building's roof is seen from above), and so does a change of colour in
  the facade run (``one_colour``): a low building seen at its corner, with a tall one behind
  it and no roof between, shows two colours (two faces of one building differ only in shade).

The evidence is the midpoint of that range, with an uncertainty radius ``u`` (m) that covers
half the range, the pixel's and the pose's azimuth error (3 sigma of heading) and 3 sigma of
GNSS: a true obstacle point lies within ``u`` of it. The proof then forbids only the disk of
radius ``rho - u`` round it, which every rho-safe path must avoid.

Assumption (stated, not provable from one column): a low building seen without its roof
(thinner than a pixel, or passed at its corner) in front of a tall one of the same colour
would pass for the tall one. In the synthetic town that needs two buildings of the same one of
six colours (light and dark grey count as one), the low one within a metre or so of the
altitude or seen exactly at its corner; the tests measure how often evidence lands off a tall
building.
"""

from __future__ import annotations

import math

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.mapping.known_map import thin_evidence
from uavplan.perception.camera import Camera, corner_depth_share, ground_point
from uavplan.perception.segment import facade_mask, ground_mask, roof_or_sky_mask


def column_evidence(
    rgb: np.ndarray,
    position,
    yaw: float,
    camera: Camera,
    settings,
    ground: np.ndarray | None = None,
    hsv: np.ndarray | None = None,
) -> np.ndarray:
    """Evidence points (K, 3) of one photo: x, y (m, world) and uncertainty radius u (m).

    Parameters
    ----------
    rgb : ndarray, shape (H, W, 3)
        An RGB photo, uint8.
    position : tuple of float
        The camera (x, y, z), m.
    yaw : float
        The camera's heading (rad, counter-clockwise from east).
    camera : Camera
        The camera's intrinsics and mounting.
    settings : ExtractionSettings
        The extractor's margins and limits.
    ground : ndarray of bool, shape (H, W), optional
        The photo's certain ground (``perception.extract.certain_ground``), when made already.
    hsv : ndarray, optional
        The photo in HSV (``perception.segment.hsv_image``), when made already.

    Returns
    -------
    ndarray, shape (K, 3)
        The evidence rows.
    """
    h, w = rgb.shape[:2]
    if ground is None:
        ground = ground_mask(rgb, blur_px=settings.blur_px, erode_px=settings.erode_px)
    else:
        ground = ground.copy()
    horizon = camera.horizon_row()
    top = int(math.floor(horizon)) - 1  # the last row strictly above the horizon line
    if top < 0:
        return np.zeros((0, 3))
    rows = np.arange(h)
    ground[rows <= horizon + 1] = False
    has_ground = ground.any(axis=0)
    v_g = np.argmax(ground, axis=0)  # topmost ground row per column
    roof_or_sky = roof_or_sky_mask(rgb)
    not_facade = ~facade_mask(rgb, roof_or_sky, hsv)
    not_facade[h - 1] = True  # a sentinel: every column has a first non-facade row
    v_f = top + np.argmax(not_facade[top:], axis=0) - 1  # rows top .. v_f certainly facade
    v_f = np.minimum(v_f, v_g - 1)
    cols = np.flatnonzero(has_ground & (v_f >= top))
    if len(cols) == 0:
        return np.zeros((0, 3))
    c, g, f = cols, v_g[cols], v_f[cols]
    keep = _none_between(roof_or_sky, top, g, c)  # no roof nor sky from the top row to v_g - 1
    keep &= one_colour(rgb, top, f, c, settings)
    keep &= continuous(c, g, f, keep, w)
    c, g, f = c[keep], g[keep], f[keep]
    if len(c) == 0:
        return np.zeros((0, 3))
    if settings.erode_px < 1:  # the neighbours' spokes are needed, and only erosion vouches for them
        keep = (c >= 1) & (c <= w - 2)
        keep[keep] = ground[g[keep], c[keep] - 1] & ground[g[keep], c[keep] + 1]
        c, g, f = c[keep], g[keep], f[keep]
    far = ground_point(position, camera.rays(yaw, c + 0.5, f + 0.5)) - np.asarray(position[:2])
    r_far = np.hypot(*far.T)
    az_far = np.arctan2(far[:, 1], far[:, 0])
    r_near = np.minimum(free_along(position, yaw, camera, c, g, az_far), r_far)
    keep = np.isfinite(r_near)
    c, r_near, r_far, az_far = c[keep], r_near[keep], r_far[keep], az_far[keep]
    if len(c) == 0:
        return np.zeros((0, 3))
    pixel = math.atan(1.0 / camera.focal)  # a pixel's azimuth width at most (at the centre)
    mid = (r_near + r_far) / 2
    gnss, sigma_az = pose_margins(settings)
    radius = (r_far - r_near) / 2 + r_far * (pixel + sigma_az) + gnss
    x = position[0] + mid * np.cos(az_far)
    y = position[1] + mid * np.sin(az_far)
    return np.column_stack([x, y, radius])


def free_along(
    position, yaw: float, camera: Camera, cols: np.ndarray, rows: np.ndarray, azimuth: np.ndarray
) -> np.ndarray:
    """How far along each ``azimuth`` (rad, world) no obstacle can stand (m, horizontal), from the
    ground spokes of pixel ``(cols, rows)`` and of its two neighbours in the row, all three ground.

    The direction must lie between the spoke of ``cols`` and one of its neighbours' (NaN
    otherwise); between two spokes that pass over ground, an obstacle can only poke a corner in
    from beyond the shorter one, and no deeper than ``perception.camera.corner_depth_share`` of
    it. So the wedge, and every direction in it, is free out to that depth less than the shorter
    spoke: the range where a ray along it first meets a wall is at least this.

    Parameters
    ----------
    position : tuple of float
        The camera (x, y, z), m.
    yaw : float
        The camera's heading (rad, counter-clockwise from east).
    camera : Camera
        The camera's intrinsics and mounting.
    cols, rows : ndarray of int, shape (K,)
        The ground pixels (their centres' rays are the spokes).
    azimuth : ndarray, shape (K,)
        The directions asked about (rad).

    Returns
    -------
    ndarray, shape (K,)
        The free length (m), NaN where the direction is outside both wedges.
    """
    origin = np.asarray(position[:2], dtype=float)
    spokes = [ground_point(position, camera.rays(yaw, cols + 0.5 + k, rows + 0.5)) - origin for k in (-1, 0, 1)]
    length = [np.hypot(*s.T) for s in spokes]
    centre = np.arctan2(spokes[1][:, 1], spokes[1][:, 0])
    turn = [np.angle(np.exp(1j * (np.arctan2(s[:, 1], s[:, 0]) - centre))) for s in (spokes[0], spokes[2])]
    ask = np.angle(np.exp(1j * (azimuth - centre)))
    first = np.sign(ask) == np.sign(turn[0])  # on the side of the left neighbour's spoke
    alpha = np.where(first, turn[0], turn[1])
    inside = (np.abs(ask) <= np.abs(alpha)) & (np.sign(turn[0]) != np.sign(turn[1]))
    shorter = np.minimum(length[1], np.where(first, length[0], length[2]))
    free = shorter * np.maximum(0.0, 1.0 - corner_depth_share(alpha))
    return np.where(inside, free, np.nan)


def pose_margins(settings) -> tuple[float, float]:
    """What an evidence radius allows for the capture's pose: 3 sigma of GNSS (m) and of the
    heading (rad).

    Parameters
    ----------
    settings : ExtractionSettings
        The margins evidence is made with.

    Returns
    -------
    (float, float)
        The GNSS margin (m) and the heading margin (rad).
    """
    return 3 * settings.gnss_sigma_m, math.radians(3 * settings.heading_sigma_deg)


def own_error_m(evidence: np.ndarray, position, settings) -> np.ndarray:
    """Each evidence point's uncertainty radius less the pose's share, m: ``less_pose_share``
    with the margins ``settings`` made the evidence with (``pose_margins``).

    Parameters
    ----------
    evidence : ndarray, shape (K, 3)
        Evidence rows x, y, u (m) of one capture taken at ``position`` (x, y), m.
    position : tuple of float
        See ``evidence``.
    settings : ExtractionSettings
        The margins the evidence was made with.

    Returns
    -------
    ndarray, shape (K,)
        The radii for the range and the pixel alone (m), at least 0.
    """
    return less_pose_share(evidence, position, *pose_margins(settings))


def less_pose_share(evidence: np.ndarray, position, gnss_m: float, heading_rad: float) -> np.ndarray:
    """Each radius less ``gnss_m`` and the turn's arc ``heading_rad`` at the point's distance from
    ``position`` (m): what ``column_evidence`` adds for the range and the pixel alone. The arc is
    taken at the point's own distance, at most the range's far end it was added at, so this is
    never less than the true remainder.

    Parameters
    ----------
    evidence : ndarray, shape (K, 3)
        Evidence rows x, y, u (m) of one capture.
    position : tuple of float
        Where the capture was taken (x, y), m.
    gnss_m : float
        The GNSS share every radius holds (m).
    heading_rad : float
        The heading's bound (rad).

    Returns
    -------
    ndarray, shape (K,)
        The radii without the pose's share (m), at least 0.
    """
    d = np.hypot(evidence[:, 0] - position[0], evidence[:, 1] - position[1])
    return np.maximum(evidence[:, 2] - gnss_m - d * heading_rad, 0.0)


CHROMA_TOLERANCE = 0.04  # chromaticity a facade's pixels may differ by, beside pixel noise


@njit(cache=True)
def _none_between(mask, top, below, cols):
    """Per column ``cols[k]``: no pixel of ``mask`` in rows ``top .. below[k] - 1``."""
    out = np.ones(cols.shape[0], np.bool_)
    for k in range(cols.shape[0]):
        for v in range(top, below[k]):
            if mask[v, cols[k]]:
                out[k] = False
                break
    return out


def one_colour(rgb: np.ndarray, top: int, v_f: np.ndarray, cols: np.ndarray, settings) -> np.ndarray:
    """Per column in ``cols``: do rows ``top .. v_f`` show one facade colour (any shade)?

    A low building seen at its corner can stand in the lower rows with a tall one behind it
    in the upper rows and no roof between: two buildings, and the ground contact belongs to
    the low one. The two faces at one building's corner differ in shade but not in colour
    (the sun scales all three channels), so the test is on chromaticity, rgb / (r + g + b):
    every pixel within ``CHROMA_TOLERANCE`` (plus 4 sigma of pixel noise) of the mean of the
    run's three lowest rows.

    Parameters
    ----------
    rgb : ndarray, shape (H, W, 3)
        An RGB photo, uint8.
    top : int
        The first row looked at.
    v_f : ndarray of int
        Per column, the last facade row.
    cols : ndarray of int
        The columns.
    settings : ExtractionSettings
        The extractor's margins and limits.

    Returns
    -------
    ndarray of bool
        Per column in ``cols``.
    """
    if len(cols) == 0:
        return np.zeros(0, bool)
    return _one_colour(
        rgb,
        int(top),
        np.asarray(v_f, np.int64),
        np.asarray(cols, np.int64),
        float(getattr(settings, "pixel_sigma", 4.0)),
    )


@njit(cache=True)
def _one_colour(rgb, top, v_f, cols, pixel_sigma):
    """``one_colour`` column by column, stopping at a column's first odd pixel."""
    out = np.ones(cols.shape[0], np.bool_)
    for k in range(cols.shape[0]):
        c, f = cols[k], v_f[k]
        ref = np.zeros(3)
        for d in range(3):  # the mean of the run's three lowest rows (the top row repeated if short)
            v = max(f - d, top)
            total = max(float(rgb[v, c, 0]) + float(rgb[v, c, 1]) + float(rgb[v, c, 2]), 1.0)
            for ch in range(3):
                ref[ch] += float(rgb[v, c, ch]) / total / 3.0
        for v in range(top, f + 1):
            total = max(float(rgb[v, c, 0]) + float(rgb[v, c, 1]) + float(rgb[v, c, 2]), 1.0)
            limit = CHROMA_TOLERANCE + 4.0 * pixel_sigma / total
            for ch in range(3):
                if abs(float(rgb[v, c, ch]) / total - ref[ch]) > limit:
                    out[k] = False
                    break
            if not out[k]:
                break
    return out


NEIGHBOURS = 3  # columns each side that must continue the same wall


def continuous(cols: np.ndarray, v_g: np.ndarray, v_f: np.ndarray, ok: np.ndarray, width: int) -> np.ndarray:
    """Per candidate column: do the ``NEIGHBOURS`` columns each side show the same wall foot?

    A pinhole's columns fan out a little from row to row, so right at a wall's vertical edge
    the ground below the facade can lie beside the wall instead of in front of it (seen: the
    facade 20 m away, the ground under it 31 m). Away from edges the ground-to-facade rows of
    neighbouring columns differ by a pixel or two; at an edge they jump.

    Parameters
    ----------
    cols : ndarray of int
        The candidate columns.
    v_g : ndarray
        Per image column, the topmost ground row.
    v_f : ndarray
        Per image column, the lowest facade row above it.
    ok : ndarray of bool
        Per image column, whether it shows a wall foot at all.
    width : int
        The image's width (columns).

    Returns
    -------
    ndarray of bool
        Per candidate column.
    """
    gg = np.full(width, -10_000)
    ff = np.full(width, -10_000)
    gg[cols[ok]], ff[cols[ok]] = v_g[ok], v_f[ok]
    out = np.ones(len(cols), bool)
    for j in range(1, NEIGHBOURS + 1):
        for side in (-j, j):
            n = np.clip(cols + side, 0, width - 1)
            inside = (cols + side >= 0) & (cols + side < width)
            out &= inside & (np.abs(gg[n] - v_g) <= 1 + j) & (np.abs(ff[n] - v_f) <= 1 + j)
    return out


def capture_evidence(photos, camera: Camera, settings, horizon: float, grounds=None, hsvs=None) -> np.ndarray:
    """Evidence (K, 3) of a whole capture within the horizon, thinned to one point per 0.5 m
    square (the least uncertain). Points of any uncertainty are kept: the proof uses those
    with u < rho (``mission.no_path``).

    Parameters
    ----------
    photos : list of Photo
        The photos of one capture (pixels, position and yaw each).
    camera : Camera
        The camera's intrinsics and mounting.
    settings : ExtractionSettings
        The extractor's margins and limits.
    horizon : float
        The distance (m) within which perception certifies anything.
    grounds : list of ndarray, optional
        Each photo's certain ground, when made already.
    hsvs : list of ndarray, optional
        Each photo in HSV (``perception.segment.hsv_image``), when made already.

    Returns
    -------
    ndarray, shape (K, 3)
        The evidence rows, thinned.
    """
    grounds = [None] * len(photos) if grounds is None else grounds
    hsvs = [None] * len(photos) if hsvs is None else hsvs
    parts = [
        column_evidence(p.rgb, p.position, p.yaw, camera, settings, g, hsv) for p, g, hsv in zip(photos, grounds, hsvs)
    ]
    ev = np.vstack(parts) if parts else np.zeros((0, 3))
    if len(ev) == 0:
        return ev
    c = np.asarray(photos[0].position[:2])
    ev = ev[np.hypot(ev[:, 0] - c[0], ev[:, 1] - c[1]) <= horizon]
    return thin_evidence(ev)
