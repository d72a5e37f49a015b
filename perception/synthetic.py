"""Synthetic photos of a `World` from the UAV: sky, textured ground, shaded facades, noise.

Rendering is ray casting, one ray per pixel centre: against the ground plane, every wall
(vertical quads of the footprints) and every roof lower than the camera. ``render`` and
``capture`` use ``perception.raster`` (each face tests only the pixels its image can cover,
the photos of a capture in parallel); ``ray_cast`` is the plain reference (every pixel
against every face), kept to test the fast one against and to time it by. Buildings farther
than ``max_range`` (horizon + 50 m by default) are left out: nothing the extractor
certifies lies beyond the horizon, so they cannot matter.

The palette (RGB), chosen so that only the ground is green:

- ground: grass green (80, 140, 60) in 2 m tiles of +-15 % brightness;
- sky: light blue (150, 195, 235) fading to (205, 225, 245) upwards;
- facades: one of red (185, 60, 50), orange (205, 125, 40), blue (60, 85, 175),
  purple (125, 60, 145), light grey (200, 200, 205), dark grey (95, 95, 100), shaded by
  the wall's angle to the sun; roofs: dark brown (110, 80, 60).

A depth image (distance along the ray, m) and a label image (``SKY_LABEL`` -2, ``GROUND_LABEL`` -1, else the
building index) come out too, for evaluation only: the extractor never reads them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavplan.mapping.errors import InputError
from uavplan.mapping.jit import njit, prange
from uavplan.mapping.world import World
from uavplan.perception.camera import Camera
from uavplan.perception.raster import (
    GROUND_LABEL,
    ROOF_HIT,
    SKY_LABEL,
    Palette,
    Scene,
    _inside,
    render_views,
    surface_colour,
    wall_distance,
)

FACADES = np.array(
    [[185, 60, 50], [205, 125, 40], [60, 85, 175], [125, 60, 145], [200, 200, 205], [95, 95, 100]], float
)
ROOF = np.array([110.0, 80.0, 60.0])
GROUND = np.array([80.0, 140.0, 60.0])
SKY_LOW, SKY_HIGH = np.array([150.0, 195.0, 235.0]), np.array([205.0, 225.0, 245.0])
SUN = (math.cos(0.6), math.sin(0.6))
PALETTE = Palette(FACADES, ROOF, GROUND, SKY_LOW, SKY_HIGH, *SUN)


@dataclass(frozen=True)
class Photo:
    """One image and the pose it was taken from (position m, yaw rad)."""

    rgb: np.ndarray  # (H, W, 3) uint8
    position: tuple[float, float, float]
    yaw: float
    depth: np.ndarray | None = None  # (H, W) m, evaluation only
    label: np.ndarray | None = None  # (H, W) int, evaluation only


def pack_buildings(world: World, center, max_range: float):
    """Walls (M, 4), wall owner (M,), heights (B,), roof rings CSR (start, xy) of nearby buildings.

    Every wall has its building on its left: the exterior runs counter-clockwise, a courtyard
    clockwise. A roof's ring is the exterior, then each courtyard joined to the exterior's first
    corner by a bridge walked there and back, so the even-odd test inside it (``raster._inside``)
    counts a bridge twice, which is not at all: a point in a courtyard is off the roof.

    Parameters
    ----------
    world : World
        The town's ground truth: buildings (footprint, height), m.
    center : tuple of float
        The camera's ground position (m).
    max_range : float
        The camera's range (m): nothing farther is rendered.

    Returns
    -------
    walls, owner, heights, starts, xy : ndarray
        The packed buildings (see ``raster.render_views``).
    index : ndarray of int
        Each packed building's index in the whole town (``World.town_ids``).
    """
    walls, owner, heights, starts, xy = [], [], [], [0], []
    near = world.near(center, max_range)
    for k, i in enumerate(near):
        b = world.buildings[i]
        ring = b.outline()
        for wall_ring in (ring, *b.holes()):
            walls.append(np.hstack([wall_ring, np.roll(wall_ring, -1, axis=0)]))
            owner.append(np.full(len(wall_ring), k))
        roof = [ring, ring[:1]] if b.holes() else [ring]
        for hole in b.holes():
            roof += [hole, hole[:1], ring[:1]]
        roof_ring = np.vstack(roof)
        heights.append(b.height)
        xy.append(roof_ring)
        starts.append(starts[-1] + len(roof_ring))
    if not heights:
        return (
            np.zeros((0, 4)),
            np.zeros(0, np.int64),
            np.zeros(0),
            np.zeros(1, np.int64),
            np.zeros((0, 2)),
            np.zeros(0, np.int64),
        )
    return (
        np.vstack(walls),
        np.concatenate(owner).astype(np.int64),
        np.array(heights),
        np.array(starts, np.int64),
        np.vstack(xy),
        world.town_ids()[near],
    )


@njit(cache=True, parallel=True)
def _ray_cast_kernel(dirs, pos, scene, palette):
    """Every pixel's ray (``dirs``, (H, W, 3)) from ``pos`` against every wall and roof of
    ``scene`` (``Scene``), coloured by ``palette``: rgb (before noise), depth (m), label."""
    walls, owner, heights, starts, xy, facade_of, world_index = scene
    h, w = dirs.shape[0], dirs.shape[1]
    rgb = np.empty((h, w, 3))
    depth = np.full((h, w), np.inf)
    label = np.full((h, w), SKY_LABEL, np.int64)
    px, py, pz = pos[0], pos[1], pos[2]
    for r in prange(h):
        for c in range(w):
            dx, dy, dz = dirs[r, c, 0], dirs[r, c, 1], dirs[r, c, 2]
            best, kind, hit = np.inf, SKY_LABEL, ROOF_HIT
            if dz < 0:
                best, kind = -pz / dz, GROUND_LABEL
            for k in range(walls.shape[0]):
                t = wall_distance(
                    dx, dy, dz, px, py, pz, walls[k, 0], walls[k, 1], walls[k, 2], walls[k, 3], heights[owner[k]], best
                )
                if t < np.inf:
                    best, kind, hit = t, owner[k], k
            if dz < 0:
                for b in range(heights.shape[0]):
                    if heights[b] < pz:
                        t = (heights[b] - pz) / dz
                        if t < best and _inside(px + t * dx, py + t * dy, xy, starts[b], starts[b + 1]):
                            best, kind, hit = t, b, ROOF_HIT
            depth[r, c] = best
            label[r, c] = world_index[kind] if kind >= 0 else kind  # the building's index in the world
            rgb[r, c, 0], rgb[r, c, 1], rgb[r, c, 2] = surface_colour(
                kind, hit, best, dx, dy, dz, px, py, walls, facade_of, palette
            )
    return rgb, depth, label


def _scene(world: World, pos, max_range: float) -> Scene:
    """What both renderers take: the packed nearby buildings (``pack_buildings``) with each
    building's facade colour, picked by its index in the whole town."""
    walls, owner, heights, starts, xy, index = pack_buildings(world, pos[:2], max_range)
    return Scene(walls, owner, heights, starts, xy, (index % len(FACADES)).astype(np.int64), index)


