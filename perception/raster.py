"""Fast synthetic photos: each face tests only the pixels its image can cover (numba).

The reference renderer (``perception.synthetic.ray_cast``) tests every pixel's ray against
every wall and roof: pixels x faces. Here each face (a wall's vertical quad, a low roof's
polygon) is first clipped to the space in front of the camera and projected; only the pixels
inside its image's bounding box (one pixel spare) are tested, with the very same ray-face
arithmetic and in the same order (ground, walls, roofs), so a pixel sees the same surface as
in the reference. A capture's photos render in parallel, one per thread.

Sensor noise is drawn in the kernel from a counter-based generator (SplitMix64 of the seed,
pixel and channel): the sum of four 16-bit uniforms, centred and scaled to unit variance, an
Irwin-Hall approximation of a Gaussian whose tails stop at 3.46 sigma. Seeded and the same
on any machine and thread count.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavplan.mapping.jit import njit, prange

NEAR = 1e-3  # m in front of the camera: faces are clipped there before projection
SKY_LABEL = -2  # label of a pixel that sees the sky; 0, 1, ...: the building it sees
GROUND_LABEL = -1  # label of a pixel that sees the ground
ROOF_HIT = -1  # the wall index ("hit") of a pixel that sees a low building's roof


class Scene(NamedTuple):
    """The nearby buildings as both renderers take them (``perception.synthetic.pack_buildings``),
    one kernel argument: ``walls`` (M, 4), rows ``x1, y1, x2, y2`` (m); ``owner`` (M,), each
    wall's building (packed index); ``heights`` (B,) (m); the footprints in CSR form, building
    ``k``'s corners ``xy[starts[k]:starts[k + 1]]`` (m); ``facade_of`` (B,), each building's
    facade colour (a row of ``Palette.facades``); ``world_index`` (B,), each packed building's
    index in the world (the labels' numbers)."""

    walls: np.ndarray
    owner: np.ndarray
    heights: np.ndarray
    starts: np.ndarray
    xy: np.ndarray
    facade_of: np.ndarray
    world_index: np.ndarray


class Palette(NamedTuple):
    """The synthetic world's colours, one kernel argument: ``facades`` (F, 3), ``roof``,
    ``ground``, ``sky_lo``, ``sky_hi`` (at the horizon and high up), RGB 0-255, and the sun's
    horizontal direction (``sun_x``, ``sun_y``, a unit vector: walls facing it are lighter)."""

    facades: np.ndarray
    roof: np.ndarray
    ground: np.ndarray
    sky_lo: np.ndarray
    sky_hi: np.ndarray
    sun_x: float
    sun_y: float


@njit(cache=True, inline="always")
def _splitmix(x):
    x = (x + np.uint64(0x9E3779B97F4A7C15)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    x = ((x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    x = ((x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    return x ^ (x >> np.uint64(31))


@njit(cache=True, inline="always")
def _unit_noise(seed, index):
    """An approximately standard normal draw for (seed, index): Irwin-Hall of four uniforms."""
    h = _splitmix(np.uint64(seed) * np.uint64(0x100000001B3) + np.uint64(index))
    total = 0.0
    for k in range(4):
        total += float((h >> np.uint64(16 * k)) & np.uint64(0xFFFF)) + 0.5
    return (total / 65536.0 - 2.0) * 1.7320508075688772  # variance of the sum: 4 / 12


@njit(cache=True)
def _bbox(cam_pts, n, focal, width, height):
    """Pixel box (u0, u1, v0, v1), end-exclusive, of a polygon given in camera coordinates
    (right, down, forward), clipped to forward >= NEAR; u1 <= u0 when nothing is in view."""
    umin, umax, vmin, vmax = np.inf, -np.inf, np.inf, -np.inf
    count = 0
    for i in range(n):
        j = (i + 1) % n
        xi, yi, zi = cam_pts[i, 0], cam_pts[i, 1], cam_pts[i, 2]
        xj, yj, zj = cam_pts[j, 0], cam_pts[j, 1], cam_pts[j, 2]
        for side in range(2):  # the vertex itself (if in front), then the edge's crossing of NEAR
            if side == 0:
                if zi < NEAR:
                    continue
                x, y, z = xi, yi, zi
            else:
                if (zi < NEAR) == (zj < NEAR):
                    continue
                s = (NEAR - zi) / (zj - zi)
                x, y, z = xi + s * (xj - xi), yi + s * (yj - yi), NEAR
            u = focal * x / z + width / 2.0
            v = focal * y / z + height / 2.0
            umin, umax, vmin, vmax = min(umin, u), max(umax, u), min(vmin, v), max(vmax, v)
            count += 1
    if count == 0:
        return 0, 0, 0, 0
    u0 = int(max(0.0, math.floor(umin) - 1.0))
    u1 = int(min(float(width), math.ceil(umax) + 1.0))
    v0 = int(max(0.0, math.floor(vmin) - 1.0))
    v1 = int(min(float(height), math.ceil(vmax) + 1.0))
    return u0, u1, v0, v1


@njit(cache=True, inline="always")
def _ray(u, v, axes, focal, width, height):
    """The unit ray through pixel (u, v); ``axes = (fx, fy, fz, rx, ry, dx_, dy_, dz_)``: the
    camera's forward, right (level) and down directions."""
    fx, fy, fz, rx, ry, dx_, dy_, dz_ = axes
    x = (u + 0.5 - width / 2.0) / focal
    y = (v + 0.5 - height / 2.0) / focal
    ox, oy, oz = fx + x * rx + y * dx_, fy + x * ry + y * dy_, fz + y * dz_
    n = math.sqrt(ox * ox + oy * oy + oz * oz)
    return ox / n, oy / n, oz / n


@njit(cache=True)
def _inside(px, py, xy, a, b):
    inside = False
    j = b - 1
    for i in range(a, b):
        xi, yi, xj, yj = xy[i, 0], xy[i, 1], xy[j, 0], xy[j, 1]
        if (yi > py) != (yj > py) and px < (xj - xi) * (py - yi) / (yj - yi) + xi:
            inside = not inside
        j = i
    return inside


@njit(cache=True, inline="always")
def wall_distance(ox, oy, oz, px, py, pz, ax, ay, bx, by, top, best):
    """Distance along the unit ray (ox, oy, oz) from (px, py, pz) to the wall from (ax, ay) to
    (bx, by), 0 to ``top`` m high, if it is hit nearer than ``best``; else infinity. Shared by
    both renderers, so they agree to the bit.

    Parameters
    ----------
    ox, oy, oz : float
        The ray's unit direction.
    px, py, pz : float
        The ray's origin (m).
    ax, ay, bx, by : float
        The wall's ends on the ground (m).
    top : float
        The wall's height (m).
    best : float
        The nearest hit so far (m).
    """
    ex, ey = bx - ax, by - ay
    den = ox * ey - oy * ex
    if abs(den) < 1e-12:
        return np.inf
    t = ((ax - px) * ey - (ay - py) * ex) / den
    if t <= 1e-9 or t >= best:
        return np.inf
    s = ((ax - px) * oy - (ay - py) * ox) / den
    if s < 0.0 or s > 1.0:
        return np.inf
    z = pz + t * oz
    return t if 0.0 <= z <= top else np.inf


@njit(cache=True, inline="always")
def surface_colour(kind, hit, t, ox, oy, oz, px, py, walls, facade_of, palette):
    """The noiseless RGB of what a ray sees: sky (``kind`` -2), textured ground (-1), a roof
    (``hit`` -1) or wall ``hit``'s facade, shaded by the sun. Shared by both renderers.

    Parameters
    ----------
    kind : int
        What the ray hit: -2 sky, -1 ground, else the building's packed index.
    hit : int
        The wall hit, or -1 for a roof.
    t : float
        The distance along the ray (m).
    ox, oy, oz : float
        The ray's unit direction.
    px, py : float
        The ray's origin (m).
    walls : ndarray, shape (M, 4)
        The nearby buildings' walls, rows ``x1, y1, x2, y2`` (m) (``pack_buildings``).
    facade_of : ndarray of int, shape (B,)
        Each building's facade colour (row of ``palette.facades``).
    palette : Palette
        The colours and the sun.

    Returns
    -------
    tuple of float
        Red, green, blue (0-255, before noise).
    """
    facades, roof, ground, sky_lo, sky_hi, sun_x, sun_y = palette
    if kind == SKY_LABEL:
        mix = min(1.0, max(0.0, oz * 3.0))
        return (
            sky_lo[0] * (1 - mix) + sky_hi[0] * mix,
            sky_lo[1] * (1 - mix) + sky_hi[1] * mix,
            sky_lo[2] * (1 - mix) + sky_hi[2] * mix,
        )
    if kind == GROUND_LABEL:
        gx, gy = px + t * ox, py + t * oy
        tile = int(math.floor(gx / 2.0)) * 73856093 ^ int(math.floor(gy / 2.0)) * 19349663
        shade = 0.85 + 0.3 * ((tile & 1023) / 1023.0)
        return ground[0] * shade, ground[1] * shade, ground[2] * shade
    if hit == ROOF_HIT:
        return roof[0], roof[1], roof[2]
    ex, ey = walls[hit, 2] - walls[hit, 0], walls[hit, 3] - walls[hit, 1]
    shade = 0.55 + 0.45 * abs((ey * sun_x - ex * sun_y) / math.hypot(ex, ey))
    f = facade_of[kind]
    return facades[f, 0] * shade, facades[f, 1] * shade, facades[f, 2] * shade


@njit(cache=True, inline="always")
def _to_camera(qx, qy, qz, axes, out, i):
    """Row ``i`` of ``out``: the offset (qx, qy, qz) from the camera in (right, down, forward)
    (``axes`` as ``_ray``'s)."""
    fx, fy, fz, rx, ry, dx_, dy_, dz_ = axes
    out[i, 0] = qx * rx + qy * ry
    out[i, 1] = qx * dx_ + qy * dy_ + qz * dz_
    out[i, 2] = qx * fx + qy * fy + qz * fz


@njit(cache=True)
def _render_one(yaw, lens, pos, scene, palette, sigma, seed, out):
    """One photo at heading ``yaw`` into ``out = (rgb, depth, label)``; ``lens = (pitch,
    focal, width, height)`` (``render_views``)."""
    pitch, focal, width, height = lens
    walls, owner, heights, starts, xy, facade_of, world_index = scene
    rgb, depth, label = out
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    fx, fy, fz = cy * cp, sy * cp, -sp
    rx, ry = sy, -cy  # right = (sy, -cy, 0)
    dx_, dy_, dz_ = fy * 0.0 - fz * ry, fz * rx - fx * 0.0, fx * ry - fy * rx  # down = forward x right
    axes = (fx, fy, fz, rx, ry, dx_, dy_, dz_)
    px, py, pz = pos[0], pos[1], pos[2]
    hit = np.full((height, width), ROOF_HIT, np.int64)
    dirs = np.empty((height, width, 3))
    for v in range(height):  # ground or sky
        for u in range(width):
            ox, oy, oz = _ray(u, v, axes, focal, width, height)
            dirs[v, u, 0], dirs[v, u, 1], dirs[v, u, 2] = ox, oy, oz
            if oz < 0:
                depth[v, u], label[v, u] = -pz / oz, GROUND_LABEL
            else:
                depth[v, u], label[v, u] = np.inf, SKY_LABEL
    corners = np.empty((64, 3))
    for k in range(walls.shape[0]):
        ax, ay, bx, by = walls[k, 0], walls[k, 1], walls[k, 2], walls[k, 3]
        top = heights[owner[k]]
        if (ax - px) * (by - ay) - (ay - py) * (bx - ax) > 0.0:
            continue  # its back faces the camera: the footprint's near walls hide it (rings run CCW)
        for i in range(4):
            wx = ax if i == 0 or i == 3 else bx
            wy = ay if i == 0 or i == 3 else by
            wz = 0.0 if i < 2 else top
            _to_camera(wx - px, wy - py, wz - pz, axes, corners, i)
        u0, u1, v0, v1 = _bbox(corners, 4, focal, width, height)
        for v in range(v0, v1):
            for u in range(u0, u1):
                t = wall_distance(
                    dirs[v, u, 0], dirs[v, u, 1], dirs[v, u, 2], px, py, pz, ax, ay, bx, by, top, depth[v, u]
                )
                if t < np.inf:
                    depth[v, u], label[v, u], hit[v, u] = t, owner[k], k
    for b in range(heights.shape[0]):
        h = heights[b]
        if h >= pz:
            continue
        a0, a1 = starts[b], starts[b + 1]
        n = a1 - a0
        if n > corners.shape[0]:
            corners = np.empty((n, 3))
        for i in range(n):
            _to_camera(xy[a0 + i, 0] - px, xy[a0 + i, 1] - py, h - pz, axes, corners, i)
        u0, u1, v0, v1 = _bbox(corners, n, focal, width, height)
        for v in range(v0, v1):
            for u in range(u0, u1):
                ox, oy, oz = dirs[v, u, 0], dirs[v, u, 1], dirs[v, u, 2]
                if oz >= 0:
                    continue
                t = (h - pz) / oz
                if t < depth[v, u] and _inside(px + t * ox, py + t * oy, xy, a0, a1):
                    depth[v, u], label[v, u], hit[v, u] = t, b, ROOF_HIT
    for v in range(height):  # colour, then noise
        for u in range(width):
            kind = label[v, u]
            ox, oy, oz = dirs[v, u, 0], dirs[v, u, 1], dirs[v, u, 2]
            c0, c1, c2 = surface_colour(kind, hit[v, u], depth[v, u], ox, oy, oz, px, py, walls, facade_of, palette)
            base = (v * width + u) * 3
            if sigma > 0:
                c0 += sigma * _unit_noise(seed, base)
                c1 += sigma * _unit_noise(seed, base + 1)
                c2 += sigma * _unit_noise(seed, base + 2)
            rgb[v, u, 0] = np.uint8(min(255.0, max(0.0, math.floor(c0 + 0.5))))
            rgb[v, u, 1] = np.uint8(min(255.0, max(0.0, math.floor(c1 + 0.5))))
            rgb[v, u, 2] = np.uint8(min(255.0, max(0.0, math.floor(c2 + 0.5))))
            if kind >= 0:  # the packed building's index in the world
                label[v, u] = world_index[kind]


@njit(cache=True, parallel=True)
def render_views(yaws, lens, pos, scene, palette, sigma, seeds):
    """Photos from one position at several yaws: rgb (P, H, W, 3) uint8, depth (P, H, W) m
    along the ray, label (P, H, W): -2 sky, -1 ground, else the building's index in the world.

    Parameters
    ----------
    yaws : ndarray, shape (P,)
        The headings (rad).
    lens : tuple
        ``(pitch, focal, width, height)``: the camera's pitch (rad, down positive), focal
        length (pixels) and image size (pixels).
    pos : ndarray, shape (3,)
        The camera (x, y, z), m.
    scene : Scene
        The nearby buildings (``perception.synthetic.pack_buildings``).
    palette : Palette
        The colours and the sun.
    sigma : float
        Pixel noise (grey levels, RMS).
    seeds : ndarray of int, shape (P,)
        Each photo's noise seed.

    Returns
    -------
    rgb : ndarray, shape (P, H, W, 3)
        The photos (uint8).
    depth : ndarray, shape (P, H, W)
        Distance along each pixel's ray (m).
    label : ndarray of int, shape (P, H, W)
        What each pixel shows.
    """
    width, height = lens[2], lens[3]
    p = yaws.shape[0]
    rgb = np.empty((p, height, width, 3), np.uint8)
    depth = np.empty((p, height, width))
    label = np.empty((p, height, width), np.int64)
    for i in prange(p):
        _render_one(yaws[i], lens, pos, scene, palette, sigma, seeds[i], (rgb[i], depth[i], label[i]))
    return rgb, depth, label
