"""Independent checks used across the tests: nothing here calls the planner's own kernels.

- :func:`shapely_clearance`: the path's distance to every obstacle side and area, by GEOS.
- :func:`brute_force_length`: the paper's graph built the slow, obvious way (eq. 13's points
  from angles as the paper states them, GEOS distances over every vertex pair and side),
  searched with networkx's Dijkstra.
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import shapely
from hypothesis import assume
from hypothesis import strategies as st

from uavplan.mapping import ObstacleMap, PlanningProblem, PolygonObstacle, Rectangle
from uavplan.mapping.obstacle_map import box_ring

RHO_RTOL = 1e-9
"""The README's promise, as a literal (not the planner's constant): every path keeps
``d >= rho (1 - 1e-9)`` from every obstacle side."""


def with_changes(base: dict, **changes) -> dict:
    """A deep copy of a JSON object with keys replaced, or removed where the value is KeyError."""
    import copy

    out = copy.deepcopy(base)
    for key, value in changes.items():
        if value is KeyError:
            out.pop(key)
        else:
            out[key] = value
    return out


def shapely_clearance(problem: PlanningProblem, path) -> float:
    """Smallest GEOS distance from the path polyline to any obstacle side or obstacle area."""
    line = shapely.LineString(path) if len(path) > 1 else shapely.Point(path[0])
    sides = [shapely.LineString([s[:2], s[2:]]) for s in problem.obstacle_map.segments()]
    areas = list(problem.obstacle_map.obstacle_geometries())
    geoms = sides + areas
    return float(min(shapely.distance(line, g) for g in geoms)) if geoms else math.inf


def assert_safe(problem: PlanningProblem, result) -> None:
    """The contract: starts at A, ends at B, and keeps rho from everything (checked by GEOS)."""
    assert tuple(result.path[0]) == tuple(problem.start)
    assert tuple(result.path[-1]) == tuple(problem.goal)
    clearance = shapely_clearance(problem, result.path)
    assert clearance >= problem.rho * (1 - RHO_RTOL) - 1e-9, clearance
    if math.isfinite(clearance):
        assert abs(result.min_clearance_m - clearance) <= 1e-6 * max(1.0, clearance)
    else:
        assert result.min_clearance_m == math.inf
    if problem.obstacle_map.boundary is not None:
        inner = shapely.Polygon(problem.obstacle_map.boundary)
        assert inner.covers(shapely.LineString(result.path)) or len(result.path) == 1


def paper_interest_points(segments, rho: float) -> list[tuple[float, float]]:
    """Eq. (13) as the paper words it: from each end of a side, rho * sqrt(2) along the side's
    direction pointing away from the side, turned by -45 and +45 degrees (angles, no vectors)."""
    out = []
    reach = rho * math.sqrt(2.0)
    for x1, y1, x2, y2 in segments:
        if (x1, y1) == (x2, y2):
            continue
        heading = math.atan2(y2 - y1, x2 - x1)
        for (x, y), away in (((x1, y1), heading + math.pi), ((x2, y2), heading)):
            for turn in (-math.pi / 4, math.pi / 4):
                out.append((x + reach * math.cos(away + turn), y + reach * math.sin(away + turn)))
    return out


def brute_force_length(problem: PlanningProblem) -> float:
    """Dijkstra length (m) on the full graph of eq. (13) points and eq. (9) edges; inf if none.

    Every distance is GEOS's (shapely: an STRtree asked which sides lie within rho of each
    point and each vertex pair's segment, all pairs at once), none the planner's kernels."""
    segs = problem.obstacle_map.segments().tolist()
    sides = shapely.linestrings([[s[:2], s[2:]] for s in segs]) if segs else np.array([])
    floor_d = problem.rho * (1 - RHO_RTOL)
    boundary = None if problem.obstacle_map.boundary is None else shapely.Polygon(problem.obstacle_map.boundary)
    tree = shapely.STRtree(sides)

    def clear(geoms: np.ndarray) -> np.ndarray:
        """Which of ``geoms`` keep at least ``floor_d`` from every side."""
        ok = np.ones(len(geoms), bool)
        if len(sides) and len(geoms):
            # dwithin is <=, eq. (9) is >=: a geometry at the floor itself (to 1e-12) stays admissible
            near, _ = tree.query(geoms, predicate="dwithin", distance=floor_d * (1 - 1e-12))
            ok[near] = False
        return ok

    candidates = paper_interest_points(segs, problem.rho)
    if candidates:
        keep = clear(shapely.points(candidates))
        if boundary is not None:
            keep &= shapely.contains_xy(boundary, *np.array(candidates).T)
        candidates = [p for p, k in zip(candidates, keep) if k]
    pts = [tuple(problem.start), tuple(problem.goal), *candidates]
    i, j = np.triu_indices(len(pts), k=1)
    xy = np.array(pts, float)
    ok = clear(shapely.linestrings(np.stack([xy[i], xy[j]], axis=1)))
    lengths = np.hypot(*(xy[i] - xy[j]).T)
    return shortest_length(len(pts), zip(i[ok].tolist(), j[ok].tolist(), lengths[ok].tolist()))


def shortest_length(n: int, edges) -> float:
    """networkx Dijkstra from vertex 0 to vertex 1 over ``edges`` ((i, j, length) triples)
    among ``n`` vertices: the length (m), or inf when they are not joined."""
    graph = nx.Graph()
    graph.add_nodes_from(range(n))
    graph.add_weighted_edges_from(edges)
    try:
        return nx.dijkstra_path_length(graph, 0, 1)
    except nx.NetworkXNoPath:
        return math.inf


def endpoint_clear(obstacle_map: ObstacleMap, point, rho: float) -> bool:
    """GEOS: the point keeps 1.01 rho from every obstacle and lies inside the boundary."""
    p = shapely.Point(point)
    if obstacle_map.boundary is not None and shapely.Polygon(obstacle_map.boundary).exterior.distance(p) < 1.01 * rho:
        return False
    if obstacle_map.boundary is not None and not shapely.Polygon(obstacle_map.boundary).contains(p):
        return False
    return all(g.distance(p) >= 1.01 * rho for g in obstacle_map.obstacle_geometries())


@st.composite
def rectangle_worlds(draw, max_rectangles: int = 5, size: float = 300.0):
    """Random worlds: 0-5 rectangles (overlaps and touches allowed), random rho, start, goal."""
    n = draw(st.integers(0, max_rectangles))
    coord = st.floats(0.0, size, allow_nan=False)
    rects = tuple(
        Rectangle(
            (draw(coord), draw(coord)),
            draw(st.floats(2.0, 90.0)),
            draw(st.floats(2.0, 90.0)),
            draw(st.floats(0.0, math.pi)),
        )
        for _ in range(n)
    )
    rho = draw(st.sampled_from([1.0, 5.0, 10.0, 15.0]))
    boundary = box_ring(-60.0, -60.0, size + 60.0, size + 60.0) if draw(st.booleans()) else None
    m = ObstacleMap(rects, (), boundary)
    start = (draw(coord), draw(coord))
    goal = (draw(coord), draw(coord))
    assume(endpoint_clear(m, start, rho) and endpoint_clear(m, goal, rho))
    return PlanningProblem(m, start, goal, rho, draw(st.sampled_from([5.0, 7.0])))


def mitre_oracle_length(problem: PlanningProblem) -> float:
    """Shortest path length (m) over an exact visibility graph that shares nothing with eq. (13):
    vertices are the corners of each rectangle grown by rho with mitred joins (GEOS
    ``buffer(rho, join_style="mitre")``), and of the boundary box shrunk the same way; an edge
    is kept when its GEOS distance to every rectangle is at least rho (a hair more, so that it
    is certainly admissible for eq. 9) and it stays inside the boundary. Each mitre corner is
    one of the paper's interest points, so the planner's path is never longer; a deliberate
    error in the offset of eq. (13) makes it longer, or lose paths (a planted 5 % error was
    caught). Rectangle worlds only (a polygon's eq. 13 points are not its mitre corners)."""
    m = problem.obstacle_map
    assert not m.polygons, "rectangle worlds only"
    rho = problem.rho
    strict = rho * (1 + 1e-7)
    shapes = [shapely.Polygon(r.corners()) for r in m.rectangles]
    corners = [
        c for s in shapes for c in list(s.buffer(rho, join_style="mitre", mitre_limit=10.0).exterior.coords)[:-1]
    ]
    box = None if m.boundary is None else shapely.Polygon(m.boundary)
    if box is not None:
        corners += list(box.buffer(-rho, join_style="mitre", mitre_limit=10.0).exterior.coords)[:-1]

    def clear(geom) -> bool:
        if any(s.distance(geom) < strict for s in shapes):
            return False
        return box is None or (box.covers(geom) and box.exterior.distance(geom) >= strict)

    pts = [tuple(problem.start), tuple(problem.goal)] + [tuple(c) for c in corners if clear(shapely.Point(c))]
    segments = ((i, j, shapely.LineString([pts[i], pts[j]])) for i in range(len(pts)) for j in range(i + 1, len(pts)))
    return shortest_length(len(pts), ((i, j, seg.length) for i, j, seg in segments if clear(seg)))


@st.composite
def hard_rectangle_worlds(draw, size: float = 300.0):
    """Worlds built to be hard, not drawn at random: the straight line blocked, pieces that
    touch, a gap of exactly 2 rho, or the goal walled in (each drawn with random sizes)."""
    rho = draw(st.sampled_from([2.0, 5.0, 10.0]))
    kind = draw(st.sampled_from(["blocked", "touching", "gap_2rho", "enclosed"]))
    start, goal = (20.0, size / 2), (size - 20.0, size / 2)
    jitter = st.floats(-30.0, 30.0)
    if kind == "blocked":
        rects = [
            Rectangle(
                (size / 2 + draw(jitter), size / 2 + draw(jitter)),
                draw(st.floats(10, 60)),
                draw(st.floats(80, 200)),
                draw(st.floats(0, math.pi)),
            )
        ]
    elif kind == "touching":
        w, length = draw(st.floats(20, 60)), draw(st.floats(60, 160))
        cx, cy = size / 2 + draw(jitter), size / 2 + draw(jitter)
        rects = [
            Rectangle((cx, cy), w, length),
            Rectangle((cx + w, cy + draw(st.floats(-length / 2, length / 2))), w, length),
        ]
    elif kind == "gap_2rho":
        length = draw(st.floats(120, 260))
        gap = 2 * rho * draw(st.sampled_from([1.0, 1.0 + 1e-9, 1.001, 1.05]))
        rects = [
            Rectangle((size / 2, size / 2 + gap / 2 + length / 2), 20.0, length),
            Rectangle((size / 2, size / 2 - gap / 2 - length / 2), 20.0, length),
        ]
    else:
        gx, gy = goal
        r = draw(st.floats(3 * rho, 60.0))
        t = draw(st.floats(4.0, 15.0))
        rects = [
            Rectangle((gx - 0, gy + r), 2 * r + t, t),
            Rectangle((gx, gy - r), 2 * r + t, t),
            Rectangle((gx + r, gy), t, 2 * r + t),
            Rectangle((gx - r, gy), t, 2 * r + t),
        ]
        if draw(st.booleans()):  # an opening in the west wall, from narrower to wider than 2 rho
            opening = 2 * rho * draw(st.sampled_from([0.9, 1.2, 2.0]))
            span = 2 * r + t
            piece = (span - opening) / 2  # each half of the west wall beside the opening
            rects[3:] = [
                Rectangle((gx - r, gy + (opening + span) / 4), t, piece),
                Rectangle((gx - r, gy - (opening + span) / 4), t, piece),
            ]
    boundary = box_ring(-60.0, -60.0, size + 60.0, size + 60.0) if draw(st.booleans()) else None
    m = ObstacleMap(tuple(rects), (), boundary)
    assume(endpoint_clear(m, start, rho) and endpoint_clear(m, goal, rho))
    if kind == "blocked":  # by construction nearly always; GEOS decides
        line = shapely.LineString([start, goal])
        assume(any(shapely.Polygon(r.corners()).distance(line) < rho for r in rects))
    return kind, PlanningProblem(m, start, goal, rho, 7.0)


def polygon_visibility_length(problem: PlanningProblem, forbidden, inner_box) -> float:
    """Shortest path length (m) from start to goal whose interior never enters ``forbidden``'s
    interior and stays in ``inner_box`` (if any): GEOS relate on every vertex pair, networkx."""
    pts = [tuple(problem.start), tuple(problem.goal)]
    geoms = list(getattr(forbidden, "geoms", [forbidden])) if forbidden is not None and not forbidden.is_empty else []
    for g in geoms:
        for ring in [g.exterior, *g.interiors]:
            pts += [tuple(c) for c in list(ring.coords)[:-1]]
    if inner_box is not None:
        pts += [tuple(c) for c in list(inner_box.exterior.coords)[:-1]]
    i, j = np.triu_indices(len(pts), 1)
    p = np.asarray(pts)
    lines = shapely.linestrings(np.stack([p[i], p[j]], axis=1))
    ok = np.ones(len(lines), dtype=bool)
    if geoms:
        ok &= ~shapely.relate_pattern(lines, forbidden, "T********")
    if inner_box is not None:
        ok &= shapely.covers(inner_box.buffer(1e-9), lines)
    return shortest_length(len(pts), ((int(a), int(b), line.length) for a, b, line in zip(i[ok], j[ok], lines[ok])))


def exact_bracket(problem: PlanningProblem, quad_segs: int = 16) -> tuple[float, float]:
    """Lower and upper bounds (m) of the true shortest rho-keeping path, by exact polygon
    visibility graphs round each obstacle grown by rho as GEOS polygons: inscribed (vertices on
    the arcs, chords inside: less is forbidden, a lower bound) and circumscribed (radius
    rho / cos(pi / (4 quad_segs)), chords outside the discs: more is forbidden, an upper bound).
    Independent of ``planning.exact.method``."""
    m = problem.obstacle_map
    shapes = list(m.obstacle_geometries())
    box = None if m.boundary is None else shapely.Polygon(m.boundary)
    inner_box = None if box is None else box.buffer(-problem.rho, join_style="mitre")
    grow_out = problem.rho / math.cos(math.pi / (4 * quad_segs))
    low = (
        shapely.union_all([s.buffer(problem.rho * (1 - 1e-9), quad_segs=quad_segs) for s in shapes]) if shapes else None
    )
    high = shapely.union_all([s.buffer(grow_out * (1 + 1e-9), quad_segs=quad_segs) for s in shapes]) if shapes else None
    return polygon_visibility_length(problem, low, inner_box), polygon_visibility_length(problem, high, inner_box)


@st.composite
def many_sided_worlds(draw):
    """One ring of 20-120 sides round the origin, radii drawn per corner (star-shaped, often
    far from convex), optionally a hole of the same kind (a courtyard: vertices inside it see
    the hole's ring all round them), rho 2-10 m."""
    k = draw(st.integers(20, 120))
    if draw(st.booleans()):
        radii = np.array(draw(st.lists(st.floats(60.0, 200.0), min_size=k, max_size=k)))
    else:  # a regular polygon: one convex obstacle of more sides than one cone is worth
        radii = np.full(k, draw(st.floats(60.0, 200.0)))
    ang = np.linspace(0, 2 * math.pi, k, endpoint=False)
    outer = [(float(r * math.cos(a)), float(r * math.sin(a))) for r, a in zip(radii, ang)]
    holes = ()
    if draw(st.booleans()):
        inner = 0.25 * radii.min()
        hr = np.array(draw(st.lists(st.floats(0.5 * inner, inner), min_size=k, max_size=k)))
        holes = ([(float(r * math.cos(a)), float(r * math.sin(a))) for r, a in zip(hr, ang[::-1])],)
        holes = tuple(tuple(h) for h in holes)
    poly = shapely.Polygon(outer, holes)
    assume(poly.is_valid)
    rho = draw(st.sampled_from([2.0, 5.0, 10.0]))
    boundary = draw(st.sampled_from(["box", "octagon", "spiked"]))
    if boundary == "box":  # convex: its sides bound nothing and are skipped
        ring = box_ring(-300, -300, 300, 300)
    elif boundary == "octagon":
        ring = tuple((420.0 * math.cos(a), 420.0 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 8, endpoint=False))
    else:  # a box with a spike inwards (no area, not convex): its sides must bound
        ring = (
            (-300.0, -300.0),
            (300.0, -300.0),
            (300.0, 300.0),
            (-300.0, 300.0),
            (-300.0, 20.0),
            (-215.0, 10.0),
            (-300.0, 0.0),
        )
    m = ObstacleMap((), (PolygonObstacle(tuple(outer), holes),), ring)
    return PlanningProblem(m, (-260.0, -250.0), (260.0, 250.0), rho)


@st.composite
def pocketed_worlds(draw):
    """A many-sided polygon with narrow pockets cut into it: radial slots (some narrower than
    the bound's lids, some wider), optionally a bottle (a narrow slot opening into a chamber
    wide enough to hold vertices) and a courtyard with narrow notches into the material (a
    hole's pockets); rho 2-10 m. The bound bridges the narrow pockets (``planning.
    bridged_rings``): vertices outside, at mouths and inside chambers must stay sound."""
    rho = draw(st.sampled_from([2.0, 5.0, 10.0]))
    k = draw(st.integers(24, 64))
    radius = draw(st.floats(12.0, 30.0)) * rho
    ang = np.linspace(0, 2 * math.pi, k, endpoint=False)
    base = shapely.Polygon(np.column_stack([radius * np.cos(ang), radius * np.sin(ang)]))
    cuts = []
    for _ in range(draw(st.integers(3, 40))):
        a = draw(st.floats(0.0, 2 * math.pi))
        width = draw(st.floats(0.05, 1.2)) * rho
        depth = draw(st.floats(0.1, 0.5)) * radius
        u, n = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
        p0, p1 = (radius + 1.0) * u, (radius - depth) * u
        cuts.append(
            shapely.Polygon([p0 + 0.5 * width * n, p1 + 0.5 * width * n, p1 - 0.5 * width * n, p0 - 0.5 * width * n])
        )
        if draw(st.booleans()) and depth > 0.25 * radius:  # a bottle: a chamber at the slot's end
            c = p1 - 1.5 * rho * u
            cuts.append(shapely.Point(*c).buffer(2.6 * rho, quad_segs=3))
    if draw(st.booleans()):  # a courtyard whose notches reach into the material
        yard = [shapely.Point(0.0, 0.0).buffer(0.12 * radius, quad_segs=4)]
        for _ in range(draw(st.integers(2, 12))):
            a = draw(st.floats(0.0, 2 * math.pi))
            width = draw(st.floats(0.05, 0.8)) * rho
            u, n = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
            p0, p1 = 0.1 * radius * u, 0.22 * radius * u
            yard.append(
                shapely.Polygon(
                    [p0 + 0.5 * width * n, p1 + 0.5 * width * n, p1 - 0.5 * width * n, p0 - 0.5 * width * n]
                )
            )
        cuts.append(shapely.union_all(yard))
    shape = base.difference(shapely.union_all(cuts))
    assume(shape.geom_type == "Polygon" and shape.is_valid and not shape.is_empty)
    shape = shapely.set_precision(shape, 1e-6)
    assume(shape.geom_type == "Polygon" and shape.is_valid)
    poly = PolygonObstacle(
        tuple(map(tuple, np.asarray(shape.exterior.coords)[:-1])),
        tuple(tuple(map(tuple, np.asarray(h.coords)[:-1])) for h in shape.interiors),
    )
    far = radius + 4.0 * rho
    m = ObstacleMap((), (poly,), box_ring(-far - 3 * rho, -far - 3 * rho, far + 3 * rho, far + 3 * rho))
    return PlanningProblem(m, (-far, -0.3 * far), (far, 0.3 * far), rho)
