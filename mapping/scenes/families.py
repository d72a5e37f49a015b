"""Seeded families of mission scenes, drawn with parameters (docs/navigation.md, "Scene families").

Each family is a function ``(seed) -> scenario`` in the scenario file form (``mapping.scenario``)
whose shape, size, angle, wall build, heights, wind and battery are drawn from the seed: no
scene is placed by hand. The walls are polylines built either as **one polygon** per wall or
as **several rectangles** that overlap or touch end to end (different buildings, different
colours: the junctions the mission must see through), and the whole scene is rotated about
the start by an angle drawn in [0, 360) degrees.

Families (``FAMILIES``): ``maze`` (grid corridors of drawn widths, a random spanning tree),
``gap`` (a courtyard round the target, one gate of width drawn in [2 rho - 6, 2 rho + 8] m),
``u``, ``double_u``, ``comb``, ``spiral``, ``dead_end``, ``long_wall`` (the textbook traps),
``ring`` (four walls meeting only at their corners, or leaving a diagonal gap), ``courtyard``
(closed or with a wide gate), ``heights`` (walls of heights drawn within 0.5 m of the flight
altitude), ``near_wall`` (start and target at rho plus a drawn delta from a wall), ``long_trip``
(a town of 200+ buildings crossed over 2 km or more), ``wind`` (a trap in a wind of up to
6 m/s), ``tour`` (3 to 6 destinations in a town), ``battery`` (a battery drawn just short of,
or just above, the way there and back).

Nothing here says whether a scene can be flown: ``mapping.scenes.labels`` judges that from the
true buildings alone, with GEOS.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from uavplan.mapping.scenes.trap_scenarios import ORIGIN, lat_lon
from uavplan.mapping.world import parse_building

RHO = 10.0
ALTITUDE = 15.0
TALL = 30.0  # m: a wall the UAV cannot fly over
BUILDS = ("polygon", "overlapping", "touching")


def _rotate(points, angle: float) -> np.ndarray:
    """Points (N, 2) turned by ``angle`` (rad) about the origin (the start)."""
    c, s = math.cos(angle), math.sin(angle)
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return np.column_stack([c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]])


def _segment_rectangle(a, b, thickness: float, extend: float, height: float, angle: float) -> dict:
    """The rectangle building of wall segment a-b (m), ``extend`` m longer at each end, turned."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    length = float(np.hypot(*d))
    u = d / length
    centre = _rotate((a + b) / 2.0, angle)[0]
    heading = math.atan2(u[1], u[0]) + angle
    return {
        "center": [round(float(centre[0]), 3), round(float(centre[1]), 3)],
        "width": round(length + 2 * extend, 3),
        "length": round(thickness, 3),
        "angle_deg": round(math.degrees(heading) % 360.0, 4),
        "height": height,
    }


def _pieces(points, rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray, bool, bool, int]]:
    """The segments of a polyline, long ones cut in two or three at drawn places: (a, b, first
    piece of its segment, last piece of its segment, segment index)."""
    out = []
    pts = [np.asarray(p, float) for p in points]
    pts = [p for k, p in enumerate(pts) if k == 0 or np.hypot(*(p - pts[k - 1])) > 1e-9]  # no empty segment
    for k, (a, b) in enumerate(zip(pts[:-1], pts[1:])):
        cuts = int(rng.integers(1, 4)) if np.hypot(*(b - a)) > 60 else 1
        ts = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0.25, 0.75, cuts - 1)]))
        for m, (t0, t1) in enumerate(zip(ts[:-1], ts[1:])):
            out.append((a + (b - a) * t0, a + (b - a) * t1, m == 0, m == len(ts) - 2, k))
    return out


