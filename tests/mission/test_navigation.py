"""The choose_target stage on hand-made known maps (no rendering): the U, the long wall, the
spiral, the closed courtyard; the no-path proof's soundness; the escape; the energy rule."""

import math
from dataclasses import replace

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from uavplan.mapping.known_map import KnownMap, free_region, merge_view, planning_map
from uavplan.mission.energy import check_energy
from uavplan.mission.navigation import (
    NavigationState,
    PlaceView,
    Strategy,
    TargetChoice,
    TargetInput,
    Verdict,
    choose_target,
    views_at_places,
)
from uavplan.mission.no_path import prove_no_path
from uavplan.mission.strategies.bug1 import Bug1Mode
from uavplan.mission.targets import TargetKind, escape_point, reachable_region

RHO, HORIZON = 10.0, 150.0
SHORTFALL = 3.0  # the hand-made maps certify free space up to 3 m short of every wall


def disk(c, r):
    return shapely.Point(c).buffer(r, quad_segs=64)


def wall_evidence(walls, step=0.5, u=1.0) -> np.ndarray:
    """Evidence points along every side of the wall polygons (x, y, u)."""
    pts = []
    for w in walls:
        ring = w.exterior
        s = np.arange(0.0, ring.length, step)
        pts.append(shapely.get_coordinates(shapely.line_interpolate_point(ring, s)))
    xy = np.vstack(pts)
    return np.column_stack([xy, np.full(len(xy), u)])


def known_around(position, walls, horizon=HORIZON, evidence=None) -> KnownMap:
    """A view from ``position``: the horizon disk certified free except within SHORTFALL of
    the walls and behind them (their shadows, out to the horizon), evidence on their sides."""
    area = disk(position, horizon)
    blocked = []
    for w in walls:
        grown = w.buffer(SHORTFALL)
        far = [
            (position[0] + 5 * (x - position[0]), position[1] + 5 * (y - position[1]))
            for x, y in shapely.get_coordinates(grown)
        ]
        blocked.append(
            shapely.MultiPoint(shapely.get_coordinates(grown).tolist() + far).convex_hull
            if not grown.contains(shapely.Point(position))
            else grown
        )
    free = area.difference(shapely.union_all(blocked)) if blocked else area
    ev = wall_evidence(walls) if evidence is None else evidence
    return KnownMap(free, area, ev)


def choice(known, position, target, strategy=Strategy.FREE_SPACE, state=None) -> TargetChoice:
    i = TargetInput(known, tuple(position), tuple(target), RHO, 2.5, HORIZON, state or NavigationState(strategy))
    return choose_target(i)


U = [shapely.box(150, -100, 160, 100), shapely.box(150, 90, 350, 100), shapely.box(150, -100, 350, -90)]
WALL = [shapely.box(200, -210, 214, 210)]


def test_target_inside_the_reachable_region_is_the_target():
    known = KnownMap(disk((0, 0), 150), disk((0, 0), 150))
    for strategy in Strategy:
        c = choice(known, (0, 0), (50, 20), strategy)
        assert c.verdict == Verdict.GO and c.target.kind == TargetKind.TARGET and c.target.point == (50, 20)


def test_the_papers_rule_gives_the_closest_reachable_point():
    known = KnownMap(disk((0, 0), 150), disk((0, 0), 150))
    c = choice(known, (0, 0), (700, 0), Strategy.CLOSEST)
    assert c.target.kind == TargetKind.CLOSEST
    assert c.target.point[0] == pytest.approx(150 - 10.0 * 1.005 - 2.5, abs=0.05) and abs(c.target.point[1]) < 0.1


def test_the_u_is_a_local_minimum_for_the_papers_rule_but_not_for_free_space():
    at = (135.0, 0.0)  # at the back of the U, the target inside it
    known = known_around(at, U)
    stuck = choice(known, at, (230, 0), Strategy.CLOSEST)
    assert stuck.verdict == Verdict.UNRESOLVED and "local minimum" in stuck.reason  # not a false no_path
    go = choice(known, at, (230, 0), Strategy.FREE_SPACE)
    assert go.verdict == Verdict.GO and go.target.kind == TargetKind.LEAVE_POINT
    p = go.target.point
    assert abs(p[1]) > 60 and math.dist(p, at) > 50  # heads for an end of the back wall, not into it
    region = reachable_region(known, at, RHO)
    assert region.buffer(1e-6).covers(shapely.Point(p))