def ray_cast(world: World, position, yaw: float, camera: Camera, max_range: float = 200.0) -> Photo:
    """The reference renderer, without noise: every pixel's ray against every face.

    Parameters
    ----------
    world : World
        The town's ground truth: buildings (footprint, height), m.
    position : tuple of float
        The camera (x, y, z), m.
    yaw : float
        The camera's heading (rad, counter-clockwise from east).
    camera : Camera
        The camera's intrinsics and mounting.
    max_range : float
        The camera's range (m): nothing farther is rendered.

    Returns
    -------
    Photo
        The photo, with depth and labels.
    """
    pos = np.asarray(position, dtype=float)
    rgb, depth, label = _ray_cast_kernel(camera.rays(yaw), pos, _scene(world, pos, max_range), PALETTE)
    return Photo(
        np.clip(np.rint(rgb), 0, 255).astype(np.uint8),
        (float(pos[0]), float(pos[1]), float(pos[2])),
        float(yaw),
        depth,
        label,
    )


def render_all(
    world: World, position, yaws, camera: Camera, *, pixel_sigma: float = 4.0, seeds=None, max_range: float = 200.0
) -> list[Photo]:
    """The photos the camera takes at ``position`` (x, y, z m) looking along each of ``yaws``
    (rad); photo k's noise is seeded by ``seeds[k]`` (default k).

    Parameters
    ----------
    world : World
        The town's ground truth: buildings (footprint, height), m.
    position : tuple of float
        The camera (x, y, z), m.
    yaws : sequence of float
        The headings (rad).
    camera : Camera
        The camera's intrinsics and mounting.
    pixel_sigma : float
        Pixel noise (grey levels, RMS).
    seeds : sequence of int, optional
        Each photo's noise seed.
    max_range : float
        The camera's range (m): nothing farther is rendered.

    Returns
    -------
    list of Photo
        The photos, with depth and labels.
    """
    pos = np.asarray(position, dtype=float)
    yaws = np.asarray(yaws, dtype=float).reshape(-1)
    seeds = np.arange(len(yaws), dtype=np.int64) if seeds is None else np.asarray(seeds, dtype=np.int64)
    lens = (float(camera.pitch), float(camera.focal), int(camera.width), int(camera.height))
    scene = _scene(world, pos, max_range)
    rgb, depth, label = render_views(yaws, lens, pos, scene, PALETTE, float(pixel_sigma), seeds)
    return [
        Photo(rgb[k], (float(pos[0]), float(pos[1]), float(pos[2])), float(yaws[k]), depth[k], label[k])
        for k in range(len(yaws))
    ]