def _polygon_buildings(geom: BaseGeometry, height: float, angle: float) -> list[dict]:
    """Polygon buildings of a wall's area: each piece without holes (a ring is cut in two)."""
    out = []
    for poly in getattr(geom, "geoms", [geom]):
        if poly.is_empty:
            continue
        if poly.interiors:
            x0, y0, x1, y1 = poly.bounds
            cx = poly.interiors[0].centroid.x
            halves = [shapely.box(x0 - 1, y0 - 1, cx, y1 + 1), shapely.box(cx, y0 - 1, x1 + 1, y1 + 1)]
            for half in halves:
                out += _polygon_buildings(poly.intersection(half), height, angle)
            continue
        ring = _rotate(np.asarray(poly.exterior.coords)[:-1], angle)
        out.append({"polygon": [[round(float(x), 3), round(float(y), 3)] for x, y in ring], "height": height})
    return out


def walls_to_buildings(
    walls, thickness: float, build: str, rng: np.random.Generator, angle: float, height: float = TALL
) -> list[dict]:
    """Buildings of wall polylines (m, before turning by ``angle`` rad about the origin).

    Parameters
    ----------
    walls : list of list of (x, y)
        Each wall's centre line.
    thickness : float
        Wall thickness (m).
    build : str
        ``polygon`` (one building per connected wall), ``overlapping`` (a rectangle per piece,
        reaching half a thickness and up to 2 m more into its neighbours; the wall's free ends
        square) or ``touching`` (rectangles end to end,
        meeting face to face; at a corner one runs through and the other stops at it).
    rng : numpy.random.Generator
        Where the cuts of long segments are drawn from.
    angle : float
        The scene's turn (rad).
    height : float
        The walls' height (m).

    Returns
    -------
    list of dict
        The buildings in the scenario file form.
    """
    if build == "polygon":
        lines = [line for line in map(shapely.LineString, walls) if line.length > 0]
        area = shapely.union_all([ln.buffer(thickness / 2, cap_style="square", join_style="mitre") for ln in lines])
        return _polygon_buildings(area, height, angle)
    out = []
    for wall in walls:
        pieces = _pieces(wall, rng)
        for n, (a, b, first, last, k) in enumerate(pieces):
            u = (b - a) / np.hypot(*(b - a))
            if build == "overlapping":  # into the neighbour by half a thickness and up to 2 m more; square free ends
                a2 = a - u * (thickness / 2 + (0.0 if n == 0 else float(rng.uniform(0, 2))))
                b2 = b + u * (thickness / 2 + (0.0 if n == len(pieces) - 1 else float(rng.uniform(0, 2))))
                out.append(_segment_rectangle(a2, b2, thickness, 0.0, height, angle))
                continue
            # touching: pieces of a segment meet end to end; at a corner the segment before runs
            # through it and the next starts at its face; the wall's ends are square
            a2 = a - u * thickness / 2 if first and k == 0 else a + u * thickness / 2 if first else a
            b2 = b + u * thickness / 2 if last else b
            out.append(_segment_rectangle(a2, b2, thickness, 0.0, height, angle))
    return out


def scenario(
    name: str, description: str, buildings: list[dict], target_xy, angle: float, rng: np.random.Generator, **extra
) -> dict:
    """A scene in the scenario file form: start at the origin, the target turned with the walls.

    Parameters
    ----------
    name, description : str
        The scene's name and what it is.
    buildings : list of dict
        The buildings (already turned).
    target_xy : (float, float)
        The target before turning (m).
    angle : float
        The scene's turn (rad).
    rng : numpy.random.Generator
        Where the capture seed is drawn from.
    **extra
        Further scenario keys (``wind``, ``battery_j``, ``targets`` ...).

    Returns
    -------
    dict
        The scenario.
    """
    tx, ty = _rotate(target_xy, angle)[0]
    out = {
        "name": name,
        "description": description,
        "origin": dict(ORIGIN),
        "start": [0.0, 0.0],
        "target": lat_lon(float(tx), float(ty)),
        "rho": RHO,
        "speed": 7,
        "altitude": ALTITUDE,
        "horizon": 150,
        "battery_j": 800000,
        "energy_per_m": 80,
        "seed": int(rng.integers(0, 2**31)),
        "buildings": buildings,
    }
    out.update(extra)
    return out


