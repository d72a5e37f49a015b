"""The visibility bound's view of many-sided rings: their narrow pockets bridged by lids.

A star of 2500 spikes, a comb, a facade with deep narrow recesses: the bound pays per side
near a vertex (``planning.search.visibility_bound``), and the sides that cost most are the ones down
in pockets no edge can enter. For the bound alone (eq. (9) still tests every real side), such
a pocket is replaced by its **lid**, the segment joining the two corners at its mouth:

- every point of a lid of length L is within L / 2 of one of its ends, both real corners, so
  an edge that crosses the lid, or passes within ``r - L / 2`` of it, comes within r of a
  corner: the lid bounds like a side whose capsule is ``L / 2`` thinner (``shrink``), and a
  ray that crosses it is blocked where it crosses (L / 2 < r);
- the ring with its pockets bridged is still a connected chain through real corners, so a
  block of it bounds as a block does (a ray between its end corners' directions crosses it;
  the end corners' cones are real corners' cones);
- leaving the pockets' own sides out only loosens the bound (fewer blockers): sound.

A lid is taken only where it bridges material side pockets (every skipped corner lies on the
obstacle's side of it, or on it) and is at most ``LID_MAX`` bound radii long: a convex stretch
(a circle) keeps all its corners, whose disks make the bound tight there; a wide courtyard
mouth keeps its sides. The lids are found greedily along the ring, the longest first, within
``BRIDGE_WINDOW`` corners.
"""

from __future__ import annotations

import numpy as np

from uavplan.mapping.jit import njit

LID_MAX = 0.5  # in bound radii: a lid at most this long keeps its capsule >= 3/4 of the radius
BRIDGE_WINDOW = 32  # a lid skips at most this many corners
_SHRINK_GROW = 1e-9  # relative: a lid's half length is widened by this against rounding


@njit(cache=True)
def bridge_ring(corners, material_left, lid_max, window):
    """The corners kept when the ring's narrow material-side pockets are bridged.

    Parameters
    ----------
    corners : ndarray, shape (n, 2)
        The ring's corners in order (m), not closed; side k joins corner k to corner k + 1.
    material_left : bool
        Whether the obstacle lies left of the sides (an exterior ring counter-clockwise, a hole
        clockwise).
    lid_max : float
        The longest lid (m).
    window : int
        The most corners one lid skips.

    Returns
    -------
    ndarray of int
        Indices of the kept corners, in ring order, starting at a corner of the ring's hull
        (the lowest x, then y: never inside a pocket). Consecutive kept corners k, k + 1 are a
        side of the ring; any other pair is a lid.
    """
    n = corners.shape[0]
    first = 0
    for k in range(1, n):
        if corners[k, 0] < corners[first, 0] or (
            corners[k, 0] == corners[first, 0] and corners[k, 1] < corners[first, 1]
        ):
            first = k
    sense = 1.0 if material_left else -1.0
    keep = np.empty(n, np.int64)
    m = 0
    i = 0  # counted from `first`; corner i is corners[(first + i) % n], corner n is corner 0 again
    while i < n:
        keep[m] = (first + i) % n
        m += 1
        ax, ay = corners[(first + i) % n, 0], corners[(first + i) % n, 1]
        best = i + 1
        last = min(i + window + 1, n if i > 0 else n - 1)  # from the first corner, never round to itself
        for j in range(last, i + 1, -1):  # the longest lid first
            bx, by = corners[(first + j) % n, 0], corners[(first + j) % n, 1]
            ex, ey = bx - ax, by - ay
            if ex * ex + ey * ey > lid_max * lid_max or (ex == 0.0 and ey == 0.0):
                continue  # too long, or no lid at all (a ring touching itself)
            ok = True
            for t in range(i + 1, j):
                px, py = corners[(first + t) % n, 0] - ax, corners[(first + t) % n, 1] - ay
                if sense * (ex * py - ey * px) < 0.0:  # on the free side of the lid
                    ok = False
                    break
            if ok:
                best = j
                break
        i = best
    return keep[:m].copy()


def bridged_sides(segs: np.ndarray, rings: list, lid_max: float):
    """The map's sides followed by each ring again with its pockets bridged (``bridge_ring``).

    Parameters
    ----------
    segs : ndarray, shape (S, 4)
        The map's sides (m).
    rings : list of (int, int, bool)
        Each many-sided ring as its first side in ``segs``, its side count and whether the
        obstacle lies left of its sides.
    lid_max : float
        The longest lid (m), ``LID_MAX`` bound radii.

    Returns
    -------
    sides : ndarray, shape (S + K, 4)
        ``segs``, then the bridged rings' sides (m).
    shrink : ndarray, shape (S + K,)
        How much thinner each side's capsule is (m): half a lid's length, 0 for a real side.
    replaced : ndarray of bool, shape (S + K,)
        The original ring sides the bridged copies stand in for.
    spans : list of (int, int)
        Each ring's span in ``sides``: its own where it has no lid (a convex ring: not
        copied), its bridged copy's otherwise, in ascending order.
    """
    parts, shrink, own, copies = [segs], [np.zeros(len(segs))], [], []
    replaced = np.zeros(len(segs), dtype=bool)
    total = len(segs)
    for first, count, material_left in rings:
        corners = np.ascontiguousarray(segs[first : first + count, :2])
        keep = bridge_ring(corners, material_left, lid_max, BRIDGE_WINDOW)
        if len(keep) == count:  # no lid: the ring as it is
            own.append((first, count))
            continue
        after = np.roll(keep, -1)
        a, b = corners[keep], corners[after]
        lid = np.where(
            (after - keep) % count == 1,
            0.0,
            0.5 * np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]) * (1.0 + _SHRINK_GROW),
        )
        parts.append(np.hstack([a, b]))
        shrink.append(lid)
        copies.append((total, len(keep)))
        replaced[first : first + count] = True
        total += len(keep)
    replaced = np.concatenate([replaced, np.zeros(total - len(segs), dtype=bool)])
    return np.ascontiguousarray(np.vstack(parts)), np.concatenate(shrink), replaced, own + copies