def test_free_space_goes_round_a_wall_longer_than_the_horizon():
    at = (180.0, 0.0)
    known = known_around(at, WALL)
    c = choice(known, at, (420, 10))
    assert c.verdict == Verdict.GO and c.target.kind == TargetKind.LEAVE_POINT
    assert abs(c.target.point[1]) > 80  # along the wall toward an end
    assert shapely.Point(c.target.point).distance(WALL[0]) >= RHO  # and never closer than rho to it


def test_bug1_remembers_the_hit_and_follows_the_wall():
    at = (180.0, 0.0)
    known = known_around(at, WALL)
    c = choice(known, at, (420, 10), Strategy.BUG1)
    b = c.state.bug1
    assert c.verdict == Verdict.GO and c.target.kind == TargetKind.BOUNDARY
    assert b.mode == Bug1Mode.FOLLOW and b.hit == at and b.travelled_m > 20
    assert shapely.Point(c.target.point).distance(WALL[0]) >= RHO and c.target.point[0] < 200
    again = TargetChoice.from_dict(c.to_dict())  # the state survives the log exactly
    assert again.to_dict() == c.to_dict() and again.state.bug1 == b


def test_a_spiral_is_not_declared_closed():
    walls = [
        shapely.box(120, -150, 130, 150),
        shapely.box(120, 140, 420, 150),
        shapely.box(410, -150, 420, 150),
        shapely.box(175, -150, 420, -140),
        shapely.box(175, -140, 185, 95),
        shapely.box(175, 85, 365, 95),
        shapely.box(355, -95, 365, 95),
    ]
    at = (100.0, 0.0)
    known = known_around(at, walls)
    for strategy in (Strategy.FREE_SPACE, Strategy.BUG1):
        c = choice(known, at, (240, 0), strategy)
        assert c.verdict == Verdict.GO, c.reason


def test_a_closed_courtyard_is_proven_closed():
    ring = shapely.box(200, -110, 420, 110).difference(shapely.box(212, -98, 408, 98))
    at = (180.0, 0.0)
    known = known_around(at, [shapely.box(200, -110, 420, 110)], evidence=wall_evidence([ring]))
    c = choice(known, at, (300, 0))
    assert c.verdict == Verdict.NO_PATH and c.reason.startswith("proven")


def test_a_courtyard_with_a_gap_is_not():
    north = shapely.box(200, 22.5, 420, 110).difference(shapely.box(212, 22.5, 408, 98))
    south = shapely.box(200, -110, 420, -22.5).difference(shapely.box(212, -98, 408, -22.5))
    west = shapely.box(200, -22.5, 212, 22.5)
    assert not prove_no_path(wall_evidence([north, south, west]), (180, 0), (300, 0), RHO).separated


@pytest.mark.parametrize("gap, separated", [(2 * RHO + 4.0, False), (2 * RHO - 4.0, True)])
def test_proof_of_a_gap(gap, separated):
    """A gap wider than 2 rho (plus the evidence's uncertainty) is open; narrower than
    2 (rho - u) is closed: the proof only ever says closed where it is."""
    walls = [
        shapely.box(-5, gap / 2, 5, 200),
        shapely.box(-5, -200, 5, -gap / 2),
        shapely.box(-5, 195, 300, 205),
        shapely.box(-5, -205, 300, -195),
        shapely.box(295, -205, 305, 205),
    ]
    proof = prove_no_path(wall_evidence(walls, u=1.0), (-50, 0), (150, 0), RHO)
    assert proof.separated is separated


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.floats(-150, 150), st.floats(-150, 150), st.floats(5, 60), st.floats(5, 60), st.floats(0, math.pi)
        ),
        min_size=1,
        max_size=8,
    ),
    st.floats(0.0, 4.0),
    st.integers(0, 2**16),
)
def test_the_proof_is_sound(rects, u, seed):
    """Evidence drawn within u of true walls: if the proof says closed, GEOS on the true walls
    (grown by rho) says closed too."""
    rng = np.random.default_rng(seed)
    truth = [
        shapely.affinity.rotate(shapely.box(x - w / 2, y - h / 2, x + w / 2, y + h / 2), a, use_radians=True)
        for x, y, w, h, a in rects
    ]
    ev = wall_evidence(truth, step=1.0, u=0.0)
    angle = rng.uniform(0, 2 * np.pi, len(ev))
    r = u * np.sqrt(rng.uniform(0, 1, len(ev)))
    ev = np.column_stack([ev[:, 0] + r * np.cos(angle), ev[:, 1] + r * np.sin(angle), np.full(len(ev), u)])
    start, goal = (-250.0, 0.0), (0.0, 0.0)
    proof = prove_no_path(ev, start, goal, RHO)
    forbidden = shapely.union_all(truth).buffer(RHO * (1 - 1e-9))
    free = shapely.box(-400, -400, 400, 400).difference(forbidden)
    connected = any(
        p.covers(shapely.Point(start)) and p.covers(shapely.Point(goal)) for p in getattr(free, "geoms", [free])
    )
    if proof.separated:
        assert not connected


