"""The lazy search's queue: one heap slot per vertex, the untested ways to it in a pairing heap.

The lazy search (``planning.search.lazy_search``) queues every untested edge that could be the best
way to a vertex: on a ring of 5000 sides, 170 entries per expansion, nearly all of which come
out stale (their vertex closed by a better one) after a sift of a heap 30 000 long: a fifth of
the search's samples in ``perf``. Here a vertex sits in the heap at most once, keyed by its
best untested way (priority f, s); every way to it (from which closed vertex, at what travel
time) waits in its own heap. When the vertex comes first, its best way is tested; blocked, the
vertex goes back into the heap keyed by its next best way, if any. The order in which ways are
tested is the same as with one entry per way (f, then the vertex), so the search settles the
same vertices at the same times; the heap holds at most V slots and sees one pop per test.

Arrays (the compiled helpers take them as they are; only ``grown_ways`` allocates):

- the heap: ``heap[0:size]`` vertex ids, ``key[v]`` v's priority, ``slot[v]`` its place in the
  heap (-1: not in it);
- the ways: ``root[v]`` the root of v's pairing heap of ways (-1: none), and per way
  ``way_via``, ``way_g``, ``way_f`` and the heap's ``child`` and ``sibling`` links (grown by
  the search when an expansion could overflow them). A pairing heap, not a list: without
  pruning every closed vertex leaves a way to every open one, and scanning a list of
  thousands per test was quadratic.
"""

from __future__ import annotations

import numpy as np

from uavplan.mapping.jit import njit
from uavplan.planning.compiled import LEAF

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
        The heap (``planning.search.search_queue``).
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
def _way_before(way_f, way_via, a, b):
    """Whether way a is tried before way b: by f, then by the vertex it comes from."""
    return way_f[a] < way_f[b] or (way_f[a] == way_f[b] and way_via[a] < way_via[b])


@njit(**LEAF)
def _meld(way_f, way_via, child, sibling, a, b):
    """One pairing heap of the two (roots a, b; -1: empty): the later root becomes the other's
    first child."""
    if a == NONE:
        return b
    if b == NONE:
        return a
    if _way_before(way_f, way_via, b, a):
        a, b = b, a
    sibling[b] = child[a]
    child[a] = b
    return a


@njit(**LEAF)
def add_way(root, way_f, way_via, child, sibling, v, w):
    """Put way w (its fields already written) into v's pairing heap.

    Parameters
    ----------
    root, way_f, way_via, child, sibling : ndarray
        The ways (``planning.search.search_queue``).
    v : int
        The vertex it reaches.
    w : int
        The way.
    """
    child[w] = NONE
    sibling[w] = NONE
    root[v] = _meld(way_f, way_via, child, sibling, root[v], w)


@njit(**LEAF)
def take_best_way(root, way_f, way_via, child, sibling, v):
    """Take v's best way (lowest f, then lowest via) out of its pairing heap (two-pass merge of
    the root's children); returns it (-1: none) and the f of the best way left (inf: none).

    Parameters
    ----------
    root, way_f, way_via, child, sibling : ndarray
        The ways (``planning.search.search_queue``).
    v : int
        The vertex.

    Returns
    -------
    way : int
        The way taken (an index into the way arrays), -1 when v had none.
    next_f : float
        The f of v's best way left (s), inf when none is left.
    """
    best = root[v]
    if best == NONE:
        return NONE, np.inf
    rev = NONE  # first pass: meld the children in pairs, left to right, into a reversed list
    a = child[best]
    while a != NONE:
        b = sibling[a]
        if b == NONE:
            sibling[a] = rev
            rev = a
            break
        after = sibling[b]
        sibling[a] = NONE
        sibling[b] = NONE
        m = _meld(way_f, way_via, child, sibling, a, b)
        sibling[m] = rev
        rev = m
        a = after
    merged = NONE  # second pass: meld the pairs, right to left
    while rev != NONE:
        after = sibling[rev]
        sibling[rev] = NONE
        merged = _meld(way_f, way_via, child, sibling, merged, rev)
        rev = after
    root[v] = merged
    return best, (way_f[merged] if merged != NONE else np.inf)


@njit(**LEAF)
def release_ways(root, child, sibling, v, free):
    """Put v's remaining ways (v is closed: they are dead) on the free list (linked through
    ``sibling``); returns its head. The heap, as a binary tree (child left, sibling right), is
    taken apart by right rotations: no stack.

    Parameters
    ----------
    root, child, sibling : ndarray of int
        The ways' heaps.
    v : int
        The vertex.
    free : int
        The free list's head (-1: empty).

    Returns
    -------
    int
        The free list's new head.
    """
    w = root[v]
    while w != NONE:
        c = child[w]
        if c == NONE:
            after = sibling[w]
            sibling[w] = free
            free = w
            w = after
        else:
            child[w] = sibling[c]
            sibling[c] = w
            w = c
    root[v] = NONE
    return free


@njit(cache=True)
def grown_ways(way_via, way_g, way_f, child, sibling, need):
    """The way arrays copied into arrays of at least ``need`` slots (twice as long at least).

    Parameters
    ----------
    way_via, way_g, way_f, child, sibling : ndarray
        The ways.
    need : int
        Slots wanted.

    Returns
    -------
    way_via, way_g, way_f, child, sibling : ndarray
        The same ways, with free slots after them.
    """
    n = way_via.shape[0]
    m = max(2 * n, need)
    via2, g2, f2 = np.empty(m, np.int64), np.empty(m), np.empty(m)
    child2, sibling2 = np.empty(m, np.int64), np.empty(m, np.int64)
    via2[:n], g2[:n], f2[:n], child2[:n], sibling2[:n] = way_via, way_g, way_f, child, sibling
    return via2, g2, f2, child2, sibling2
