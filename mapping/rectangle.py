"""A rotated rectangle, the paper's obstacle model (section IV-A)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mapping.codec import Codec, json_field


def radians_of_degrees(deg: float) -> float:
    """``deg`` in radians, reduced exactly to (-360, 360) degrees first: ``math.radians`` of a
    huge angle (1e16 degrees) rounds to a different direction than the one written, and the
    rectangle drawn would not be the one in the file (``math.fmod`` is exact for floats).

    Parameters
    ----------
    deg : float
        An angle (degrees), any size.

    Returns
    -------
    float
        The same direction in radians, in (-2 pi, 2 pi).
    """
    return math.radians(math.fmod(float(deg), 360.0))


@dataclass(frozen=True)
class Rectangle(Codec):
    """A rectangle in the local ENU frame.

    Parameters
    ----------
    center : tuple of float
        (x, y) of the centre, metres.
    width : float
        Extent along the rectangle's own x axis, metres (> 0).
    length : float
        Extent along the rectangle's own y axis, metres (> 0).
    angle : float
        Rotation of the own x axis, radians, counter-clockwise from east.

    Its JSON form (``to_dict``, no validation: see ``mapping.world_file``) is the world
    file's: ``{"center", "width", "length", "angle_deg"}``.
    """

    center: tuple[float, float]
    width: float
    length: float
    angle: float = json_field(key="angle_deg", encode=math.degrees, decode=radians_of_degrees, default=0.0)

    def corners(self) -> np.ndarray:
        """The four corners, (4, 2), counter-clockwise.

        Returns
        -------
        ndarray, shape (4, 2)
            The corners (m).
        """
        c, s = math.cos(self.angle), math.sin(self.angle)
        hw, hl = self.width / 2.0, self.length / 2.0
        local = np.array([[-hw, -hl], [hw, -hl], [hw, hl], [-hw, hl]])
        rot = np.array([[c, -s], [s, c]])
        return local @ rot.T + np.asarray(self.center, dtype=float)

    def sides(self) -> np.ndarray:
        """The four sides as (4, 4) rows ``x1, y1, x2, y2`` (paper: C_i D_i).

        Returns
        -------
        ndarray, shape (4, 4)
            The sides (m).
        """
        p = self.corners()
        return np.hstack([p, np.roll(p, -1, axis=0)])