def test_escape_from_a_little_inside_rho():
    known = KnownMap(disk((0, 0), 150).difference(shapely.box(10, -50, 40, 50)), disk((0, 0), 150))
    out = escape_point(known, (1.0, 0.0), RHO)  # 9 m from the blocked box
    assert out.distance_m == pytest.approx(10 * 1.005 - 9.0, abs=0.02) and out.point[0] < 1.0
    assert escape_point(known, (-30.0, 0.0), RHO).distance_m == 0.0


def test_merging_views_only_adds_free_space_and_keeps_evidence():
    a = merge_view(None, (0, 0), 150, free_region((0, 0), [100.0] * 60, 6.0), [[100.0, 0.0, 1.0]])
    b = merge_view(a, (80, 0), 150, free_region((80, 0), [20.0] * 60, 6.0), [[100.1, 0.1, 0.5], [0.0, 100.0, 2.0]])
    assert b.free.covers(a.free.buffer(-1e-6))  # what a certified stays certified
    assert b.area.covers(a.area.buffer(-1e-6))
    assert len(b.evidence) == 2 and min(b.evidence[:, 2]) == 0.5  # one point per 0.5 m cell: the surest
    m = planning_map(b, (80, 0))
    assert m.boundary is not None and len(m.polygons) >= 1
    assert KnownMap.from_dict(b.to_dict()).to_dict() == b.to_dict()


def test_free_region_is_inside_the_arcs():
    star = free_region((0, 0), [50.0] * 60, 6.0)
    corners = shapely.get_coordinates(star)
    assert max(math.hypot(x, y) for x, y in corners) <= 50.0 + 1e-9  # chords lie inside the circle
    assert star.area > 0.99 * math.pi * 50**2


def test_energy_needs_the_way_back():
    ok = check_energy(100_000, leg_m=300, home_m=700, energy_per_m=80)
    assert ok.go and ok.needed_j == 80 * (300 + 700)
    short = check_energy(79_999, leg_m=300, home_m=700, energy_per_m=80)
    assert not short.go and "needs 80000 J, 79999 J left" in short.reason
    assert check_energy(0, 0, 0).go
    with pytest.raises(ValueError):
        check_energy(-1, 0, 0)


def test_energy_allows_for_what_the_flights_add_to_their_plans():
    """2 % more than the planned lengths, and 5 m for each of the two flights (the leg and the
    way home); one flight when the way home is empty."""
    both = check_energy(82_400, leg_m=300, home_m=700, energy_per_m=80, overhead=0.02, per_flight_m=5.0)
    assert both.go and both.needed_j == pytest.approx(80 * (1000 * 1.02 + 2 * 5.0))
    assert not check_energy(82_399, 300, 700, 80, overhead=0.02, per_flight_m=5.0).go
    one = check_energy(0, leg_m=100, home_m=0, energy_per_m=80, overhead=0.0, per_flight_m=5.0)
    assert one.needed_j == pytest.approx(80 * 105)
    with pytest.raises(ValueError):
        check_energy(1, 1, 1, 80, overhead=-0.1)


def test_bug1_without_a_proof_goes_on_with_free_space():
    """Bug1 back at its leave point with the way still blocked would say unreachable; the walls
    seen do not prove it (the U is open), so the mission goes on with the free-space strategy."""
    from dataclasses import replace

    at = (135.0, 0.0)
    known = known_around(at, U)
    state = NavigationState(Strategy.BUG1)
    state = replace(
        state,
        bug1=replace(
            state.bug1, mode=Bug1Mode.LEAVE, hit=at, closest=at, closest_distance_m=95.0, travelled_m=900.0, laps=1
        ),
    )
    c = choice(known, at, (230, 0), state=state)
    assert c.verdict == Verdict.GO and c.target.kind == TargetKind.LEAVE_POINT
    assert c.state.strategy == Strategy.FREE_SPACE and "on with free-space" in c.reason


