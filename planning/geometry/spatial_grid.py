"""A uniform grid over the plane that lists which items (sides, points) touch each cell.

Stored compressed (CSR): the items of cell ``k = iy * nx + ix`` are
``items[start[k]:start[k + 1]]``. Sides are registered in every cell their bounding box grown
by ``rho`` overlaps, so any point within rho of a side finds that side in its own cell: walking
the cells a candidate edge crosses finds every side that could make it inadmissible.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.planning.compiled import LEAF

MAX_CELLS = 4_000_000


class GridGeometry(NamedTuple):
    """Origin (m), cell size (m) and the number of cells along x and y. A named tuple, so that
    compiled kernels take it as one argument (``grid.x0``) and Python code alike."""

    x0: float
    y0: float
    cell: float
    nx: int
    ny: int

    @classmethod
    def covering(cls, xmin: float, ymin: float, xmax: float, ymax: float, n_items: int) -> GridGeometry:
        """A grid over the box with about one cell per nine items (its cost does not grow with area).

        The sweeps pay per cell, so fewer cells are cheaper until a cell holds too many items
        to pass over; one per nine was the best of the densities tried (docs/benchmarks.md,
        "Speed").

        Parameters
        ----------
        xmin, ymin, xmax, ymax : float
            The box to cover (m).
        n_items : int
            How many items the grid will index.

        Returns
        -------
        GridGeometry
            Origin, cell size (m) and shape.
        """
        w, h = max(xmax - xmin, 1e-6), max(ymax - ymin, 1e-6)
        cell = max(3.0 * math.sqrt(w * h / max(n_items, 1)), 1e-3 * max(w, h))
        cell = max(cell, math.sqrt(w * h / MAX_CELLS))
        nx, ny = int(w // cell) + 1, int(h // cell) + 1
        return cls(xmin, ymin, cell, nx, ny)


def segment_boxes(segments: np.ndarray, grow: float = 0.0) -> np.ndarray:
    """Each side's bounding box grown by ``grow`` (m), rows ``xmin, ymin, xmax, ymax``.

    Parameters
    ----------
    segments : ndarray, shape (S, 4)
        Sides, rows ``x1, y1, x2, y2`` (m).
    grow : float
        How far past each side its box reaches (m).

    Returns
    -------
    ndarray, shape (S, 4)
        The boxes (m).
    """
    s = np.asarray(segments, dtype=float).reshape(-1, 4)
    return np.column_stack(
        [
            np.minimum(s[:, 0], s[:, 2]) - grow,
            np.minimum(s[:, 1], s[:, 3]) - grow,
            np.maximum(s[:, 0], s[:, 2]) + grow,
            np.maximum(s[:, 1], s[:, 3]) + grow,
        ]
    )


def range_boxes(segments: np.ndarray, first: np.ndarray, end: np.ndarray) -> np.ndarray:
    """The bounding box of each run of sides ``first[k] .. end[k] - 1`` (every run non-empty;
    runs may overlap or leave gaps), rows ``xmin, ymin, xmax, ymax``, in one numpy pass.

    Parameters
    ----------
    segments : ndarray, shape (S, 4)
        Sides, rows ``x1, y1, x2, y2`` (m).
    first, end : ndarray of int, shape (K,)
        Each run's first side and one past its last.

    Returns
    -------
    ndarray, shape (K, 4)
        The boxes (m).
    """
    boxes = np.vstack([segment_boxes(segments), np.zeros((1, 4))])  # a row past the last: end may be S
    pairs = np.column_stack([first, end]).ravel()  # reduceat reduces [first, end) at the even places
    lo = np.minimum.reduceat(boxes[:, :2], pairs)[::2]
    hi = np.maximum.reduceat(boxes[:, 2:], pairs)[::2]
    return np.hstack([lo, hi])


@njit(cache=True)
def cell_of_point(px, py, x0, y0, cell, nx, ny):
    """The flat index of the cell holding (px, py), or -1 when the point is outside the grid.

    Parameters
    ----------
    px, py : float
        The point (m).
    x0, y0 : float
        The grid's lower-left corner (m).
    cell : float
        The grid's cell size (m).
    nx, ny : int
        The grid's columns and rows.

    Returns
    -------
    int
        ``iy * nx + ix``, or -1.
    """
    ix = int(math.floor((px - x0) / cell))
    iy = int(math.floor((py - y0) / cell))
    if ix < 0 or iy < 0 or ix >= nx or iy >= ny:
        return -1
    return iy * nx + ix


@njit(**LEAF)
def items_in_box(xlo, ylo, xhi, yhi, index, stamp, stamp_id, out):
    """Write into ``out`` each item listed in a cell the box meets, once; returns how many.

    Parameters
    ----------
    xlo, ylo, xhi, yhi : float
        The box (m).
    index : CellIndex
        The grid and its item lists.
    stamp : ndarray of int
        One mark per item, reused across calls.
    stamp_id : int
        A value not yet in ``stamp``.
    out : ndarray of int
        Room for every item.

    Returns
    -------
    int
        The items written to ``out[:count]``.
    """
    (x0, y0, cell, nx, ny), start, items = index
    i0 = max(int(math.floor((xlo - x0) / cell)), 0)
    i1 = min(int(math.floor((xhi - x0) / cell)), nx - 1)
    j0 = max(int(math.floor((ylo - y0) / cell)), 0)
    j1 = min(int(math.floor((yhi - y0) / cell)), ny - 1)
    count = 0
    for j in range(j0, j1 + 1):
        for i in range(i0, i1 + 1):
            k = j * nx + i
            for q in range(start[k], start[k + 1]):
                e = items[q]
                if stamp[e] != stamp_id:
                    stamp[e] = stamp_id
                    out[count] = e
                    count += 1
    return count


@njit(cache=True)
def build_cells(boxes, x0, y0, cell, nx, ny):
    """CSR lists of the items whose box ``(xmin, ymin, xmax, ymax)`` overlaps each cell.

    Parameters
    ----------
    boxes : ndarray, shape (K, 4)
        Item boxes ``xmin, ymin, xmax, ymax`` (m).
    x0, y0 : float
        The grid's lower-left corner (m).
    cell : float
        The grid's cell size (m).
    nx, ny : int
        The grid's columns and rows.

    Returns
    -------
    start, items : ndarray of int
        CSR lists: cell ``c`` holds ``items[start[c]:start[c + 1]]``.
    """
    m = boxes.shape[0]
    lo = np.empty((m, 2), np.int64)
    hi = np.empty((m, 2), np.int64)
    counts = np.zeros(nx * ny + 1, np.int64)
    for i in range(m):
        ix0 = min(max(int(math.floor((boxes[i, 0] - x0) / cell)), 0), nx - 1)
        iy0 = min(max(int(math.floor((boxes[i, 1] - y0) / cell)), 0), ny - 1)
        ix1 = min(max(int(math.floor((boxes[i, 2] - x0) / cell)), 0), nx - 1)
        iy1 = min(max(int(math.floor((boxes[i, 3] - y0) / cell)), 0), ny - 1)
        lo[i, 0], lo[i, 1], hi[i, 0], hi[i, 1] = ix0, iy0, ix1, iy1
        for iy in range(iy0, iy1 + 1):
            for ix in range(ix0, ix1 + 1):
                counts[iy * nx + ix + 1] += 1
    start = np.cumsum(counts)
    fill = start[:-1].copy()
    items = np.empty(start[-1], np.int64)
    for i in range(m):
        for iy in range(lo[i, 1], hi[i, 1] + 1):
            for ix in range(lo[i, 0], hi[i, 0] + 1):
                k = iy * nx + ix
                items[fill[k]] = i
                fill[k] += 1
    return start, items


class CellIndex(NamedTuple):
    """A grid and the CSR item lists of its cells (a named tuple: one kernel argument)."""

    geometry: GridGeometry
    start: np.ndarray
    items: np.ndarray

    @classmethod
    def of_boxes(cls, geometry: GridGeometry, boxes: np.ndarray) -> CellIndex:
        """Index items by their boxes ``(xmin, ymin, xmax, ymax)``: each listed in every cell it overlaps.

        Parameters
        ----------
        geometry : GridGeometry
            The grid.
        boxes : ndarray, shape (K, 4)
            The boxes (m).

        Returns
        -------
        CellIndex
            The grid and its lists.
        """
        start, items = build_cells(np.ascontiguousarray(boxes, dtype=np.float64), *geometry)
        return cls(geometry, start, items)

    @classmethod
    def of_segments(cls, geometry: GridGeometry, segments: np.ndarray, grow: float) -> CellIndex:
        """Index sides by their bounding box grown by ``grow`` (m) on every side.

        Parameters
        ----------
        geometry : GridGeometry
            The grid.
        segments : ndarray, shape (S, 4)
            Obstacle sides, rows ``x1, y1, x2, y2`` (m).
        grow : float
            How far past each side its box reaches (m).

        Returns
        -------
        CellIndex
            The grid and its lists.
        """
        return cls.of_boxes(geometry, segment_boxes(segments, grow))

    @classmethod
    def of_points(cls, geometry: GridGeometry, points: np.ndarray) -> CellIndex:
        """Index points: each listed in the cell that holds it.

        Parameters
        ----------
        geometry : GridGeometry
            The grid.
        points : ndarray, shape (K, 2)
            Points (m).

        Returns
        -------
        CellIndex
            The grid and its lists.
        """
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return cls.of_boxes(geometry, np.hstack([p, p]))


SUB_TARGET = 16.0  # vertices a sub-cell should hold on average (SubCellIndex.subdivision)
SUB_MAX = 8  # at most this many sub-cells along a cell's side


@njit(cache=True)
def build_sub_cells(points, x0, y0, cell, nx, ny, f):
    """CSR lists of points by sub-cell: cell ``k`` is split into ``f x f`` sub-cells numbered
    ``k * f * f + b * f + a`` (a along x, b along y), so that a cell's sub-cells are
    consecutive. A point's cell is found as ``build_cells`` finds it (clamped into the grid),
    and its sub-cell within that cell (clamped too): a point is never listed under a cell that
    does not hold it.

    Parameters
    ----------
    points : ndarray, shape (K, 2)
        Points (m).
    x0, y0 : float
        The grid's lower-left corner (m).
    cell : float
        The grid's cell size (m).
    nx, ny : int
        The grid's columns and rows.
    f : int
        Sub-cells along a cell's side.

    Returns
    -------
    start, items : ndarray of int
        CSR lists: sub-cell ``c`` holds ``items[start[c]:start[c + 1]]``.
    """
    m = points.shape[0]
    sub = cell / f
    where = np.empty(m, np.int64)
    counts = np.zeros(nx * ny * f * f + 1, np.int64)
    for i in range(m):
        ix = min(max(int(math.floor((points[i, 0] - x0) / cell)), 0), nx - 1)
        iy = min(max(int(math.floor((points[i, 1] - y0) / cell)), 0), ny - 1)
        a = min(max(int(math.floor((points[i, 0] - x0 - ix * cell) / sub)), 0), f - 1)
        b = min(max(int(math.floor((points[i, 1] - y0 - iy * cell) / sub)), 0), f - 1)
        where[i] = (iy * nx + ix) * f * f + b * f + a
        counts[where[i] + 1] += 1
    start = np.cumsum(counts)
    fill = start[:-1].copy()
    items = np.empty(m, np.int64)
    for i in range(m):
        items[fill[where[i]]] = i
        fill[where[i]] += 1
    return start, items


class SubCellIndex(NamedTuple):
    """Points by sub-cell of a grid (``build_sub_cells``): ``f x f`` sub-cells per cell, so that
    a search looking at a cell can pass over the parts of it that are hidden (a dense ring puts
    hundreds of vertices in one cell of the side grid, a few dozen of them visible). A named
    tuple: one kernel argument."""

    geometry: GridGeometry
    f: int
    start: np.ndarray
    items: np.ndarray

    @staticmethod
    def subdivision(geometry: GridGeometry, points: np.ndarray) -> int:
        """Sub-cells along a cell's side so that an occupied sub-cell holds about ``SUB_TARGET``
        points on average (1 where cells hold few: the grid as it is), at most ``SUB_MAX`` and
        never more than ``MAX_CELLS`` sub-cells in all.

        Parameters
        ----------
        geometry : GridGeometry
            The grid.
        points : ndarray, shape (K, 2)
            The points (m).

        Returns
        -------
        int
            Sub-cells along a cell's side.
        """
        grid = geometry
        if len(points) == 0:
            return 1
        ix = np.clip(np.floor((points[:, 0] - grid.x0) / grid.cell), 0, grid.nx - 1).astype(np.int64)
        iy = np.clip(np.floor((points[:, 1] - grid.y0) / grid.cell), 0, grid.ny - 1).astype(np.int64)
        per_cell = len(points) / np.count_nonzero(np.bincount(iy * grid.nx + ix))
        f = int(min(max(math.floor(math.sqrt(per_cell / SUB_TARGET)), 1), SUB_MAX))
        while f > 1 and grid.nx * grid.ny * f * f > MAX_CELLS:
            f -= 1
        return f

    @classmethod
    def of_points(cls, geometry: GridGeometry, points: np.ndarray, cells: CellIndex) -> SubCellIndex:
        """Index points by sub-cell, the subdivision chosen by their density (``subdivision``).

        Parameters
        ----------
        geometry : GridGeometry
            The grid.
        points : ndarray, shape (K, 2)
            Points (m).
        cells : CellIndex
            The same points by cell (``CellIndex.of_points``): the lists as they are when no
            cell is worth dividing.

        Returns
        -------
        SubCellIndex
            The grid, the subdivision and the lists.
        """
        p = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 2))
        f = cls.subdivision(geometry, p)
        if f == 1:
            return cls(geometry, 1, cells.start, cells.items)
        start, items = build_sub_cells(p, *geometry, f)
        return cls(geometry, f, start, items)
