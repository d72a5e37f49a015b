"""What a mission on a scene should end with, judged from the true buildings alone (GEOS).

The oracle shares nothing with the mission: it reads the scenario's true tall buildings
(height at or above the flight altitude), grows them by a clearance with shapely and asks
whether the start and each destination lie in one piece of what is left.

The **band** (docs/navigation.md, "The band") is where no sensor with the scenario's stated
3-sigma pose errors can decide. A capture's pose is off by up to ``g`` = 3 sigma of GNSS (m)
and its heading by ``h`` = 3 sigma (rad). A UAV that keeps rho from everything it has not
certified stands at least ``rho + m`` from a wall, so it sees a wall from no nearer, and the
wall is placed within ``m = g + (rho + m) tan h`` of where it is: ``m = (g + rho tan h) /
(1 - tan h)``, 2.14 m for the default noise and rho = 10 m (``band_margins_m``). A wall seen
is evidence within ``e = m + RANGE_FLOOR_M`` of it at best (``RANGE_FLOOR_M``: a floor for the
range bracket of a wall foot, kept above what today's evidence reaches). Then:

- ``way``: a way keeping rho + m exists: certifiable from close up;
- ``band_way``: a rho-safe way exists, but none keeping rho + m (not certifiable);
- ``band_closed``: no rho-safe way, but one keeping rho - e exists: walls shrunk by the least
  evidence uncertainty would leave a way (not provable);
- ``closed``: not even a way keeping rho - e: provable.

A destination closer to a wall than rho + m is not certifiable either (``band_way`` when it is
at least rho away). The expected ending also weighs the battery: with less energy than the
shortest way there and back (twice its length, at ``energy_per_m``), a mission must end
``energy``; with less than ``AMPLE`` times that, ``energy`` is right too (a mission that must
find its way cannot be held to the omniscient optimum). Without a way, a proof must see the
whole enclosure: with less than ``AMPLE`` times the lap round it (``proof_lap_m``: there, once
round the enclosure's convex hull at rho, and back), ``energy`` is right beside ``no_path``.
The shortest way is found here by a visibility graph over the buffer's corners
(``optimum_length_m``): no planner of the project is trusted.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

WAY, BAND_WAY, BAND_CLOSED, CLOSED = "way", "band_way", "band_closed", "closed"
AMPLE = 3.0
"""A battery of at least this many times the shortest way there and back is enough for a mission
that must find the way (a Bug1 lap alone can cost three times the optimum); between 1 and this,
``energy`` and ``reached`` are both right."""
LABELS = (WAY, BAND_WAY, BAND_CLOSED, CLOSED)
RANGE_FLOOR_M = 0.5
"""A floor for a wall seen's own uncertainty (m), beside the pose's. It was half the narrowest
range bracket of a wall foot while the evidence subtracted a constant 1 m corner margin. The
evidence now draws the near end from the ground spokes around the foot, and a wall seen face
on from 12 m is placed within about 0.1 m (docs/navigation.md, "The band"). So
this floor is lenient: the ``band_closed`` class begins up to 0.8 m narrower than any sensor
with these pose margins requires. It is kept until the mission is shown to prove those gates
closed: ``bench gates`` proves 15 m gates closed in 2 of 3 with free-space and 3 of 3 with Bug1
(docs/benchmarks.md, "Gates")."""
MAX_CORNERS = 15_000
"""The most buffer corners the visibility graph takes (its pairs grow as the square: 15000 corners
are 10^8 segments, several GB with GEOS; the long_trip family's towns reach 14,100); a bigger
town has no optimum here (``label_scene`` then leaves ``energy`` right beside ``reached`` unless
the battery is ample by the straight line alone)."""


class TooLarge(ValueError):
    """The town has more buffer corners than ``MAX_CORNERS``: no optimum is computed."""


def _parsed(raw: dict):
    from uavplan.mapping.scenario import parse_scenario

    return parse_scenario(raw, raw.get("name"))


def tall_buildings(scenario) -> BaseGeometry:
    """The union of the true buildings the UAV cannot fly over (height at or above the altitude).

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario.

    Returns
    -------
    shapely.Geometry
        The union (m).
    """
    tall = [b.to_shapely() for b in scenario.world.buildings if b.height >= scenario.altitude]
    return shapely.union_all(tall) if tall else shapely.Polygon()


def band_margins_m(scenario) -> tuple[float, float]:
    """``m`` and ``e`` (m). ``m``: 3 sigma of GNSS plus the 3-sigma heading error at the range
    ``rho + m`` a UAV keeping rho from the uncertain sees a wall from (the fixed point of
    ``m = g + (rho + m) tan h``). ``e``: the least uncertainty of a wall seen, ``m`` plus
    ``RANGE_FLOOR_M``.

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario.

    Returns
    -------
    tuple of float
        (m, e), m.
    """
    g = 3 * scenario.noise.gnss_sigma_m
    t = math.tan(math.radians(3 * scenario.noise.heading_sigma_deg))
    m = (g + scenario.rho * t) / (1 - t)
    return m, m + RANGE_FLOOR_M


def joined(tall: BaseGeometry, a, b, clearance: float) -> bool:
    """Whether ``a`` and ``b`` lie in one piece of the plane less ``tall`` grown by ``clearance``.

    Parameters
    ----------
    tall : shapely.Geometry
        The obstacles.
    a, b : (float, float)
        The two places (m).
    clearance : float
        How far a way must stay from ``tall`` (m).

    Returns
    -------
    bool
        Whether a way keeping ``clearance`` joins them.
    """
    if tall.is_empty:
        return True
    grown = tall.buffer(clearance, quad_segs=32)
    pa, pb = shapely.Point(a), shapely.Point(b)
    if grown.intersects(pa) or grown.intersects(pb):
        return False
    _, pieces = _free_pieces(grown, a, b, clearance)
    return any(p.covers(pa) and p.covers(pb) for p in pieces)


def _free_pieces(grown: BaseGeometry, a, b, clearance: float):
    """A frame round the walls ``grown`` by ``clearance`` and both places, with room to go round,
    and the pieces of its free space (the frame less the grown walls)."""
    lo = np.minimum(np.min(shapely.get_coordinates(grown), axis=0), np.minimum(a, b)) - 3 * clearance - 1
    hi = np.maximum(np.max(shapely.get_coordinates(grown), axis=0), np.maximum(a, b)) + 3 * clearance + 1
    frame = shapely.box(*lo, *hi)
    free = frame.difference(grown)
    return frame, list(getattr(free, "geoms", [free]))


def place_label(tall: BaseGeometry, a, b, rho: float, margin: float, proof_margin: float | None = None) -> str:
    """The label of the way from ``a`` to ``b`` (``LABELS``).

    Parameters
    ----------
    tall : shapely.Geometry
        The true tall buildings.
    a, b : (float, float)
        Start and destination (m).
    rho : float
        The safety distance (m).
    margin : float
        ``m`` (m): what certifying a way costs beside a wall.
    proof_margin : float or None
        ``e`` (m): the least uncertainty of a wall seen; None: ``margin``.

    Returns
    -------
    str
        ``way``, ``band_way``, ``band_closed`` or ``closed``.
    """
    e = margin if proof_margin is None else proof_margin
    if joined(tall, a, b, rho + margin):
        return WAY
    if joined(tall, a, b, rho):
        return BAND_WAY
    return BAND_CLOSED if joined(tall, a, b, max(rho - e, 1e-3)) else CLOSED


def proof_lap_m(tall: BaseGeometry, a, b, rho: float, clearance: float) -> float | None:
    """What seeing the whole enclosure between ``a`` and ``b`` costs at least as flown (m): from
    ``a`` to the convex hull of the enclosed piece of free space and the walls round it, grown by
    rho, once round that, and back (0 for the way there when ``a`` is inside).

    Parameters
    ----------
    tall : shapely.Geometry
        The true tall buildings.
    a, b : (float, float)
        Start and destination (m).
    rho : float
        The safety distance (m): the lap keeps it from the hull.
    clearance : float
        How far a way must stay from ``tall`` (m): the closed label's ``rho - e``.

    Returns
    -------
    float or None
        The length (m); None when ``a`` and ``b`` are joined at ``clearance`` or neither is
        enclosed.
    """
    if tall.is_empty:
        return None
    pa, pb = shapely.Point(a), shapely.Point(b)
    frame, pieces = _free_pieces(tall.buffer(clearance, quad_segs=32), a, b, clearance)
    if any(p.covers(pa) and p.covers(pb) for p in pieces):  # joined (``joined``): nothing encloses
        return None
    edge = frame.exterior
    enclosed = [p for p in pieces if not p.intersects(edge) and (p.covers(pa) or p.covers(pb))]
    if not enclosed:  # a or b inside the grown walls themselves: the walls' own hull
        enclosed = [q for q in getattr(tall, "geoms", [tall]) if any(q.distance(x) <= clearance for x in (pa, pb))]
    if not enclosed:
        return None
    piece = shapely.union_all(enclosed)
    walls = [q for q in getattr(tall, "geoms", [tall]) if q.distance(piece) <= clearance + 1e-6]
    ring = shapely.union_all([piece, *walls]).convex_hull.buffer(rho, quad_segs=32)
    there = ring.exterior.distance(pa) if not ring.covers(pa) else 0.0
    return float(2 * there + ring.exterior.length)


def optimum_length_m(raw: dict, quad_segs: int = 16) -> float | None:
    """The shortest rho-safe way (m) from the start to the (first) target on the true tall
    buildings, by a visibility graph over the corners of their rho-buffer (GEOS, networkx):
    independent of the planners, and at most a fraction of a percent below the true optimum (the
    buffer's arcs are inscribed polygons of ``quad_segs`` sides a quarter).

    Parameters
    ----------
    raw : dict
        The scenario in its file form.
    quad_segs : int
        Sides per quarter circle of the buffer.

    Returns
    -------
    float or None
        The length (m), None without a way.
    """
    s = _parsed(raw)
    return _optimum(s, tall_buildings(s), quad_segs)


def _optimum(s, tall: BaseGeometry, quad_segs: int = 16) -> float | None:
    """``optimum_length_m`` of a parsed scenario and its tall buildings (m, None: no way)."""
    import networkx as nx

    a, b = (float(s.start[0]), float(s.start[1])), (float(s.target[0]), float(s.target[1]))
    if tall.is_empty:
        return math.dist(a, b)
    grown = tall.buffer(s.rho, quad_segs=quad_segs)
    core = grown.buffer(-1e-6 * s.rho)
    shapely.prepare(core)
    if core.intersects(shapely.Point(a)) or core.intersects(shapely.Point(b)):
        return None
    corners = np.unique(np.round(shapely.get_coordinates(grown.boundary), 9), axis=0)
    if len(corners) > MAX_CORNERS:
        raise TooLarge(f"{len(corners)} buffer corners, more than {MAX_CORNERS}")
    pts = np.vstack([[a, b], corners])
    i, j = np.triu_indices(len(pts), 1)
    lines = shapely.linestrings(np.stack([pts[i], pts[j]], axis=1))
    ok = ~shapely.intersects(core, lines)
    graph: nx.Graph = nx.Graph()
    graph.add_weighted_edges_from(
        (int(u), int(v), float(d)) for u, v, d in zip(i[ok], j[ok], np.hypot(*(pts[i[ok]] - pts[j[ok]]).T))
    )
    try:
        return float(nx.dijkstra_path_length(graph, 0, 1))
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        return None


def label_scene(raw: dict) -> dict:
    """The scene's label and the ending a right mission has.

    Parameters
    ----------
    raw : dict
        The scenario in its file form.

    Returns
    -------
    dict
        ``label`` (of the hardest destination), ``labels`` (per destination), ``margin_m`` (m),
        ``proof_margin_m`` (e),
        ``target_clearance_m`` (of the first destination), ``optimum_m`` (None without a way),
        ``battery_short`` (the battery cannot take the shortest way there and back; the optimum is
        only sought where a detour of 4x the straight line could make it so), ``proof_lap_m``
        (m; without a way, the lap a proof needs at least, else None) and
        ``expected``: the endings that are right (``reached``, ``no_path``, ``energy``,
        ``unresolved``, ``partial``).
    """
    s = _parsed(raw)
    tall = tall_buildings(s)
    m, e = band_margins_m(s)
    labels = [place_label(tall, s.start, d.point, s.rho, m, e) for d in s.destinations]
    worst = max(labels, key=LABELS.index)
    straight = math.dist(s.start, s.destinations[0].point)
    could_be_short = s.battery_j < 2 * 4 * straight * s.energy_per_m  # else no detour makes it short
    wanted = len(s.destinations) == 1 and labels[0] in (WAY, BAND_WAY) and could_be_short
    unknown = False  # a town too big for the oracle's optimum: it cannot say the battery suffices
    try:
        optimum = _optimum(s, tall) if wanted else None
    except TooLarge:
        optimum, unknown = None, True
    short = optimum is not None and 2 * optimum * s.energy_per_m > s.battery_j
    lap = (  # closed only: a band_closed scene is joined at rho - e, where no lap is defined
        proof_lap_m(tall, s.start, s.destinations[0].point, s.rho, max(s.rho - e, 1e-3))
        if len(s.destinations) == 1 and worst == CLOSED
        else None
    )
    lap_short = lap is not None and lap * s.energy_per_m * AMPLE > s.battery_j
    tight = unknown or (optimum is not None and not short and 2 * optimum * s.energy_per_m * AMPLE > s.battery_j)
    if len(s.destinations) > 1:
        expected = ["reached"] if all(lab == WAY for lab in labels) else ["partial", "reached"]
    elif worst == WAY:
        expected = ["energy"] if short else ["reached", "energy"] if tight else ["reached"]
    elif worst == BAND_WAY:
        expected = ["energy"] if short else ["reached", "unresolved", "energy"] if tight else ["reached", "unresolved"]
    elif worst == BAND_CLOSED:
        expected = ["no_path", "unresolved"]
    else:
        expected = ["no_path", "energy"] if lap_short else ["no_path"]
    return {
        "label": worst,
        "labels": labels,
        "margin_m": m,
        "proof_margin_m": e,
        "target_clearance_m": float(tall.distance(shapely.Point(s.destinations[0].point)))
        if not tall.is_empty
        else math.inf,
        "optimum_m": optimum,
        "battery_short": short,
        "proof_lap_m": lap,
        "expected": expected,
    }