def draw_walls(rng: np.random.Generator) -> tuple[float, str, float]:
    """The draws every walled family makes first.

    Parameters
    ----------
    rng : numpy.random.Generator
        The scene's generator.

    Returns
    -------
    tuple of (float, str, float)
        The turn (rad), how the walls are built (``BUILDS``) and their thickness (m).
    """
    return float(rng.uniform(0, 2 * math.pi)), str(rng.choice(BUILDS)), float(rng.uniform(6.0, 14.0))


def maze(seed: int) -> dict:
    """A grid maze (a random spanning tree of cells), corridors of drawn width, target far corner.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 1])
    angle, build, t = draw_walls(rng)
    n = int(rng.integers(3, 5))
    corridor = float(rng.uniform(2 * RHO + 8, 2 * RHO + 30))
    pitch = corridor + t
    x0, y0 = 40.0, -pitch * n / 2
    open_walls = set()
    seen, stack = {(0, 0)}, [(0, 0)]
    while stack:  # depth-first spanning tree
        i, j = stack[-1]
        nbrs = [
            (i + di, j + dj)
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
            if 0 <= i + di < n and 0 <= j + dj < n and (i + di, j + dj) not in seen
        ]
        if not nbrs:
            stack.pop()
            continue
        nxt = nbrs[int(rng.integers(len(nbrs)))]
        open_walls.add(frozenset([(i, j), nxt]))
        seen.add(nxt)
        stack.append(nxt)
    walls = []
    for i in range(n):
        for j in range(n):
            cx, cy = x0 + i * pitch, y0 + j * pitch
            if i + 1 < n and frozenset([(i, j), (i + 1, j)]) not in open_walls:
                walls.append([(cx + pitch, cy), (cx + pitch, cy + pitch)])
            if j + 1 < n and frozenset([(i, j), (i, j + 1)]) not in open_walls:
                walls.append([(cx, cy + pitch), (cx + pitch, cy + pitch)])
    side = n * pitch
    entry = int(rng.integers(n))  # the outer wall's gate on the west side, in row `entry`
    outer = [
        [
            (x0, y0 + (entry + 1) * pitch),
            (x0, y0 + side),
            (x0 + side, y0 + side),
            (x0 + side, y0),
            (x0, y0),
            (x0, y0 + entry * pitch),
        ],
    ]
    buildings = walls_to_buildings(walls + outer, t, build, rng, angle)
    target = (x0 + side - pitch / 2, y0 + (n - 1 - entry) * pitch + pitch / 2) if n > 1 else (x0 + pitch / 2, 0.0)
    return scenario(
        f"maze {seed}", f"a {n}x{n} maze, corridors {corridor:.1f} m, {build}", buildings, target, angle, rng
    )


def gap(seed: int) -> dict:
    """A courtyard round the target with one gate of width drawn across the band.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 2])
    angle, build, t = draw_walls(rng)
    return gate_scene(rng, float(rng.uniform(2 * RHO - 6, 2 * RHO + 8)), angle, build, t, f"gap {seed}")


