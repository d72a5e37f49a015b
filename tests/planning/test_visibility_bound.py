"""The visibility bound is sound: whatever it calls blocked fails the exact eq. (9) test."""

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.helpers import many_sided_worlds, pocketed_worlds, rectangle_worlds
from uavplan.mapping.scenes.synthetic_worlds import random_rectangle_world
from uavplan.planning.interest_points.admissible_edges import admissible_mask
from uavplan.planning.interest_points.graph import build_interest_graph
from uavplan.planning.search.visibility_bound import (
    FINE,
    LEAF_CHAIN,
    N_BINS,
    SWEEP_STACK,
    Occupancy,
    SweepScratch,
    cell_hidden,
    occupancy,
    visibility_bounds,
)
from uavplan.planning.tolerance import clearance_floor


def bounds_from(graph, u):
    g, c, bw = graph.sides.geometry, graph.convex, graph.bound
    rings = bw.rings
    bound = np.empty(N_BINS * (1 + FINE))
    visible = np.empty(g.nx * g.ny, np.int64)
    n = visibility_bounds(
        *graph.points[u],
        graph.swept,
        graph.sources,
        Occupancy(graph.vertices.start, *occupancy(graph.sources.start, graph.vertices.start, g.nx, g.ny)),
        clearance_floor(graph.rho) * (1 - 1e-6),
        bound,
        SweepScratch(
            np.zeros(len(bw.segs), np.int64),
            np.zeros(max(len(c.start) - 1, 1), np.int64),
            np.zeros(max(len(rings.sides), 1), np.int64),
            visible,
            np.empty(SWEEP_STACK, np.int64),
            np.empty(LEAF_CHAIN, np.int64),
        ),
        1,
        (0.0, 0.0, math.inf),  # no budget
    )
    return bound, set(visible[:n].tolist())


