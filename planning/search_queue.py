"""The lazy search's queue: one heap slot per vertex, the untested ways to it in a list.

The lazy search (``planning.lazy_search``) queues every untested edge that could be the best
way to a vertex: on a ring of 5000 sides, 170 entries per expansion, nearly all of which come
out stale (their vertex closed by a better one) after a sift of a heap 30 000 long: a fifth of
the search's samples in ``perf``. Here a vertex sits in the heap at most once, keyed by its
best untested way (priority f, s); every way to it (from which closed vertex, at what travel
time) waits in its own list. When the vertex comes first, its best way is tested; blocked, the
vertex goes back into the heap keyed by its next best way, if any. The order in which ways are
tested is the same as with one entry per way (f, then the vertex), so the search settles the
same vertices at the same times; the heap holds at most V slots and sees one pop per test.

Arrays (all compiled helpers take them as they are; none allocates):

- the heap: ``heap[0:size]`` vertex ids, ``key[v]`` v's priority, ``slot[v]`` its place in the
  heap (-1: not in it);
- the ways: ``head[v]`` the first of v's list (-1: none), ``way_via``, ``way_g``, ``way_f``,
  ``way_next`` per way (grown by the search when full).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planning.compiled import LEAF

NONE = -1


@njit(**LEAF)
def _before(key, a, b):
    """Whether vertex a comes before vertex b: by key, then by index."""
    return key[a] < key[b] or (key[a] == key[b] and a < b)


@njit(**LEAF)
def _sift_up(heap, key, slot, i):
    v = heap[i]
    while i > 0:
        parent = (i - 1) // 2
        if not _before(key, v, heap[parent]):
            break
        heap[i] = heap[parent]
        slot[heap[i]] = i
        i = parent
    heap[i] = v
    slot[v] = i


@njit(**LEAF)
def _sift_down(heap, key, slot, size, i):
    v = heap[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and _before(key, heap[child + 1], heap[child]):
            child += 1
        if not _before(key, heap[child], v):
            break
        heap[i] = heap[child]
        slot[heap[i]] = i
        i = child
    heap[i] = v
    slot[v] = i


@njit(**LEAF)
def queue_vertex(heap, key, slot, size, v, f):
    """Put v in the heap at priority f, or lower its priority to f if it is there at a higher
    one; returns the heap's new size.

    Parameters
    ----------
    heap, key, slot : ndarray
        The heap (``planning.search_queue``).
    size : int
        Vertices in the heap.
    v : int
        The vertex.
    f : float
        Its priority (s).

    Returns
    -------
    int
        Vertices in the heap now.
    """
    if slot[v] == NONE:
        key[v] = f
        heap[size] = v
        _sift_up(heap, key, slot, size)
        return size + 1
    if f < key[v]:
        key[v] = f
        _sift_up(heap, key, slot, slot[v])
    return size


@njit(**LEAF)
def pop_vertex(heap, key, slot, size):
    """Take the first vertex out of the heap (size >= 1); returns it and the new size.

    Parameters
    ----------
    heap, key, slot : ndarray
        The heap.
    size : int
        Vertices in the heap.

    Returns
    -------
    v : int
        The vertex of the lowest priority.
    size : int
        Vertices left.
    """
    v = heap[0]
    slot[v] = NONE
    size -= 1
    if size > 0:
        heap[0] = heap[size]
        slot[heap[0]] = 0
        _sift_down(heap, key, slot, size, 0)
    return v, size


@njit(**LEAF)
def take_best_way(head, way_via, way_g, way_f, way_next, v):
    """Unlink v's best way (lowest f, then lowest via) from its list; returns it (-1: none)
    and the f of the best way left (inf: none).

    Parameters
    ----------
    head, way_via, way_g, way_f, way_next : ndarray
        The ways (``planning.search_queue``).
    v : int
        The vertex.

    Returns
    -------
    way : int
        The way taken (an index into the way arrays), -1 when v had none.
    next_f : float
        The f of v's best way left (s), inf when none is left.
    """
    best, best_prev, prev = NONE, NONE, NONE
    next_f = np.inf  # the lowest f among the ways other than the best so far
    w = head[v]
    while w != NONE:
        if best == NONE or way_f[w] < way_f[best] or (way_f[w] == way_f[best] and way_via[w] < way_via[best]):
            if best != NONE:
                next_f = min(next_f, way_f[best])
            best, best_prev = w, prev
        else:
            next_f = min(next_f, way_f[w])
        prev = w
        w = way_next[w]
    if best == NONE:
        return NONE, np.inf
    if best_prev == NONE:
        head[v] = way_next[best]
    else:
        way_next[best_prev] = way_next[best]
    return best, next_f


@njit(**LEAF)
def release_ways(head, way_next, v, free):
    """Put v's remaining ways (v is closed: they are dead) on the free list; returns its head.

    Parameters
    ----------
    head, way_next : ndarray of int
        The ways' lists.
    v : int
        The vertex.
    free : int
        The free list's head (-1: empty).

    Returns
    -------
    int
        The free list's new head.
    """
    w = head[v]
    while w != NONE:
        nxt = way_next[w]
        way_next[w] = free
        free = w
        w = nxt
    head[v] = NONE
    return free


@njit(cache=True)
def grown_ways(way_via, way_g, way_f, way_next, need):
    """The way arrays copied into arrays of at least ``need`` slots (twice as long at least).

    Parameters
    ----------
    way_via, way_g, way_f, way_next : ndarray
        The ways.
    need : int
        Slots wanted.

    Returns
    -------
    way_via, way_g, way_f, way_next : ndarray
        The same ways, with free slots after them.
    """
    n = way_via.shape[0]
    m = max(2 * n, need)
    via2, g2, f2, next2 = np.empty(m, np.int64), np.empty(m), np.empty(m), np.empty(m, np.int64)
    via2[:n], g2[:n], f2[:n], next2[:n] = way_via, way_g, way_f, way_next
    return via2, g2, f2, next2