def gate_scene(rng: np.random.Generator, width: float, angle: float, build: str, t: float, name: str) -> dict:
    """A courtyard round the target with one gate ``width`` m wide on its far wall.

    Parameters
    ----------
    rng : numpy.random.Generator
        Where the courtyard's size, place and the gate's place are drawn from.
    width : float
        The gate's width between the wall ends (m).
    angle : float
        The scene's turn (rad).
    build : str
        How the walls are built (``BUILDS``).
    t : float
        The walls' thickness (m).
    name : str
        The scene's name.

    Returns
    -------
    dict
        The scenario.
    """
    side = float(rng.uniform(120, 220))
    x0, y0 = float(rng.uniform(60, 120)), -side / 2
    x1, y1 = x0 + side, y0 + side
    at = float(rng.uniform(-side / 2 + width / 2 + 20, side / 2 - width / 2 - 20))  # the gate on the far wall
    gate_lo, gate_hi = at - width / 2 - t / 2, at + width / 2 + t / 2  # wall ends' centre lines
    walls = [[(x1, gate_hi), (x1, y1), (x0, y1), (x0, y0), (x1, y0), (x1, gate_lo)]]
    buildings = walls_to_buildings(walls, t, build, rng, angle)
    return scenario(
        name,
        f"a courtyard with a gate {width:.2f} m wide (2 rho = {2 * RHO:g} m), {build}",
        buildings,
        ((x0 + x1) / 2, (y0 + y1) / 2),
        angle,
        rng,
    )


def u_trap(seed: int) -> dict:
    """A U open away from the UAV, the target inside it.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 3])
    angle, build, t = draw_walls(rng)
    depth, half = float(rng.uniform(120, 300)), float(rng.uniform(60, 140))
    x0 = float(rng.uniform(80, 180))
    walls = [[(x0 + depth, half), (x0, half), (x0, -half), (x0 + depth, -half)]]
    target = (x0 + float(rng.uniform(0.3, 0.8)) * depth, float(rng.uniform(-0.5, 0.5)) * half)
    return scenario(
        f"u {seed}",
        f"a U {depth:.0f} m deep open away, {build}",
        walls_to_buildings(walls, t, build, rng, angle),
        target,
        angle,
        rng,
    )


def double_u(seed: int) -> dict:
    """Two nested Us open away, the target inside the inner one.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 4])
    angle, build, t = draw_walls(rng)
    x0, half, depth = float(rng.uniform(80, 140)), float(rng.uniform(110, 160)), float(rng.uniform(200, 320))
    gap_ = float(rng.uniform(2 * RHO + 15, 2 * RHO + 40))
    outer = [(x0 + depth, half), (x0, half), (x0, -half), (x0 + depth, -half)]
    ih, ix = half - gap_ - t, x0 + gap_ + t
    inner = [(x0 + depth + gap_, ih), (ix, ih), (ix, -ih), (x0 + depth + gap_, -ih)]
    target = (ix + 0.5 * (depth - gap_), 0.0)
    return scenario(
        f"double_u {seed}",
        f"two nested Us, {build}",
        walls_to_buildings([outer, inner], t, build, rng, angle),
        target,
        angle,
        rng,
    )


def comb(seed: int) -> dict:
    """A back wall across the way with teeth pointing at the UAV; the target behind it.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 5])
    angle, build, t = draw_walls(rng)
    teeth, pitch = int(rng.integers(3, 7)), float(rng.uniform(2 * RHO + 15, 2 * RHO + 45))
    tooth, x0 = float(rng.uniform(40, 100)), float(rng.uniform(120, 200))
    half = teeth * pitch / 2
    walls = [[(x0, -half), (x0, half)]] + [
        [(x0, -half + k * pitch), (x0 - tooth, -half + k * pitch)] for k in range(teeth + 1)
    ]
    target = (x0 + float(rng.uniform(60, 160)), float(rng.uniform(-0.3, 0.3)) * half)
    return scenario(
        f"comb {seed}",
        f"a comb of {teeth} teeth, {build}",
        walls_to_buildings(walls, t, build, rng, angle),
        target,
        angle,
        rng,
    )


def spiral(seed: int) -> dict:
    """A square spiral of walls, the target at its centre.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 6])
    angle, build, t = draw_walls(rng)
    c = float(rng.uniform(2 * RHO + 15, 2 * RHO + 35))
    x0 = float(rng.uniform(100, 160))
    d = t + c
    size = 4 * d + c
    y0, x1, y1 = -size / 2, x0 + size, size / 2
    outer = [(x0, y0 - t / 2), (x0, y1), (x1, y1), (x1, y0), (x0 + d, y0)]
    inner = [(x0 + d, y0), (x0 + d, y1 - d), (x1 - d, y1 - d), (x1 - d, y0 + d)]
    return scenario(
        f"spiral {seed}",
        f"a square spiral, corridors {c:.0f} m, {build}",
        walls_to_buildings([outer, inner], t, build, rng, angle),
        (x0 + d + (size - 2 * d) / 2, 0.0),
        angle,
        rng,
    )