COURTYARD_24 = [  # a courtyard round (160, 0) whose west gate is 24 m wide: too narrow to certify here
    shapely.box(95, -75, 105, -12),
    shapely.box(95, 12, 105, 75),
    shapely.box(95, 65, 225, 75),
    shapely.box(95, -75, 225, -65),
    shapely.box(215, -75, 225, 75),
]


def test_a_place_is_looked_at_from_the_nearest_safe_pose_before_it_is_given_up():
    at = (80.0, 14.0)  # at the edge of certified space, off the gate's axis
    c = choice(known_around(at, COURTYARD_24), at, (160.0, 0.0))
    # a look, or the way followed beside the reachable region: either ends in front of the gate
    assert c.verdict == Verdict.GO and c.target.kind in (TargetKind.LOOK, TargetKind.LEAVE_POINT)
    assert abs(c.target.point[1]) < 2.0  # on the gate's axis, in front of it
    assert shapely.union_all(COURTYARD_24).distance(shapely.Point(c.target.point)) >= RHO  # and safe
    assert not c.state.given_up
    there = c.target.point
    again = choice(known_around(there, COURTYARD_24), there, (160.0, 0.0), state=c.state)
    if c.target.kind == TargetKind.LEAVE_POINT:  # in the gate's mouth, never looked at: once, from here
        assert again.verdict == Verdict.GO and again.target.kind == TargetKind.LOOK
        assert math.dist(again.target.point, there) < 1.0
        # the same certified region after that look (``known_around``): nothing more, given up
        again = choice(known_around(there, COURTYARD_24), there, (160.0, 0.0), state=again.state)
    assert again.verdict == Verdict.UNRESOLVED  # looked at once: now given up, and named
    assert again.places and again.places[0].width_m is not None and abs(again.places[0].width_m - 24.0) < 3.0


def test_a_place_is_looked_at_again_only_from_a_nearer_pose():
    """``_look_pose``: the reachable point nearest the place; refused when an earlier look at it
    stood no rho / 5 farther, or when the UAV stands there already."""
    from uavplan.mission.navigation import _look_pose

    at = (80.0, 14.0)
    known = known_around(at, COURTYARD_24)
    aim = (100.0, 0.0)  # the gate's centre
    situation = TargetInput(known, at, (160.0, 0.0), RHO, 2.5, HORIZON, NavigationState())
    region = reachable_region(known, at, RHO)
    look = _look_pose(situation, region, aim)
    assert look is not None and region.covers(shapely.Point(look)) and abs(look[1]) < 1.0
    d = math.dist(look, aim)
    nearest = region.distance(shapely.Point(aim))
    assert nearest <= d <= nearest + 0.2 * RHO  # the region's nearest point, a little inside
    once = replace(situation, state=NavigationState(looked=((*aim, d),)))
    assert _look_pose(once, region, aim) is None  # no nearer than the last look
    farther = replace(situation, state=NavigationState(looked=((*aim, d + 5.0),)))
    assert _look_pose(farther, region, aim) == pytest.approx(look)  # 5 m nearer: looked at again
    elsewhere = replace(situation, state=NavigationState(looked=((0.0, 100.0, 1.0),)))
    assert _look_pose(elsewhere, region, aim) == pytest.approx(look)  # a look at another place
    standing = replace(situation, position=look)
    assert _look_pose(standing, region, aim) is None  # it stands there: it saw it already


