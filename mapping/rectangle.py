"""A rotated rectangle, the paper's obstacle model (section IV-A)."""

from __future__ import annotations

import math

import numpy as np

from uavplan.mapping.codec import Codec, json_dataclass, json_field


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


@json_dataclass(frozen=True)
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
        return corners_of((self,))[0]

    def sides(self) -> np.ndarray:
        """The four sides as (4, 4) rows ``x1, y1, x2, y2`` (paper: C_i D_i).

        Returns
        -------
        ndarray, shape (4, 4)
            The sides (m).
        """
        return sides_of((self,))


_SIGN_X = np.array([-1.0, 1.0, 1.0, -1.0])  # the corners' own x and y, in halves, counter-clockwise
_SIGN_Y = np.array([-1.0, -1.0, 1.0, 1.0])


def corners_of(rectangles) -> np.ndarray:
    """The four corners of every rectangle at once, (N, 4, 2), counter-clockwise: one numpy
    pass instead of a call per rectangle (10^5 rectangles of a map in tens of milliseconds).

    Parameters
    ----------
    rectangles : sequence of Rectangle
        The rectangles.

    Returns
    -------
    ndarray, shape (N, 4, 2)
        Their corners (m).
    """
    if len(rectangles) == 0:
        return np.zeros((0, 4, 2))
    table = np.array([(r.center[0], r.center[1], r.width, r.length, r.angle) for r in rectangles], dtype=float)
    cx, cy, w, length, a = table.T
    c, s = np.cos(a)[:, None], np.sin(a)[:, None]
    lx, ly = _SIGN_X * (w / 2.0)[:, None], _SIGN_Y * (length / 2.0)[:, None]
    return np.stack([lx * c - ly * s + cx[:, None], lx * s + ly * c + cy[:, None]], axis=2)


def sides_of(rectangles) -> np.ndarray:
    """The four sides of every rectangle, (4 N, 4) rows ``x1, y1, x2, y2``, rectangle by rectangle.

    Parameters
    ----------
    rectangles : sequence of Rectangle
        The rectangles.

    Returns
    -------
    ndarray, shape (4 N, 4)
        Their sides (m), in the order of ``Rectangle.sides``.
    """
    p = corners_of(rectangles)
    return np.concatenate([p, np.roll(p, -1, axis=1)], axis=2).reshape(-1, 4)
