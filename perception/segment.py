"""Ground or not, per pixel (OpenCV): the only class the extractor trusts is "ground".

A pixel is ground when its hue is grass green and it is saturated and bright enough (see the
palette in ``perception.synthetic``): the palette's nearest other colour is 74 degrees of hue
away and sensor noise moves a pixel's hue by a few degrees, so each pixel is judged on its own
(no blur by default: a blur would smear facade into ground and cost erosion). Everything
uncertain (grey, dark, washed out, any other hue) counts as obstacle: errors only ever shrink
the certified free space.

A pixel can still straddle two surfaces. Across a wall's foot (ground below, facade above)
the extractor ends the ray at the pixel's lower edge, so only the ground part counts; across a
wall's vertical edge (ground beside facade) nothing would, so the mask is eroded sideways by
``erode_px`` columns: a ground pixel needs ground beside it (docs/ARCHITECTURE.md). One false
ground pixel would clear a whole ray.
"""

from __future__ import annotations

import cv2
import numpy as np

from uavplan.mapping.errors import InputError
from uavplan.mapping.jit import njit

HUE_RANGE = (40, 65)  # OpenCV hue (0-180): 80-130 degrees; grass is 105, the nearest other colour
#                        (orange facades) 31 and the sky 208
MIN_SATURATION = 80
MIN_VALUE = 50


def check_image(rgb, name: str = "image", shape: tuple[int, int] | None = None) -> np.ndarray:
    """An (H, W, 3) uint8 image, not empty, not blank; else an InputError naming it.

    Parameters
    ----------
    rgb : object
        The image to check.
    name : str
        Its name in the message.
    shape : tuple of int, optional
        The (H, W) it must have.

    Returns
    -------
    ndarray, shape (H, W, 3)
        The image.

    Raises
    ------
    InputError
        Not an (H, W, 3) uint8 array, empty, blank, or of another shape.
    """
    a = np.asarray(rgb)
    if a.ndim != 3 or a.shape[2] != 3 or a.size == 0:
        raise InputError(f"expected an (H, W, 3) RGB image, got shape {a.shape}", None, name)
    if shape is not None and a.shape[:2] != shape:
        raise InputError(
            f"expected {shape[0]} x {shape[1]} pixels (the camera's), got {a.shape[0]} x {a.shape[1]}", None, name
        )
    if a.dtype != np.uint8:
        raise InputError(f"expected 8-bit pixels, got {a.dtype}", None, name)
    if int(a.max()) == int(a.min()):
        raise InputError(f"blank image (every pixel {int(a.max())})", None, name)
    return a


def hsv_image(rgb: np.ndarray) -> np.ndarray:
    """The photo in OpenCV's HSV (H 0-180, S and V 0-255, uint8), which both the ground and the
    facade masks read: converted once per photo, handed to both.

    Parameters
    ----------
    rgb : ndarray, shape (H, W, 3)
        An RGB photo, uint8.

    Returns
    -------
    ndarray, shape (H, W, 3)
        Its HSV.
    """
    return cv2.cvtColor(check_image(rgb), cv2.COLOR_RGB2HSV)


def ground_mask(
    rgb: np.ndarray, *, blur_px: int = 0, erode_px: int = 1, erode_rows_px: int = 0, hsv: np.ndarray | None = None
) -> np.ndarray:
    """Boolean (H, W): pixels certainly showing the ground, eroded by ``erode_px`` columns
    and ``erode_rows_px`` rows each side (outside the frame counts as not ground).

    Parameters
    ----------
    rgb : ndarray, shape (H, W, 3)
        An RGB photo, uint8.
    blur_px : int
        Median blur before classifying (pixels; 0: none).
    erode_px : int
        Columns eroded each side.
    erode_rows_px : int
        Rows eroded each side.
    hsv : ndarray, optional
        ``hsv_image(rgb)``, when already made (used only without blur).

    Returns
    -------
    ndarray of bool, shape (H, W)
        The mask.
    """
    if blur_px > 1:
        hsv = cv2.cvtColor(cv2.GaussianBlur(check_image(rgb), (blur_px | 1, blur_px | 1), 0), cv2.COLOR_RGB2HSV)
    elif hsv is None:
        hsv = hsv_image(rgb)
    mask = cv2.inRange(hsv, (HUE_RANGE[0], MIN_SATURATION, MIN_VALUE), (HUE_RANGE[1], 255, 255))
    if erode_px > 0 or erode_rows_px > 0:
        # outside the frame is unknown, so not ground: OpenCV's default border would keep the edges
        mask = cv2.erode(
            mask,
            np.ones((2 * erode_rows_px + 1, 2 * erode_px + 1), np.uint8),
            borderType=cv2.BORDER_CONSTANT,
            borderValue=0,
        )
    return mask > 0