def dead_end(seed: int) -> dict:
    """A street toward the target, closed at its far end.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 7])
    angle, build, t = draw_walls(rng)
    street, length, x0 = float(rng.uniform(2 * RHO + 15, 2 * RHO + 40)), float(rng.uniform(150, 320)), 60.0
    h = street / 2 + t / 2
    walls = [[(x0, h), (x0 + length, h), (x0 + length, -h), (x0, -h)]]
    return scenario(
        f"dead_end {seed}",
        f"a dead end {length:.0f} m long, {build}",
        walls_to_buildings(walls, t, build, rng, angle),
        (x0 + length + float(rng.uniform(60, 150)), 0.0),
        angle,
        rng,
    )


def long_wall(seed: int) -> dict:
    """One long straight wall across the way, a way round both ends.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 8])
    angle, build, t = draw_walls(rng)
    length, x0 = float(rng.uniform(250, 500)), float(rng.uniform(100, 220))
    off = float(rng.uniform(-0.3, 0.3)) * length
    walls = [[(x0, off - length / 2), (x0, off + length / 2)]]
    return scenario(
        f"long_wall {seed}",
        f"a wall {length:.0f} m long, {build}",
        walls_to_buildings(walls, t, build, rng, angle),
        (x0 + float(rng.uniform(80, 200)), 0.0),
        angle,
        rng,
    )