def direction_bounds(bound, rel):
    """Each direction's bound (m) by the exact angle of ``rel`` (K, 2): the smaller of its bin's
    and its sub-bin's (``visibility_bound.effective_bound`` without the rounding allowance)."""
    sub = np.minimum(
        ((np.arctan2(rel[:, 1], rel[:, 0]) + math.pi) / (2 * math.pi / (N_BINS * FINE))).astype(int), N_BINS * FINE - 1
    )
    return np.minimum(bound[sub // FINE], bound[N_BINS + sub])


def check_vertex(graph, u):
    bound, visible = bounds_from(graph, u)
    g = graph.sides.geometry
    p = graph.points
    others = np.delete(np.arange(len(p)), u)
    d = np.hypot(*(p[others] - p[u]).T)
    edges = np.hstack([np.repeat(p[u][None], len(others), 0), p[others]])
    ok = admissible_mask(edges, graph.segments, graph.rho)
    pruned = d > direction_bounds(bound, p[others] - p[u])
    assert not np.any(ok & pruned), "the bound pruned an admissible edge"
    cells = np.floor((p[others, 1] - g.y0) / g.cell).astype(int).clip(0, g.ny - 1) * g.nx + np.floor(
        (p[others, 0] - g.x0) / g.cell
    ).astype(int).clip(0, g.nx - 1)
    for cell, good in zip(cells, ok):
        if good:  # every visible vertex lies in a listed cell that is not hidden
            assert cell in visible
            assert not cell_hidden(*p[u], cell % g.nx, cell // g.nx, g.x0, g.y0, g.cell, bound)
    return pruned.sum()


@given(rectangle_worlds(max_rectangles=8), st.integers(0, 10_000))
def test_bound_never_prunes_an_admissible_edge(problem, pick):
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    check_vertex(graph, pick % len(graph.points))


def test_bound_prunes_most_candidates_in_dense_worlds():
    problem = random_rectangle_world(150, seed=3)
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    rng = np.random.default_rng(0)
    pruned = sum(check_vertex(graph, int(u)) for u in rng.integers(0, len(graph.points), 12))
    assert pruned > 0.8 * 12 * (len(graph.points) - 1)


def test_sides_shorter_than_rounding_are_harmless():
    """Shapely unions leave sides of 1e-14 m; relative to a far vertex they vanish entirely."""
    from uavplan.mapping import ObstacleMap, PlanningProblem, PolygonObstacle
    from uavplan.planning import plan

    sliver = ((24.9981081, -6.1e-15), (24.9981081, 0.0), (60.0, 0.0), (60.0, 30.0), (25.0, 30.0))
    problem = PlanningProblem(ObstacleMap((), (PolygonObstacle(sliver),)), (-300.0, 15.0), (300.0, 15.0), 5.0)
    result = plan(problem, "astar")
    assert result.min_clearance_m >= 5.0 * (1 - 1e-9)


@settings(max_examples=40, deadline=None)
@given(many_sided_worlds(), st.lists(st.integers(0, 10_000), min_size=3, max_size=3))
def test_ring_blocks_never_prune_an_admissible_edge(problem, picks):
    """The blocks of many-sided rings (``_add_block``, from afar and nearby), from vertices
    outside, in valleys and inside a courtyard ring; convex and spiked boundaries."""
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    for pick in picks:
        check_vertex(graph, pick % len(graph.points))


def test_ring_blocks_prune_round_a_many_sided_circle():
    from uavplan.mapping.scenes.synthetic_worlds import polygon_sides_world

    problem = polygon_sides_world("circle", 400)
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    rng = np.random.default_rng(1)
    pruned = sum(check_vertex(graph, int(u)) for u in rng.integers(0, len(graph.points), 8))
    assert pruned > 0.6 * 8 * (len(graph.points) - 1)  # most of the ring is behind the circle


@settings(max_examples=50, deadline=None)
@given(st.one_of(many_sided_worlds(), pocketed_worlds()))
def test_pruned_search_equals_unpruned_round_many_sided_rings(problem):
    """Rings of many sides (blocks), and rings with narrow pockets (bridged by lids)."""
    from uavplan.planning import NoPathError, plan

    def length(prune):
        try:
            return plan(problem, "astar", prune=prune).length_m
        except NoPathError:
            return math.inf

    a, b = length(True), length(False)
    assert a == b or abs(a - b) <= 1e-9 * b


def test_bound_is_tight_next_to_a_many_sided_convex_polygon():
    """From a vertex on a 400-gon (sides shorter than rho), what the bound keeps is within a
    small factor of what is admissible: the sides near the vertex count one by one, with their
    corner disks, not as one cone of the whole polygon (which spans half a turn from there)."""
    from uavplan.mapping.scenes.synthetic_worlds import polygon_sides_world

    problem = polygon_sides_world("circle", 400)
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    p = graph.points
    for u in (10, 200, 333):
        bound, _ = bounds_from(graph, u)
        others = np.delete(np.arange(len(p)), u)
        rel = p[others] - p[u]
        kept = np.hypot(*rel.T) <= direction_bounds(bound, rel)
        ok = admissible_mask(np.hstack([np.repeat(p[u][None], len(others), 0), p[others]]), graph.segments, graph.rho)
        assert not np.any(ok & ~kept)
        assert kept.sum() <= 2 * ok.sum()


def test_ring_is_convex():
    from uavplan.mapping.obstacle_map import ring_is_convex

    box = np.array([(0, 0), (2, 0), (2, 1), (0, 1), (0, 0)], float)
    assert ring_is_convex(box) and ring_is_convex(box[::-1])
    assert ring_is_convex(np.array([(0, 0), (1, 0), (2, 0), (2, 1), (0, 1)], float))  # a straight corner
    assert not ring_is_convex(np.array([(0, 0), (2, 0), (2, 1), (1, 0.2), (0, 1)], float))  # a dent
    spike = np.array([(0, 0), (2, 0), (2, 1), (1, 1), (1, 0.5), (1, 1), (0, 1)], float)  # no area, inwards
    assert not ring_is_convex(spike)


def test_a_convex_boundary_bounds_nothing_a_spiked_one_does():
    from uavplan.mapping import ObstacleMap, Rectangle
    from uavplan.planning.interest_points.graph import ConvexGroups
    from uavplan.planning.search.visibility_bound import NO_BOUND

    rect = (Rectangle((0.0, 0.0), 10.0, 10.0),)
    convex = ConvexGroups.of_map(ObstacleMap(rect, (), ((-50, -50), (50, -50), (50, 50), (-50, 50))))
    assert list(convex.group[4:]) == [NO_BOUND] * 4
    spiked = ConvexGroups.of_map(
        ObstacleMap(rect, (), ((-50, -50), (50, -50), (50, 50), (0, 50), (0, 20), (0, 50), (-50, 50)))
    )
    assert NO_BOUND not in spiked.group


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(1, 12), min_size=1, max_size=6), st.integers(0, 2**32 - 1))
def test_the_polygons_found_convex_are_those_whose_geos_hull_adds_no_area(sizes, seed):
    """``ConvexGroups.of_map`` groups a polygon's sides as one convex obstacle exactly when
    GEOS's convex hull of it is no larger (within 1e-6 of its area): star-shaped polygons
    (convex ones among them), clockwise and counter-clockwise, with collinear corners and
    corners of equal x."""
    import shapely
    from hypothesis import assume

    from uavplan.mapping import ObstacleMap, PolygonObstacle
    from uavplan.planning.interest_points.graph import ConvexGroups

    rng = np.random.default_rng(seed)
    polys, expect = [], []
    for k, size in enumerate(sizes):
        n = 3 + 3 * size
        angle = np.sort(rng.uniform(0.0, 2 * math.pi, n))
        radius = np.full(n, 4.0) if rng.random() < 0.5 else rng.uniform(2.0, 4.0, n)
        ring = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)]) + (20.0 * k, 0.0)
        if rng.random() < 0.3:  # a corner on the middle of a side: still convex if the rest is
            ring = np.insert(ring, 1, (ring[0] + ring[1]) / 2, axis=0)
        if rng.random() < 0.4:  # corners on whole metres: equal x (and y) all over
            ring = np.round(ring * 2.0)
            ring = ring[np.r_[True, np.any(np.diff(ring, axis=0) != 0, axis=1)]]
        ring = ring[::-1] if rng.random() < 0.5 else ring
        shape = shapely.Polygon(ring)
        assume(shape.is_valid and shape.area > 1.0)
        polys.append(PolygonObstacle(tuple(map(tuple, ring.tolist()))))
        expect.append(shape.convex_hull.area <= shape.area * (1 + 1e-6))
    convex = ConvexGroups.of_map(ObstacleMap((), tuple(polys)))
    owners = ObstacleMap((), tuple(polys)).side_owners()
    assert [bool(convex.group[owners == j][0] >= 0) for j in range(len(polys))] == expect