def test_a_place_is_looked_at_again_from_no_nearer_while_the_last_look_certified_more():
    """``_look_pose``: an earlier look's record carries the area certified round its place when
    it was decided. From no nearer pose within rho of the place, even from where the UAV
    stands, the place is looked at once, and again when more is certified round it now, at most
    ``LOOK_AGAIN`` times beyond the first; from farther than rho, never from no nearer."""
    from uavplan.mission.navigation import LOOK_AGAIN, _look_pose

    at = (80.0, 14.0)
    known = known_around(at, COURTYARD_24)
    gate = (100.0, 0.0)
    region = reachable_region(known, at, RHO)
    base = TargetInput(known, at, (160.0, 0.0), RHO, 2.5, HORIZON, NavigationState())
    front = _look_pose(base, region, gate)
    far = math.dist(front, gate)
    assert far > RHO  # the gate's centre lies more than rho beyond the nearest pose
    toward = (np.asarray(gate) - front) / far
    aim = tuple(np.asarray(front) + 0.5 * RHO * toward)  # a place half rho beyond that pose
    look = _look_pose(base, region, aim)
    d = math.dist(look, aim)
    assert d <= RHO
    standing = replace(base, position=look)

    def after(*areas, place=aim, seen_from=d):  # looks from no nearer, each with the area certified then
        return replace(standing, state=NavigationState(looked=tuple((*place, seen_from, a) for a in areas)))

    assert _look_pose(after(0.0), region, aim) == pytest.approx(look)  # more certified since: again
    assert _look_pose(after(1e9), region, aim) is None  # nothing more certified: given up
    assert _look_pose(after(*[0.0] * LOOK_AGAIN), region, aim) == pytest.approx(look)
    assert _look_pose(after(*[0.0] * (LOOK_AGAIN + 1)), region, aim) is None  # enough looks
    assert _look_pose(standing, region, aim) == pytest.approx(look)  # never looked at, the UAV in its mouth
    elsewhere = replace(standing, state=NavigationState(looked=((0.0, 100.0, d, 0.0),)))
    assert _look_pose(elsewhere, region, aim) == pytest.approx(look)  # a look at another place: this one is new
    from_afar = replace(after(0.0, place=gate, seen_from=far), position=front)
    assert _look_pose(from_afar, region, gate) is None  # more than rho off: a look from no nearer is not repeated


def _ring_contour_case(mouth: float):
    """Evidence of a square bay 80 m across opening west by ``mouth`` m, the walls grown by 17 m
    (what a flyable way keeps): the growth closes the mouth and leaves the bay a hole."""
    walls = [
        shapely.box(0, -40, 80, -38),
        shapely.box(0, 38, 80, 40),
        shapely.box(78, -40, 80, 40),
        shapely.box(0, mouth / 2, 2, 40),
        shapely.box(0, -40, 2, -mouth / 2),
    ]
    ev = wall_evidence(walls, step=1.0)
    grown = shapely.union_all(shapely.buffer(shapely.points(ev[:, :2]), 17.0, quad_segs=4))
    assert len(grown.interiors) == 1  # the bay is a hole of the grown walls
    return ev, grown


def test_bug1_follows_the_outline_from_an_open_bays_mouth():
    """The UAV stands 4 m inside the mouth of a bay 30 m wide: inside the grown walls, nearer
    the bay's hole than the outline, yet on the open side of the walls. Going round the hole
    would never come back to the hit point; Bug1 follows the outline."""
    from uavplan.mission.strategies.bug1 import contour_of

    ev, grown = _ring_contour_case(30.0)
    at = (6.0, 0.0)
    assert grown.contains(shapely.Point(at))
    hole = shapely.LinearRing(grown.interiors[0])
    assert hole.distance(shapely.Point(at)) < grown.exterior.distance(shapely.Point(at))
    ring = contour_of(grown, at, ev)
    assert shapely.Polygon(ring).contains(grown.interiors[0].centroid)  # the outline, round the bay
    assert ring.length > hole.length


def test_bug1_follows_the_courtyards_edge_from_inside_it():
    """In a closed courtyard, 13 m from its wall (inside the grown walls), the contour is the
    courtyard's edge; deep inside, too."""
    from uavplan.mission.strategies.bug1 import contour_of

    ev, grown = _ring_contour_case(0.0)
    for at in [(15.0, 0.0), (40.0, 0.0)]:
        ring = contour_of(grown, at, ev)
        assert shapely.Polygon(ring).equals_exact(shapely.Polygon(grown.interiors[0]), 1e-6)