def ring(seed: int) -> dict:
    """Four walls round the target meeting only at their corners (closed), or one corner open
    by a diagonal gap of drawn width.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 9])
    angle, _, t = draw_walls(rng)
    side, x0 = float(rng.uniform(120, 200)), float(rng.uniform(70, 130))
    y0 = -side / 2
    corners = [(x0, y0), (x0 + side, y0), (x0 + side, y0 + side), (x0, y0 + side)]
    diagonal = float(rng.uniform(2 * RHO - 6, 2 * RHO + 12)) if rng.uniform() < 0.6 else 0.0
    buildings = []
    for k in range(4):  # wall k outside side k, from corner k to corner k + 1: neighbours touch at one point
        a, b = np.array(corners[k]), np.array(corners[(k + 1) % 4])
        u = (b - a) / side
        n = np.array([u[1], -u[0]])  # outward (the corners run counter-clockwise)
        lo, hi = a + n * t / 2, b + n * t / 2
        if diagonal and k == 1:  # the far corner (corner 2) opened: both walls stop short of it
            hi = hi - u * diagonal / math.sqrt(2)
        if diagonal and k == 2:
            lo = lo + u * diagonal / math.sqrt(2)
        buildings.append(_segment_rectangle(lo, hi, t, 0.0, TALL, angle))
    what = f"a diagonal gap {diagonal:.2f} m wide at one corner" if diagonal else "walls touching only at corners"
    return scenario(f"ring {seed}", f"a ring of four walls, {what}", buildings, (x0 + side / 2, 0.0), angle, rng)


def courtyard(seed: int) -> dict:
    """A courtyard round the target, closed or with a gate of 2 rho + 15-40 m.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 10])
    angle, build, t = draw_walls(rng)
    side, x0 = float(rng.uniform(140, 240)), float(rng.uniform(80, 160))
    y0, x1, y1 = -side / 2, x0 + side, side / 2
    if rng.uniform() < 0.5:
        walls = [[(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]]
        what = "closed"
    else:
        g = float(rng.uniform(2 * RHO + 15, 2 * RHO + 40)) / 2 + t / 2
        walls = [[(x1, g), (x1, y1), (x0, y1), (x0, y0), (x1, y0), (x1, -g)]]
        what = "with a gate"
    return scenario(
        f"courtyard {seed}",
        f"a courtyard {what}, {build}",
        walls_to_buildings(walls, t, build, rng, angle),
        ((x0 + x1) / 2, 0.0),
        angle,
        rng,
    )


def heights(seed: int) -> dict:
    """A long wall and a U, of heights drawn within 0.5 m of the flight altitude (never equal to
    it within 0.05 m): the low ones are flown over, the tall ones are obstacles.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 11])
    angle, build, t = draw_walls(rng)
    x0, length = float(rng.uniform(100, 180)), float(rng.uniform(200, 400))
    buildings = []
    for wall in (
        [[(x0, -length / 2), (x0, length / 2)]],
        [[(x0 + 260, 80), (x0 + 120, 80), (x0 + 120, -80), (x0 + 260, -80)]],
    ):
        dz = float(rng.uniform(0.05, 0.5)) * (1 if rng.uniform() < 0.5 else -1)
        buildings += walls_to_buildings(wall, t, build, rng, angle, height=round(ALTITUDE + dz, 3))
    return scenario(
        f"heights {seed}", f"walls within 0.5 m of the altitude, {build}", buildings, (x0 + 200, 0.0), angle, rng
    )


def near_wall(seed: int) -> dict:
    """Start and target each at rho plus a drawn delta (0.2-5 m) from a wall, a wall between.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 12])
    angle, build, t = draw_walls(rng)
    d_start, d_target = (float(v) for v in rng.uniform(0.2, 5.0, 2))
    x_wall = RHO + d_start + t / 2  # the first wall's centre line: its face rho + d_start from the start
    far = float(rng.uniform(160, 260))
    length = float(rng.uniform(120, 240))
    walls = [[(x_wall, -length / 2), (x_wall, length / 2)], [(far, -length / 2), (far, length / 2)]]
    target = (far + t / 2 + RHO + d_target, float(rng.uniform(-0.3, 0.3)) * length)
    return scenario(
        f"near_wall {seed}",
        f"start {d_start:.2f} m and target {d_target:.2f} m beyond rho from walls, {build}",
        walls_to_buildings(walls, t, build, rng, angle),
        target,
        angle,
        rng,
    )


def long_trip(seed: int) -> dict:
    """A town of 200+ buildings crossed over 2 km or more.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    from uavplan.mapping.scenes.synthetic_worlds import town_scenario

    rng = np.random.default_rng([seed, 13])
    east = float(rng.uniform(2000, 2600))
    raw = town_scenario(
        int(rng.integers(0, 2**31)),
        blocks=int(east // 110) + 2,
        target_east_m=east,
        buildings_per_block=(2, 5),
        name=f"long_trip {seed}",
    )
    raw["battery_j"] = 3_000_000
    return _target_in_the_clear(raw, rng)


def _target_in_the_clear(raw: dict, rng: np.random.Generator) -> dict:
    """The scene with its target moved north or south along its street until it is at least
    3 rho from every building (a long trip tests the distance, not a target walled in)."""
    from uavplan.mapping.geodesy import LocalFrame

    every = shapely.union_all([_building_shape(b) for b in raw["buildings"]])
    frame = LocalFrame(raw["origin"]["lon"], raw["origin"]["lat"])
    x, y = frame.xy((raw["target"]["lon"], raw["target"]["lat"]))
    for dy in sorted(np.arange(-300.0, 300.0, 2.0), key=abs):
        if every.distance(shapely.Point(x, y + dy)) >= 3 * RHO:
            raw["target"] = lat_lon(x, y + dy)
            break
    return raw


def wind(seed: int) -> dict:
    """A trap of another family in a wind of up to 6 m/s from a drawn direction.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    rng = np.random.default_rng([seed, 14])
    base = (u_trap, long_wall, comb, dead_end)[int(rng.integers(4))](int(rng.integers(0, 2**31)))
    speed, heading = float(rng.uniform(2.0, 6.0)), float(rng.uniform(0, 2 * math.pi))
    base["wind"] = [round(speed * math.cos(heading), 3), round(speed * math.sin(heading), 3)]
    base["name"] = f"wind {seed} ({base['name']})"
    return base