@settings(max_examples=300, deadline=None)
@given(st.floats(-50, 50), st.floats(-50, 50), st.floats(0.5, 20), st.floats(0.5, 20), st.integers(0, 2**32 - 1))
def test_a_box_called_hidden_holds_no_point_within_its_bins_bound(ux, uy, w, h, seed):
    """The sweep passes over a run of cells at once when ``_box_hidden`` says so: then every
    point of the box is farther than its direction bin's bound (U on the box's lines included)."""
    from hypothesis import assume

    from uavplan.planning.search.visibility_bound import _box_hidden

    bx0, by0, bx1, by1 = 0.0, 0.0, w, h
    assume(not (bx0 <= ux <= bx1 and by0 <= uy <= by1))
    rng = np.random.default_rng(seed)
    bound = rng.uniform(0.0, 80.0, N_BINS * (1 + FINE))
    if _box_hidden(ux, uy, bx0, by0, bx1, by1, bound):
        pts = np.column_stack([rng.uniform(bx0, bx1, 4000), rng.uniform(by0, by1, 4000)])
        pts = np.vstack([pts, [(bx0, by0), (bx1, by0), (bx0, by1), (bx1, by1)]])
        rel = pts - (ux, uy)
        bins = np.minimum(
            ((np.arctan2(rel[:, 1], rel[:, 0]) + math.pi) / (2 * math.pi / N_BINS)).astype(int), N_BINS - 1
        )
        assert np.all(np.hypot(*rel.T) > bound[bins])