def test_a_destination_near_a_wall_is_approached_as_close_as_is_safe():
    """A destination 12 m from a wall (beyond rho, within rho and the margins): the UAV goes to
    the nearest certifiable point; standing there, the mission ends ``unresolved`` saying how
    close it could get. One 6 m from the wall (inside rho) is proven unreachable."""
    wall = [shapely.box(100, -60, 110, 60)]
    target = (88.0, 0.0)
    at = (40.0, 0.0)
    known = known_around(at, wall)
    c = choice(known, at, target)
    assert c.verdict == Verdict.GO and c.target.kind == TargetKind.NEAREST
    point = c.target.point
    assert shapely.union_all(wall).distance(shapely.Point(point)) >= RHO  # safe
    assert math.dist(point, target) <= RHO  # and near
    there = choice(known, point, target, state=c.state)
    assert there.verdict == Verdict.UNRESOLVED and len(there.places) == 1
    place = there.places[0]
    assert place.centre == target and place.clearance_m == pytest.approx(12.0 - SHORTFALL, abs=0.1)
    assert f"{math.dist(point, target):.1f} m short" in there.reason
    inside = choice(known, at, (94.0, 0.0))
    assert inside.verdict == Verdict.NO_PATH


def test_a_flight_that_stopped_outside_the_arrival_tolerance_flies_to_the_nearest_point_again():
    """The nearest certifiable point lies within the arrival tolerance of the destination, but
    the flight there stopped 1 m off its end, outside it: the UAV flies there again, at most
    twice a destination (then ``unresolved``, as close as is safe); a log from before the
    tolerance was an input (0) never does."""
    wall = [shapely.box(100, -60, 110, 60)]
    target = (88.0, 0.0)
    known = known_around((40.0, 0.0), wall)
    first = choice(known, (40.0, 0.0), target)
    point = first.target.point
    d = math.dist(point, target)
    far = choose_target(TargetInput(known, (40.0, 0.0), target, RHO, 2.5, HORIZON, NavigationState(), d + 0.5))
    assert far.state.hops == 0 and "again" not in far.reason  # the first approach is no hop
    away = (point[0] - 1.0, point[1])  # 1 m farther from the destination than the point
    arrive = d + 0.5

    def at(position, state, arrival_m):
        return choose_target(TargetInput(known, position, target, RHO, 2.5, HORIZON, state, arrival_m))

    again = at(away, NavigationState(), arrive)
    assert again.verdict == Verdict.GO and again.target.kind == TargetKind.NEAREST
    assert math.dist(again.target.point, point) < 0.1 and again.state.hops == 1 and "again" in again.reason
    assert at(away, again.state, arrive).state.hops == 2
    assert at(away, replace(again.state, hops=2), arrive).verdict == Verdict.UNRESOLVED
    assert at(away, NavigationState(), 0.0).verdict == Verdict.UNRESOLVED  # an older log's input
    assert at(away, NavigationState(), d - 0.1).verdict == Verdict.UNRESOLVED  # the point itself too far


def test_a_destination_in_a_walls_shadow_is_not_approached():
    """A destination the camera could not see (in the shadow behind a wall, farther than rho
    from anything reachable): the strategy goes on, no nearest-point stop."""
    wall = [shapely.box(100, -60, 104, 60)]
    target = (125.0, 0.0)
    at = (40.0, 0.0)
    c = choice(known_around(at, wall), at, target)
    assert c.verdict == Verdict.GO and c.target.kind != TargetKind.NEAREST


def test_a_lap_is_done_once_round_the_whole_contour_even_off_the_hit_point():
    """The obstacle grows while the UAV goes round: the hit point may lie off the contour as it
    is known later. Once the walk has gone the contour's whole length round, the lap is done;
    short of that, it is not."""
    from uavplan.mission.strategies.bug1 import Bug1Mode, Bug1State, contour_of, walk_contour, walls_seen

    ev = wall_evidence([shapely.box(0, 0, 60, 10)], step=1.0)
    obstacle = walls_seen(ev, 17.0)[0]
    region = disk((30.0, 5.0), 1000.0)
    at, target = (30.0, -20.0), (30.0, 200.0)
    length = contour_of(obstacle, at, ev).length
    far_hit = Bug1State(Bug1Mode.FOLLOW, (500.0, 500.0), (500.0, 500.0), 700.0, 0.0)
    from dataclasses import replace

    short = walk_contour(obstacle, region, at, target, RHO, HORIZON, replace(far_hit, travelled_m=0.0), ev)
    assert not short.lap_done
    almost = replace(far_hit, travelled_m=1.1 * length - 20.0)
    done = walk_contour(obstacle, region, at, target, RHO, HORIZON, almost, ev)
    assert done.lap_done and "whole contour" in done.why
    assert done.walked_m == pytest.approx(20.0, abs=1.5)


