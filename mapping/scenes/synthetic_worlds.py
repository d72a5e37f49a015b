"""Seeded random worlds of rectangles, for tests, benchmarks and experiments.

``random_rectangle_world(n)`` spreads n rectangles over a square whose side grows with
sqrt(n), so the covered share of the area stays constant (10 % by default): the N = 10 ... 3000
series of the planner benchmark compares like with like.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from uavplan.mapping.obstacle_map import ObstacleMap, PolygonObstacle, box_ring
from uavplan.mapping.points import xy as point_xy
from uavplan.mapping.rectangle import Rectangle
from uavplan.mapping.world_file import PlanningProblem


def random_rectangle_world(
    n: int,
    seed: int = 0,
    *,
    coverage: float = 0.10,
    rho: float = 10.0,
    speed: float = 7.0,
    size_range: tuple[float, float] = (20.0, 100.0),
    bounded: bool = True,
) -> PlanningProblem:
    """n random rectangles (sizes uniform in ``size_range`` m, any angle) at constant density.

    Start and goal sit near opposite corners, with 3 rho of margin kept free around them
    (rectangles that would come closer are drawn again).

    Parameters
    ----------
    n : int
        How many rectangles.
    seed : int
        The random seed (nothing else random is read).
    coverage : float
        The share of the area the rectangles cover (sets the area).
    rho : float
        The safety distance rho (m).
    speed : float
        Cruise speed (m/s).
    size_range : tuple of float
        Smallest and largest side (m).
    bounded : bool
        Whether the area's box is the boundary.

    Returns
    -------
    PlanningProblem
        The world, start and goal.
    """
    rng = np.random.default_rng(seed)
    lo, hi = size_range
    mean_area = ((lo + hi) / 2.0) ** 2
    side = math.sqrt(n * mean_area / coverage) + 2 * hi
    start = np.array([4 * rho, 4 * rho])
    goal = np.array([side - 4 * rho, side - 4 * rho])
    rects: list[Rectangle] = []
    while len(rects) < n:
        w, length = rng.uniform(lo, hi, 2)
        c = rng.uniform(0, side, 2)
        r = Rectangle((float(c[0]), float(c[1])), float(w), float(length), float(rng.uniform(0, math.pi)))
        reach = math.hypot(w, length) / 2 + 3 * rho
        if np.hypot(*(c - start)) < reach or np.hypot(*(c - goal)) < reach:
            continue
        rects.append(r)
    boundary = box_ring(0.0, 0.0, side, side) if bounded else None
    return PlanningProblem(ObstacleMap(tuple(rects), (), boundary), tuple(start), tuple(goal), rho, speed)


PAPER_START = (10.0, 50.0)
PAPER_GOALS = tuple((float(c), float(c)) for c in (2500, 5000, 7500, 10000, 12500, 15000, 17500, 19000))
"""Table III: the eight destinations, all from the start (10, 50)."""


def paper_like_world(
    goal: tuple[float, float] = PAPER_GOALS[-1], seed: int = 19, area: float = 20000.0, height: float | None = None
) -> PlanningProblem:
    """19 rectangles in a 20000 m x 20000 m area obstructing the diagonal (paper Table II, III).

    The paper does not publish its obstacles; these are drawn (seeded) along the diagonal that
    every Table III destination lies on, 300-2500 m a side, so each start-goal line is
    obstructed. Every Table III goal and the start keep at least 3 rho from all obstacles.
    The start is exactly rho from the area's west edge, as (10, 50) is with rho = 10 m.

    ``area`` (m, the square's side; ``height`` for a rectangle) scales the layout, the
    obstacles and the goal together (rho and the start stay), for the paper's figure 15
    question: does plan time depend on the size of the area?

    Parameters
    ----------
    goal : tuple of float
        B (m), on the diagonal.
    seed : int
        The random seed (nothing else random is read).
    area : float
        The square's side (m).
    height : float, optional
        The area's extent north (m) for a rectangular area (default: ``area``).

    Returns
    -------
    PlanningProblem
        The world, the start (10, 50) (not scaled) and ``goal`` (scaled with the area), rho 10 m.
    """
    rho = 10.0
    height = area if height is None else height
    kx, ky = area / 20000.0, height / 20000.0
    k = math.sqrt(kx * ky)
    rng = np.random.default_rng(seed)
    goal = (goal[0] * kx, goal[1] * ky)
    ends = np.array([PAPER_START, *PAPER_GOALS]) * np.array([[1.0, 1.0]] + [[kx, ky]] * len(PAPER_GOALS))
    rects: list[Rectangle] = []
    while len(rects) < 19:
        along = rng.uniform(1200.0, 18500.0)
        across = rng.uniform(-1500.0, 1500.0)
        c = np.array([(along - across) * kx, (along + across) * ky])
        w, length = rng.uniform(300.0, 2500.0, 2) * k
        r = Rectangle((float(c[0]), float(c[1])), float(w), float(length), float(rng.uniform(0, math.pi)))
        if np.min(np.hypot(*(ends - c).T)) < math.hypot(w, length) / 2 + 3 * rho:
            continue
        if not (np.all(r.corners() > 0) and np.all(r.corners() < [area, height])):
            continue
        rects.append(r)
    boundary = box_ring(0.0, 0.0, area, height)
    return PlanningProblem(ObstacleMap(tuple(rects), (), boundary), PAPER_START, point_xy(goal), rho, 7.0)


def synthetic_city(
    n_buildings: int = 2000, seed: int = 0, *, rho: float = 10.0, street: float = 30.0
) -> PlanningProblem:
    """A Manhattan-like city: square blocks of 4 buildings each, streets ``street`` m wide.

    Buildings are 20-40 m a side with a little jitter in size and angle (up to 5 degrees), so the
    streets stay wider than 2 rho and the city is crossable. Start and goal are street
    crossings at opposite corners.

    Parameters
    ----------
    n_buildings : int
        How many buildings (rounded to whole blocks of 4).
    seed : int
        The random seed (nothing else random is read).
    rho : float
        The safety distance rho (m).
    street : float
        Street width (m).

    Returns
    -------
    PlanningProblem
        The city, start and goal at opposite corners.
    """
    rng = np.random.default_rng(seed)
    block = 90.0  # m, 2 x 2 buildings per block
    per_side = max(1, math.ceil(math.sqrt(n_buildings / 4)))
    pitch = block + street
    rects: list[Rectangle] = []
    for bx in range(per_side):
        for by in range(per_side):
            x0, y0 = street + bx * pitch, street + by * pitch
            for qx in (0, 1):
                for qy in (0, 1):
                    if len(rects) >= n_buildings:
                        break
                    w, length = rng.uniform(20.0, 40.0, 2)
                    c = (
                        x0 + block / 4 + qx * block / 2 + rng.uniform(-1, 1),
                        y0 + block / 4 + qy * block / 2 + rng.uniform(-1, 1),
                    )
                    rects.append(
                        Rectangle(
                            (float(c[0]), float(c[1])), float(w), float(length), float(rng.uniform(-0.087, 0.087))
                        )
                    )
    side = street + per_side * pitch
    start, goal = (street / 2, street / 2), (side - street / 2, side - street / 2)
    return PlanningProblem(ObstacleMap(tuple(rects), (), box_ring(0.0, 0.0, side, side)), start, goal, rho, 7.0)


def turn_world(turn_deg: float, *, rho: float = 10.0, speed: float = 7.0, leg: float = 250.0) -> PlanningProblem:
    """Five obstacles, built so the shortest path turns by ``turn_deg`` at one vertex (figure 10).

    The path comes in along +x to the vertex P = (0, 0) and leaves at ``turn_deg`` to the left.
    A 300 m block fills the inside of the turn with its corner rho*sqrt(2) from P along the
    turn's inner bisector, so P is the block's mitre interest point, the path only touches it
    there, and going round its far side is much longer; four more rectangles stand on the
    outside of the turn, clear of the path, as in the paper's figure.

    Parameters
    ----------
    turn_deg : float
        The turn at P (degrees, 0-180).
    rho : float
        The safety distance rho (m).
    speed : float
        Cruise speed (m/s).
    leg : float
        The length of the legs before and after P (m).

    Returns
    -------
    PlanningProblem
        The world, start and goal.
    """
    theta = math.radians(turn_deg)
    d1, d2 = np.array([1.0, 0.0]), np.array([math.cos(theta), math.sin(theta)])
    b = (d2 - d1) / np.linalg.norm(d2 - d1) if turn_deg > 0 else np.array([0.0, 1.0])
    side = 300.0
    corner = rho * math.sqrt(2) * b
    center = corner + side / math.sqrt(2) * b
    square = Rectangle((float(center[0]), float(center[1])), side, side, math.atan2(b[1], b[0]) - math.pi / 4)
    start, goal = -leg * d1, leg * d2
    out1, out2 = np.array([d1[1], -d1[0]]), np.array([d2[1], -d2[0]])  # the outside of the turn
    others = [
        Rectangle(point_xy(-0.7 * leg * d1 + 60 * out1), 50.0, 30.0, 0.3),
        Rectangle(point_xy(-0.3 * leg * d1 + 75 * out1), 35.0, 60.0, -0.2),
        Rectangle(point_xy(0.35 * leg * d2 + 70 * out2), 45.0, 25.0, 0.6),
        Rectangle(point_xy(0.7 * leg * d2 + 60 * out2), 30.0, 40.0, 1.1),
    ]
    return PlanningProblem(ObstacleMap((square, *others)), point_xy(start), point_xy(goal), rho, speed)


def obstructed_world(
    n: int, seed: int, *, side: float = 1000.0, rho: float = 10.0, speed: float = 7.0
) -> PlanningProblem:
    """n rectangles (40-200 m, any angle) in a ``side`` square, the start-goal diagonal obstructed.

    For the APF comparison (figures 8 and 9): half the rectangles are drawn near the diagonal
    so that they stand in the direct path; start and goal keep 3 rho from every obstacle (the
    goal far enough for APF's field to have its minimum there, as the paper requires).

    Parameters
    ----------
    n : int
        How many rectangles.
    seed : int
        The random seed (nothing else random is read).
    side : float
        The square's side (m).
    rho : float
        The safety distance rho (m).
    speed : float
        Cruise speed (m/s).

    Returns
    -------
    PlanningProblem
        The world, start and goal at opposite corners.
    """
    rng = np.random.default_rng(seed)
    start, goal = np.array([0.05 * side, 0.05 * side]), np.array([0.95 * side, 0.95 * side])
    rects: list[Rectangle] = []
    while len(rects) < n:
        if len(rects) < n // 2:
            t = rng.uniform(0.15, 0.85)
            c = start + t * (goal - start) + rng.uniform(-0.08, 0.08, 2) * side
        else:
            c = rng.uniform(0.0, side, 2)
        w, length = rng.uniform(40.0, 200.0, 2)
        r = Rectangle((float(c[0]), float(c[1])), float(w), float(length), float(rng.uniform(0, math.pi)))
        reach = math.hypot(w, length) / 2 + 3 * rho
        if np.hypot(*(c - start)) < reach or np.hypot(*(c - goal)) < reach:
            continue
        rects.append(r)
    return PlanningProblem(
        ObstacleMap(tuple(rects), (), box_ring(0.0, 0.0, side, side)), tuple(start), tuple(goal), rho, speed
    )


def town_scenario(
    seed: int = 0,
    *,
    blocks: int = 6,
    target_east_m: float = 700.0,
    name: str | None = None,
    buildings_per_block: tuple[int, int] = (2, 5),
) -> dict:
    """A seeded synthetic town in the scenario file form (docs/ARCHITECTURE.md): a grid of blocks with
    ``buildings_per_block`` [lo, hi) buildings each (2-4 by default), 8-45 m tall (some below
    the 15 m flight altitude), streets 30-40 m
    wide, the start at the origin on a street crossing and the target ``target_east_m`` east
    and a little north, several 150 m horizons away.

    Parameters
    ----------
    seed : int
        The random seed (nothing else random is read).
    blocks : int
        Blocks along the way.
    target_east_m : float
        The target's distance east of the start (m).
    name : str, optional
        The scenario's name (default: from the seed).
    buildings_per_block : tuple of int
        [lo, hi) buildings per block.

    Returns
    -------
    dict
        The scenario in its file form.
    """
    rng = np.random.default_rng(seed)
    pitch = 110.0  # block + street
    buildings = []
    for bx in range(-1, blocks):
        for by in range(-2, 3):
            x0, y0 = 20.0 + bx * pitch, -55.0 + by * pitch
            for _ in range(int(rng.integers(*buildings_per_block))):
                w, length = rng.uniform(12.0, 35.0, 2)
                cx, cy = x0 + rng.uniform(w / 2, 75 - w / 2), y0 + rng.uniform(length / 2, 75 - length / 2)
                buildings.append(
                    {
                        "center": [round(float(cx), 2), round(float(cy), 2)],
                        "width": round(float(w), 2),
                        "length": round(float(length), 2),
                        "angle_deg": round(float(rng.uniform(-8, 8)), 2),
                        "height": round(float(rng.uniform(8.0, 45.0)), 1),
                    }
                )
    origin = {"lat": 48.8566, "lon": 2.3522}
    ty = float(rng.uniform(-20.0, 20.0))
    target_lat = origin["lat"] + ty / 111_200.0
    target_lon = origin["lon"] + target_east_m / (111_320.0 * math.cos(math.radians(origin["lat"])))
    scenario = {
        "name": name or f"synthetic town {seed}",
        "origin": origin,
        "start": [0.0, 0.0],
        "target": {"lat": target_lat, "lon": target_lon},
        "rho": 10,
        "speed": 7,
        "altitude": 15,
        "horizon": 150,
        "battery_j": 400000,
        "energy_per_m": 80,
        "seed": seed,
        "buildings": buildings,
    }
    return scenario


POLYGON_SHAPES = ("circle", "comb", "star")


def polygon_sides_world(shape: str, sides: int, *, rho: float = 10.0, speed: float = 7.0) -> PlanningProblem:
    """One polygon of about ``sides`` sides across the way (the planner's many-sided case: real
    footprints, the mission's blocked regions): a ``circle`` (regular polygon, 200 m radius), a
    ``comb`` (teeth 4 m wide and 40 m long, 4 m apart, on a 600 m bar: the way goes round its
    end) or a ``star`` (spikes of 200 m and 120 m radius alternating). Start and goal on either
    side, in a bounded box.

    Parameters
    ----------
    shape : {"circle", "comb", "star"}
        The polygon's form.
    sides : int
        About how many sides.
    rho : float
        The safety distance rho (m).
    speed : float
        Cruise speed (m/s).

    Returns
    -------
    PlanningProblem
        The world, start and goal on either side.
    """
    if shape not in POLYGON_SHAPES:
        raise ValueError(f"shape must be one of {POLYGON_SHAPES}, got {shape!r}")
    if shape in ("circle", "star"):
        k = max(3, sides if shape == "circle" else 2 * max(2, sides // 2))
        ang = np.linspace(0.0, 2 * math.pi, k, endpoint=False)
        radius = np.full(k, 200.0) if shape == "circle" else np.where(np.arange(k) % 2 == 0, 200.0, 120.0)
        ring = tuple(zip((radius * np.cos(ang)).tolist(), (radius * np.sin(ang)).tolist()))
        start, goal, box = (-320.0, 5.0), (320.0, -5.0), (-400.0, -400.0, 400.0, 400.0)
    else:
        teeth = max(1, (sides - 2) // 4)
        pitch = 8.0
        width = teeth * pitch
        pts = [(0.0, 0.0), (width, 0.0), (width, 10.0)]
        for t in reversed(range(teeth)):  # leftwards along the bar, up and down each tooth
            x = t * pitch
            pts += [(x + 4.0, 10.0), (x + 4.0, 50.0), (x, 50.0)] + ([(x, 10.0)] if t else [])
        ring = tuple(pts)
        start, goal = (width / 2, -40.0), (width / 2 + 2.0, 90.0)
        box = (-100.0, -100.0, width + 100.0, 200.0)
    poly = shapely.Polygon(ring)
    if not poly.is_valid:
        raise ValueError(f"{shape} of {sides} sides is not a simple polygon")
    return PlanningProblem(ObstacleMap((), (PolygonObstacle(ring),), box_ring(*box)), start, goal, rho, speed)


def tiny_obstacles_world(
    n: int, seed: int = 0, *, side_m: float = 0.5, spacing_m: float = 5.0, rho: float = 1.0, speed: float = 7.0
) -> PlanningProblem:
    """n squares of ``side_m`` at seeded random places, one per ``spacing_m``^2 on average (about
    1 % of the ground), rho 1 m: many small obstacles (poles, trees); start and goal at opposite
    corners, kept 3 rho clear.

    Parameters
    ----------
    n : int
        How many squares.
    seed : int
        The random seed (nothing else random is read).
    side_m : float
        A square's side (m).
    spacing_m : float
        The mean spacing (m): the area is ``n * spacing_m ** 2``.
    rho : float
        The safety distance rho (m).
    speed : float
        Cruise speed (m/s).

    Returns
    -------
    PlanningProblem
        The world, start and goal at opposite corners.
    """
    rng = np.random.default_rng(seed)
    extent = math.sqrt(n) * spacing_m
    start, goal = np.array([2 * rho, 2 * rho]), np.array([extent - 2 * rho, extent - 2 * rho])
    centres = rng.uniform(0.0, extent, (n, 2))
    far = (np.hypot(*(centres - start).T) > 3 * rho + side_m) & (np.hypot(*(centres - goal).T) > 3 * rho + side_m)
    rects = tuple(Rectangle((float(x), float(y)), side_m, side_m) for x, y in centres[far])
    return PlanningProblem(
        ObstacleMap(rects, (), box_ring(-rho * 2, -rho * 2, extent + 2 * rho, extent + 2 * rho)),
        tuple(start),
        tuple(goal),
        rho,
        speed,
    )
