"""A pinhole camera on the UAV: image size, horizontal field of view, downward pitch, yaw.

Frames: world ENU (x east, y north, z up). The camera looks along its yaw (rad, CCW from
east) tilted ``pitch`` (rad) down; image u grows to the right, v downwards, the principal
point is the image centre and pixels are square. Pixel (u, v) means its centre at
(u + 0.5, v + 0.5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Camera:
    """Intrinsics (pixels) and mounting (radians)."""

    width: int = 640
    height: int = 480
    hfov: float = math.radians(90.0)
    pitch: float = math.radians(30.0)

    @classmethod
    def of_settings(cls, settings) -> Camera:
        """From a scenario's ``CameraSettings`` (degrees in the file, radians here).

        Parameters
        ----------
        settings : CameraSettings
            The scenario's camera block.

        Returns
        -------
        Camera
            The camera.
        """
        return cls(settings.width, settings.height, math.radians(settings.hfov_deg), math.radians(settings.pitch_deg))

    @property
    def focal(self) -> float:
        """Focal length in pixels."""
        return (self.width / 2.0) / math.tan(self.hfov / 2.0)

    def _basis(self, yaw: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World vectors of the camera's forward, right and image-down axes."""
        cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(self.pitch), math.sin(self.pitch)
        forward = np.array([cy * cp, sy * cp, -sp])
        right = np.array([sy, -cy, 0.0])
        down = np.cross(forward, right)  # image v axis
        return forward, right, down

    def rays(self, yaw: float, u=None, v=None) -> np.ndarray:
        """Unit world directions through pixel centres: all (H, W, 3), or at given (u, v) arrays.

        ``u`` and ``v`` may be fractional: 0.0 is a pixel's left / top edge.

        Parameters
        ----------
        yaw : float
            The camera's heading (rad, counter-clockwise from east).
        u, v : ndarray, optional
            Pixel coordinates (fractional); None: every pixel centre.

        Returns
        -------
        ndarray, shape (H, W, 3) or (K, 3)
            Unit directions (world frame, z up).
        """
        if u is None:
            v, u = np.mgrid[0 : self.height, 0 : self.width] + 0.5
        u, v = np.asarray(u, dtype=float), np.asarray(v, dtype=float)
        f, r, d = self._basis(yaw)
        x = (u - self.width / 2.0) / self.focal
        y = (v - self.height / 2.0) / self.focal
        dirs = f + x[..., None] * r + y[..., None] * d
        return dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)

    def project(self, points: np.ndarray, position, yaw: float) -> tuple[np.ndarray, np.ndarray]:
        """World points (K, 3) -> pixel coordinates (u, v) (K,) each; NaN behind the camera.

        Parameters
        ----------
        points : ndarray, shape (K, 3)
            World points (m).
        position : tuple of float
            The camera (x, y, z), m.
        yaw : float
            The camera's heading (rad, counter-clockwise from east).

        Returns
        -------
        u : ndarray, shape (K,)
            Pixel column coordinates (NaN behind the camera).
        v : ndarray, shape (K,)
            Pixel row coordinates (NaN behind the camera).
        """
        f, r, d = self._basis(yaw)
        rel = np.asarray(points, dtype=float) - np.asarray(position, dtype=float)
        z = rel @ f
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.where(z > 0, self.focal * (rel @ r) / z + self.width / 2.0, np.nan)
            v = np.where(z > 0, self.focal * (rel @ d) / z + self.height / 2.0, np.nan)
        return u, v

    def horizon_row(self) -> float:
        """Image row (fractional) of the horizon: rays above it never meet the ground.

        Returns
        -------
        float
            The row.
        """
        return self.height / 2.0 - self.focal * math.tan(self.pitch)


def ground_point(position, directions: np.ndarray) -> np.ndarray:
    """Where rays from ``position`` (x, y, z > 0) meet the ground z = 0: (..., 2), NaN if never.

    Parameters
    ----------
    position : tuple of float
        The camera (x, y, z), m.
    directions : ndarray, shape (..., 3)
        Unit ray directions.

    Returns
    -------
    ndarray, shape (..., 2)
        Ground points (m), NaN for rays that never meet it.
    """
    p = np.asarray(position, dtype=float)
    dz = directions[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(dz < 0, -p[2] / dz, np.nan)
    return p[:2] + t[..., None] * directions[..., :2]


MIN_CORNER_DEG = 60.0  # the sharpest obstacle corner assumed (rectangles have 90)


def corner_depth_share(alpha):
    """How deep, as a share of the shorter spoke's length, an obstacle corner can poke between
    two ground spokes ``alpha`` (rad) apart from beyond the shorter one's end: ``tan(alpha / 2)
    / tan(theta / 2)`` for a corner of interior angle ``theta >= MIN_CORNER_DEG`` (the symmetric
    corner whose sides pass the spokes' ends reaches deepest; a tilted one reaches less). Within
    that share less than the shorter spoke, the wedge between two spokes that both pass over
    ground holds no obstacle, on the assumption that an obstacle subtends more than the wedge
    (docs/ARCHITECTURE.md, "Perception: what one capture certifies").

    Parameters
    ----------
    alpha : float or ndarray
        The angle between the spokes (rad), below pi.

    Returns
    -------
    float or ndarray
        The share of the shorter spoke's length (at least 0).

    Examples
    --------
    >>> round(float(corner_depth_share(math.radians(1.0))), 5)
    0.01512
    """
    return np.tan(np.abs(alpha) / 2) / math.tan(math.radians(MIN_CORNER_DEG) / 2)