@settings(max_examples=40, deadline=None)
@given(pocketed_worlds(), st.lists(st.integers(0, 10_000), min_size=3, max_size=3))
def test_bridged_pockets_never_prune_an_admissible_edge(problem, picks):
    """The bound sweeps the ring with its narrow pockets bridged by lids (``planning.
    bridged_rings``): from vertices outside, at the mouths and inside chambers behind a lid,
    nothing it prunes is admissible. Vertices in a chamber are picked on purpose."""
    graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
    p = graph.points
    inside = np.flatnonzero(
        shapely.contains_xy(problem.obstacle_map.polygons[0].to_shapely().convex_hull, p[:, 0], p[:, 1])
    )
    chosen = [pick % len(p) for pick in picks] + [int(inside[pick % len(inside)]) for pick in picks[:2] if len(inside)]
    for u in chosen:
        check_vertex(graph, u)


def test_a_star_of_narrow_spikes_is_bridged_tip_to_tip():
    """A star of 500 spikes (2.5 m between tips, rho 10): the bound sees its 500 tips joined by
    lids, each no longer than LID_MAX bound radii; a circle keeps all its sides."""
    from uavplan.mapping.scenes.synthetic_worlds import polygon_sides_world
    from uavplan.planning.geometry.bridged_rings import LID_MAX
    from uavplan.planning.tolerance import bound_radius

    for shape, lids in (("star", 500), ("circle", 0)):
        problem = polygon_sides_world(shape, 1000)
        graph = build_interest_graph(problem.obstacle_map, problem.start, problem.goal, problem.rho)
        bw, n = graph.bound, len(graph.segments)
        assert np.count_nonzero(bw.shrink > 0) == lids
        assert len(bw.segs) - n == lids  # a star's copy is its tips' ring; a circle is not copied
        r = bound_radius(clearance_floor(problem.rho))
        assert np.all(2 * bw.shrink <= LID_MAX * r * (1 + 1e-6))


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_a_fast_direction_is_never_bounded_below_its_true_sub_bin(seed):
    """The search reads a candidate's bound at its ``fast_atan2`` direction (``effective_bound``,
    which widens to the neighbouring sub-bin near an edge): never below the bound of the exact
    direction's sub-bin, even for directions on the edges of bins and sub-bins."""
    from uavplan.planning.geometry.angles import FAST_ATAN2_ERROR, fast_atan2
    from uavplan.planning.search.visibility_bound import effective_bound

    rng = np.random.default_rng(seed)
    bound = rng.uniform(0.0, 80.0, N_BINS * (1 + FINE))
    bound[rng.random(N_BINS * (1 + FINE)) < 0.3] = np.inf
    sub = 2 * math.pi / (N_BINS * FINE)
    edges = rng.integers(0, N_BINS * FINE, 500) * sub - math.pi + rng.normal(0.0, 3 * FAST_ATAN2_ERROR, 500)
    theta = np.concatenate([edges, rng.uniform(-math.pi, math.pi, 500)])
    rel = np.column_stack([np.cos(theta), np.sin(theta)]) * rng.uniform(0.1, 100.0, len(theta))[:, None]
    truth = direction_bounds(bound, rel)
    for (dx, dy), want in zip(rel, truth):
        got = effective_bound(bound, (fast_atan2(dy, dx) + math.pi) / sub, FAST_ATAN2_ERROR / sub)
        assert got >= want


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_search_prunes_exactly_beyond_its_directions_bound(seed):
    """The search's own pruning rule (``lazy_search._ruled_out``), against the bound's literal
    meaning: a vertex d away is ruled out iff d exceeds the bound of its direction, the smaller
    of its bin's and its sub-bin's (directions taken at sub-bin centres, clear of the rounding
    allowance at their edges). A rule pruning even 1 % short of the bound fails here: in the
    planner's worlds the bound stays over 3 % above the longest admissible edge, so no search
    can tell."""
    from uavplan.planning.geometry.angles import FAST_ATAN2_ERROR
    from uavplan.planning.search.lazy_search import _ruled_out

    rng = np.random.default_rng(seed)
    bound = rng.uniform(5.0, 500.0, N_BINS * (1 + FINE))
    per_rad = N_BINS * FINE / (2.0 * math.pi)
    edge_subs = FAST_ATAN2_ERROR * per_rad
    for q in rng.integers(0, N_BINS * FINE, 50):
        theta = (q + 0.5) / per_rad - math.pi
        b = min(bound[q // FINE], bound[N_BINS + q])
        for d, blocked in ((b * (1 - 1e-7), False), (b * (1 + 1e-7), True)):
            assert _ruled_out(bound, d * math.cos(theta), d * math.sin(theta), d, per_rad, edge_subs) == blocked


@settings(max_examples=60, deadline=None)
@given(
    fx=st.floats(-500.0, 500.0),
    fy=st.floats(-500.0, 500.0),
    slack=st.floats(0.0, 2.0),
    ux=st.floats(-50.0, 50.0),
)
def test_the_budget_ellipse_bounds_every_point_of_it_in_its_bin(fx, fy, slack, ux):
    """``budget_bins`` starts each bin at the farthest the ellipse ``|UP| + |PF| <= reach``
    goes in its directions. The oracle draws the ellipse from its own parametric form (centre,
    axes, turned), not the polar one the code uses: every point of it lies within its exact
    direction's bin bound, and the bins reach out to the ellipse (at most a rounding past it
    where it is farthest, the bin holding F's direction). A grid box wholly inside the ellipse
    leaves every bin unbounded; one mostly outside, bounded."""
    from uavplan.planning.search.visibility_bound import budget_bins

    uy = 0.0
    d = math.hypot(fx - ux, fy - uy)
    reach = d * (1.0 + slack) + 1.0
    bound = np.full(N_BINS * (1 + FINE), np.inf)
    tiny = (ux, uy, ux + 1e-3, uy + 1e-3)  # a box at U: inside the ellipse (reach exceeds D by 1 m)
    budget_bins(ux, uy, (fx, fy, reach), bound, tiny if slack < 1.0 else (-1e5, -1e5, 1e5, 1e5))
    a, c = reach / 2, d / 2
    b = math.sqrt(max(a * a - c * c, 0.0))
    turn = math.atan2(fy - uy, fx - ux)
    t = np.linspace(0.0, 2 * math.pi, 20_000, endpoint=False)
    ex, ey = a * np.cos(t), b * np.sin(t)  # about the centre, major axis along U -> F
    px = (ux + fx) / 2 + ex * math.cos(turn) - ey * math.sin(turn)
    py = (uy + fy) / 2 + ex * math.sin(turn) + ey * math.cos(turn)
    rel = np.column_stack([px - ux, py - uy])
    far = np.hypot(rel[:, 0], rel[:, 1])
    assert np.all(far <= direction_bounds(bound, rel) * (1 + 1e-9) + 1e-9)
    if slack < 1.0:
        assert np.all(np.isinf(bound))
    else:  # a box far larger than the ellipse
        assert bound[:N_BINS].max() <= (a + c) * (1 + 1e-6) + 1e-6  # nowhere beyond the ellipse's far end