ROOF_RGB = (110, 80, 60)  # the synthetic town's roofs (perception.synthetic)
ROOF_DISTANCE = 38.0  # RGB distance counted as "could be a roof": generous, it only withholds evidence
# ... and the chromaticity (rgb / (r + g + b)) within this of the roof's: the roof is brown, so a
# grey or orange facade in the shade, as dark as a roof, is not taken for one (it was: the dark
# grey facade lit at 0.85 fell within 38 of the roof for 41 % of its pixels, and a wall of it gave
# no evidence at all). Roof pixels under 4 grey levels of noise: 1e-6 beyond 0.085 (measured)
ROOF_CHROMA = 0.09
GROUND_LIKE_HUE = (30, 85)  # wider than HUE_RANGE: anything that could be grass is not a certain facade


def roof_or_sky_mask(rgb: np.ndarray) -> np.ndarray:
    """Boolean (H, W): pixels that could show a roof or the sky (raw pixels, no blur).

    Used by ``perception.evidence``: a roof seen means a low building (the UAV sees it from
    above), the sky means nothing stands there; either withholds evidence of a wall.

    Parameters
    ----------
    rgb : ndarray, shape (H, W, 3)
        An RGB photo, uint8.

    Returns
    -------
    ndarray of bool, shape (H, W)
        The mask.
    """
    return _roof_or_sky(check_image(rgb), np.array(ROOF_RGB, np.int64), ROOF_DISTANCE**2, ROOF_CHROMA**2)


@njit(cache=True)
def _roof_or_sky(rgb, roof, limit, chroma_limit):
    h, w = rgb.shape[0], rgb.shape[1]
    out = np.empty((h, w), np.bool_)
    roof_total = float(roof[0] + roof[1] + roof[2])
    for v in range(h):
        for u in range(w):
            r, g, b = np.int64(rgb[v, u, 0]), np.int64(rgb[v, u, 1]), np.int64(rgb[v, u, 2])
            d = (r - roof[0]) ** 2 + (g - roof[1]) ** 2 + (b - roof[2]) ** 2
            roof_like = False
            if d <= limit:
                total = max(float(r + g + b), 1.0)
                dc = (
                    (r / total - roof[0] / roof_total) ** 2
                    + (g / total - roof[1] / roof_total) ** 2
                    + (b / total - roof[2] / roof_total) ** 2
                )
                roof_like = dc <= chroma_limit
            out[v, u] = roof_like or (b >= 200 and b - r >= 25)
    return out


def facade_mask(rgb: np.ndarray, roof_or_sky: np.ndarray | None = None, hsv: np.ndarray | None = None) -> np.ndarray:
    """Boolean (H, W): pixels that certainly show a facade: not ground-like, not roof or sky
    (``roof_or_sky``: that mask, if already at hand).

    Parameters
    ----------
    rgb : ndarray, shape (H, W, 3)
        An RGB photo, uint8.
    roof_or_sky : ndarray of bool, optional
        ``roof_or_sky_mask(rgb)``, when already computed.
    hsv : ndarray, optional
        ``hsv_image(rgb)``, when already made.

    Returns
    -------
    ndarray of bool, shape (H, W)
        The mask.
    """
    a = check_image(rgb)
    hsv = hsv_image(a) if hsv is None else hsv
    ground_like = cv2.inRange(hsv, (GROUND_LIKE_HUE[0], 60, 30), (GROUND_LIKE_HUE[1], 255, 255)) > 0
    return ~ground_like & ~(roof_or_sky_mask(a) if roof_or_sky is None else roof_or_sky)