@pytest.mark.parametrize("mode", ["return", "follow_lap"])
def test_bug1_goes_back_only_to_a_point_the_map_as_now_known_leaves_rho_from_walls(mode):
    """Bug1 remembers its closest point from an earlier map; walls seen since may lie within rho
    of it (gap_5017: a goal 9.29 m from a wall, refused by the planner). Going back, the point is
    moved onto what the map as now known certifies: rho from every wall, checked with GEOS."""
    from uavplan.mission.strategies.bug1 import Bug1State

    wall = shapely.box(0, 0, 60, 10)
    at, target = (30.0, -60.0), (30.0, 200.0)
    known = known_around(at, [wall])
    stale = (30.0, -4.0)  # 4 m from the wall: once thought clear
    if mode == "return":
        b = Bug1State(Bug1Mode.RETURN, stale, stale, math.dist(stale, target), 400.0, 1)
    else:  # a lap done just now, the closest point walked being the stale one
        b = Bug1State(Bug1Mode.FOLLOW, stale, stale, math.dist(stale, target), 10_000.0, 0)
    c = choice(known, at, target, Strategy.BUG1, NavigationState(Strategy.BUG1, bug1=b))
    assert c.verdict == Verdict.GO, c.reason
    p = shapely.Point(c.target.point)
    assert wall.distance(p) >= RHO - 1e-6 and known.free.covers(p)
    assert math.dist(c.target.point, stale) < 2 * RHO  # still the place it remembered, moved out


@settings(max_examples=80, deadline=None)
@given(
    along=st.floats(0.0, 30.0),
    off=st.floats(0.0, 20.0),
    angle=st.floats(0.0, 2 * math.pi),
    outside=st.booleans(),
)
def test_a_leave_point_is_progress_only_if_it_is_rho_half_away_and_half_a_rho_along_the_way(along, off, angle, outside):
    """The rule, restated from its words: going to the leave point (moved in by the margin, ``off``
    m from the UAV) is progress when that point is at least rho / 2 from the UAV and, for a UAV
    inside the reachable region, the leave point itself lies at least rho / 2 along the way."""
    from types import SimpleNamespace

    from uavplan.mission.navigation import _leave_is_progress

    region = shapely.box(-50, -50, 50, 50)
    position = (80.0, 0.0) if outside else (0.0, 0.0)
    situation = SimpleNamespace(rho=10.0, position=position)
    # a point drawn exactly rho / 2 away lands a rounding either side of it: no case of the rule
    assume(abs(off - 5.0) > 1e-9)
    point = (position[0] + off * math.cos(angle), position[1] + off * math.sin(angle))
    want = off >= 5.0 and (along >= 5.0 or outside)
    assert _leave_is_progress(situation, region, point, along) == want


def test_the_views_kept_for_a_proof_are_the_captures_nearest_the_last_places_given_up_or_looked_at():
    """One capture per place (the nearest within 4 rho), places given up first, then those looked
    at, latest first, at most four, each once, and never the last capture (the proof has it)."""
    views = [PlaceView((float(x), 0.0), np.array([[float(x), 5.0, 1.0]])) for x in range(0, 200, 10)]
    looked = ((1.0, 0.0, 5.0, 0.0), (52.0, 3.0, 5.0, 0.0), (49.0, -2.0, 5.0, 0.0), (500.0, 0.0, 5.0, 0.0))
    got = views_at_places(views, NavigationState(looked=looked), RHO)
    assert [v.center for v in got] == [(50.0, 0.0), (0.0, 0.0)]  # 500 m: nothing near; 50 m once
    got = views_at_places(views, NavigationState(given_up=((118.0, 30.0),), looked=looked), RHO)
    assert [v.center for v in got] == [(120.0, 0.0), (50.0, 0.0), (0.0, 0.0)]
    many = tuple((float(x) + 1.0, 0.0, 5.0, 0.0) for x in (20, 60, 100, 140, 190))
    got = views_at_places(views, NavigationState(looked=many), RHO)
    assert [v.center for v in got] == [(180.0, 0.0), (140.0, 0.0), (100.0, 0.0), (60.0, 0.0)]  # 190: the last