def render(
    world: World,
    position,
    yaw: float,
    camera: Camera,
    *,
    pixel_sigma: float = 4.0,
    seed: int = 0,
    max_range: float = 200.0,
) -> Photo:
    """The photo the camera takes at ``position`` (x, y, z m) looking along ``yaw`` (rad).

    Parameters
    ----------
    world : World
        The town's ground truth: buildings (footprint, height), m.
    position : tuple of float
        The camera (x, y, z), m.
    yaw : float
        The camera's heading (rad, counter-clockwise from east).
    camera : Camera
        The camera's intrinsics and mounting.
    pixel_sigma : float
        Pixel noise (grey levels, RMS).
    seed : int
        The random seed (nothing else random is read).
    max_range : float
        The camera's range (m): nothing farther is rendered.

    Returns
    -------
    Photo
        The photo, with depth and labels.
    """
    return render_all(world, position, [yaw], camera, pixel_sigma=pixel_sigma, seeds=[seed], max_range=max_range)[0]


def capture(
    world: World,
    xy,
    altitude: float,
    camera: Camera,
    photos: int = 8,
    *,
    pixel_sigma: float = 4.0,
    seed: int = 0,
    max_range: float = 200.0,
    first_yaw: float = 0.0,
) -> list[Photo]:
    """Rotate in place (paper step 2): ``photos`` images at equal yaw steps covering 360 degrees,
    the first along ``first_yaw`` (rad, CCW from east).

    Parameters
    ----------
    world : World
        The town's ground truth: buildings (footprint, height), m.
    xy : tuple of float
        The UAV's position (x, y), m.
    altitude : float
        Flight altitude (m above the ground).
    camera : Camera
        The camera's intrinsics and mounting.
    photos : int
        How many photos.
    pixel_sigma : float
        Pixel noise (grey levels, RMS).
    seed : int
        The random seed (nothing else random is read).
    max_range : float
        The camera's range (m): nothing farther is rendered.
    first_yaw : float
        The first photo's heading (rad).

    Returns
    -------
    list of Photo
        The photos.

    Raises
    ------
    InputError
        The pose is not finite, or lies inside a building at least as tall as the altitude.
    """
    pos = (float(xy[0]), float(xy[1]), float(altitude))
    if not all(math.isfinite(v) for v in pos) or altitude <= 0:
        raise InputError(f"must be finite with altitude > 0, got {pos}", None, "pose")
    inside = world.building_at(pos[:2])
    if inside is not None and world.buildings[inside].height >= altitude:
        raise InputError(
            f"({pos[0]:.2f}, {pos[1]:.2f}) at {altitude:g} m is inside buildings[{world.town_ids()[inside]}] "
            f"({world.buildings[inside].height:g} m tall)",
            None,
            "pose",
        )
    yaws = [first_yaw + 2 * math.pi * k / photos for k in range(photos)]
    return render_all(
        world,
        pos,
        yaws,
        camera,
        pixel_sigma=pixel_sigma,
        seeds=[(seed * 1000 + k) % 2**63 for k in range(photos)],  # photo k's seed, kept 64-bit
        max_range=max_range,
    )