def tour(seed: int) -> dict:
    """3 to 6 destinations in a town, each 3 rho from the tall buildings and rho from the low ones.

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario.
    """
    from uavplan.mapping.scenes.synthetic_worlds import town_scenario

    rng = np.random.default_rng([seed, 15])
    raw = town_scenario(int(rng.integers(0, 2**31)), name=f"tour {seed}")
    tall = shapely.union_all([_building_shape(b) for b in raw["buildings"] if b["height"] >= raw["altitude"]])
    every = shapely.union_all([_building_shape(b) for b in raw["buildings"]])
    places: list[np.ndarray] = []
    while len(places) < int(rng.integers(3, 7)) or len(places) < 3:
        p = rng.uniform([-50, -250], [700, 250])
        if (
            tall.distance(shapely.Point(p)) > 3 * RHO
            and every.distance(shapely.Point(p)) > RHO  # a destination is never inside a (low) building
            and all(np.hypot(*(p - q)) > 80 for q in places)
            and np.hypot(*p) > 80
        ):
            places.append(p)
    raw.pop("target", None)
    raw["targets"] = [{**lat_lon(float(p[0]), float(p[1])), "name": f"place {k}"} for k, p in enumerate(places)]
    raw["battery_j"] = 3_000_000
    return raw


def battery(seed: int) -> dict:
    """A trap whose battery is drawn from 0.85-0.99 (too little for the shortest way there and
    back) or 3-4 times (enough for a strategy that does not know the way: ``AMPLE``) the energy of
    twice the omniscient optimum; the label says which (``mapping.scenes.labels``).

    Parameters
    ----------
    seed : int
        The random seed.

    Returns
    -------
    dict
        The scenario, with ``battery_factor`` in its description.
    """
    from uavplan.mapping.scenes.labels import optimum_length_m

    rng = np.random.default_rng([seed, 16])
    base = (long_wall, u_trap, courtyard)[int(rng.integers(3))](int(rng.integers(0, 2**31)))
    optimum = optimum_length_m(base)
    if optimum is None:  # a closed courtyard: a nominal 500 m (the label weighs the battery against
        # the lap a proof needs: labels.proof_lap_m)
        optimum = 500.0
    factor = float(rng.uniform(0.85, 0.99)) if rng.uniform() < 0.5 else float(rng.uniform(3.0, 4.0))
    base["battery_j"] = round(2 * optimum * base["energy_per_m"] * factor, 1)
    base["name"] = f"battery {seed} ({base['name']})"
    base["description"] = f"{base['description']}; battery {factor:.2f} x the shortest way there and back"
    return base


def _building_shape(b: dict) -> BaseGeometry:
    """A file-form building's footprint (GEOS), read by the scenario's own parser."""
    return parse_building(b, None, "building").to_shapely()


FAMILIES: dict[str, Callable[[int], dict]] = {
    "maze": maze,
    "gap": gap,
    "u": u_trap,
    "double_u": double_u,
    "comb": comb,
    "spiral": spiral,
    "dead_end": dead_end,
    "long_wall": long_wall,
    "ring": ring,
    "courtyard": courtyard,
    "heights": heights,
    "near_wall": near_wall,
    "long_trip": long_trip,
    "wind": wind,
    "tour": tour,
    "battery": battery,
}
"""family name -> ``scene(seed)``."""
