"""Paper step 3, the temporary target, by one of three strategies, with a proven ``no_path``.

- ``free-space`` (the default; ``mission.strategies.free_space``): plan on the optimistic map (unknown
  = free, walls seen kept) and go to where that way leaves the certified-safe region;
- ``bug1`` (``mission.strategies.bug1``): Lumelsky and Stepanov's Bug1 on the rho-contour of what is not
  certified free, its memory kept in the mission's state;
- ``closest``: the paper's step 3 taken literally, the reachable point closest to the target
  each iteration. It has no memory, so a U or a long wall is a local minimum: kept to show
  that in ``uavplan bench missions``, not for flying.

Whatever the strategy, the real target is taken as soon as it lies in the reachable region,
and the mission ends ``no_path`` only with a proof from the walls seen (``mission.no_path``);
when a strategy can go no further without one, the verdict is ``unresolved`` and the reason
says why. The state is an input and an output of the ``choose_target`` stage, so the log
replays exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import shapely
from shapely.ops import nearest_points

from uavplan.mapping.codec import Codec, TextEnum, is_empty, json_dataclass, json_field
from uavplan.mapping.known_map import KnownMap, evidence_field
from uavplan.mission.no_path import (
    Proof,
    forbidden_region,
    narrowest_gap,
    prove_no_path,
    prove_no_path_in_view,
    prove_no_path_with_view,
)
from uavplan.mission.strategies.bug1 import (
    Bug1Mode,
    Bug1State,
    after_walk,
    closest_on_contour,
    hit_state,
    obstacle_near,
    same_obstacle,
    walk_contour,
    walls_seen,
)
from uavplan.mission.strategies.free_space import (
    GIVE_UP_RADIUS_RHO,
    Section,
    UncertainPlace,
    describe_place,
    exit_point,
    flyable_keep_m,
    give_up_place,
    leave_point,
    optimistic_path,
    region_length,
    throat,
)
from uavplan.mission.targets import MARGIN, NoReachableRegion, Target, TargetKind, reachable_region, target_of
from uavplan.perception.extract import Extraction

PROGRESS_RHO = 0.5  # a step shorter than half of rho (m) toward the target is no progress
DETOUR = 1.5  # free-space: explore for a way this much shorter than the certified one (and a half horizon)
LOOK_WINDOW_RHO = 3.0  # a place is named, and looked at, at the way's throat within 3 rho round it
LOOK_STEP_RHO = 0.2  # a place is looked at again from a pose at least rho / 5 nearer to it
LOOK_INSET_RHO = 0.05  # a look pose lies rho / 20 inside the reachable region's edge
LOOK_AGAIN = 3  # looks at one place from no nearer pose within rho, beyond the first, each after a gain
LOOK_GAIN_SHARE = 0.001  # "more": this share of the disk of radius 2 rho round the place, certified since
BESIDE_RHO = 0.5  # the optimistic way is followed while within rho / 2 of the reachable region
MAX_HOPS = 2  # flights again to a nearest certifiable point within the arrival tolerance
MAX_GIVE_UPS = 12  # places given up in one iteration before the free-space strategy says unresolved
MARGIN_REACH = 3.0  # the target point moves inward by the tracking margin when that costs < 3 margins


class Strategy(TextEnum):
    FREE_SPACE = "free-space"
    BUG1 = "bug1"
    CLOSEST = "closest"


class Verdict(TextEnum):
    GO = "go"
    NO_PATH = "no_path"  # proven from the walls seen
    UNRESOLVED = "unresolved"  # no way found, none proven closed


@dataclass(frozen=True)
class NavigationState(Codec):
    """What the strategy remembers between iterations (m)."""

    strategy: Strategy = Strategy.FREE_SPACE
    given_up: tuple[tuple[float, float], ...] = ()
    bug1: Bug1State = field(default_factory=Bug1State)
    # places looked at from close up before a give-up: (x, y, the look pose's distance from it,
    # the area certified within 2 rho of the place then), m and m^2
    looked: tuple[tuple[float, ...], ...] = ()
    hops: int = 0  # flights to a nearest certifiable point again, the last one having stopped short


@json_dataclass(frozen=True, eq=False)
class PlaceView(Codec):
    """A capture kept for a proof with the map (``mission.no_path.prove_no_path_with_view``):
    its GNSS fix (m) and its walls seen, rows x, y, u (m)."""

    center: tuple[float, float]
    evidence: np.ndarray = evidence_field()


@dataclass(frozen=True)
class TargetInput(Codec):
    """The ``choose_target`` stage's input: the map, where the UAV is, where it goes, its state."""

    known: KnownMap
    position: tuple[float, float]
    target: tuple[float, float]
    rho: float
    margin_m: float  # kept beyond rho at the temporary target: tracking error and GNSS
    horizon_m: float
    state: NavigationState
    arrival_m: float = 0.0  # how close to the target counts as arrived (m; 0 in older logs: no hops)
    # the last capture's extraction, when the UAV still stands where it took it, and its pose's 3
    # sigma (GNSS m, heading rad): a proof from that view alone (mission.no_path); None in older logs
    view: Extraction | None = None
    view_shift_m: float = 0.0
    view_turn_rad: float = 0.0
    # the capture taken nearest each place looked at (not the last): proofs with the map from
    # where the UAV stood then; empty in older logs
    place_views: tuple[PlaceView, ...] = json_field(omit=is_empty, default=())


@json_dataclass(frozen=True)
class TargetChoice(Codec):
    """Go to ``target``, or stop (``no_path`` proven, or ``unresolved``) and why; the new state."""

    verdict: Verdict
    target: Target | None
    state: NavigationState
    reason: str
    places: tuple[UncertainPlace, ...] = json_field(omit=is_empty, default=())  # an ``unresolved``'s places


MAX_PLACE_VIEWS = 4  # captures kept for proofs with the map: the last places given up or looked at
PLACE_VIEW_REACH_RHO = 4.0  # a capture farther than this many rho from a place saw nothing of it


def views_at_places(views, state: NavigationState, rho: float) -> tuple[PlaceView, ...]:
    """The capture taken nearest each of the last places given up and looked at (within
    ``PLACE_VIEW_REACH_RHO`` rho of it; at most ``MAX_PLACE_VIEWS``), each once, the last
    capture of all left out (the proof has it already).

    Parameters
    ----------
    views : sequence of PlaceView
        Every capture so far, in order.
    state : NavigationState
        Its ``given_up`` places (x, y) and ``looked`` places (x, y, ...), m.
    rho : float
        The safety distance (m).

    Returns
    -------
    tuple of PlaceView
        The captures: the latest place given up first, then the latest looked at.
    """
    chosen: list[int] = []
    centres = np.array([v.center for v in views[:-1]], float).reshape(-1, 2)
    for place in (*reversed(state.given_up), *reversed(state.looked)):
        if len(chosen) == MAX_PLACE_VIEWS or len(centres) == 0:
            break
        d = np.hypot(centres[:, 0] - place[0], centres[:, 1] - place[1])
        k = int(np.argmin(d))
        if d[k] <= PLACE_VIEW_REACH_RHO * rho and k not in chosen:
            chosen.append(k)
    return tuple(views[k] for k in chosen)


def _proven(situation: TargetInput) -> Proof:
    """Whether the walls seen part the UAV from the target: by the known map (each wall with its
    whole uncertainty); or else, when the UAV still stands at its last view's fix, by that view
    alone in its own frame (``mission.no_path.prove_no_path_in_view``); or by the map with one
    view, the last or one taken at a place looked at (``mission.no_path.prove_no_path_with_view``)."""
    forbidden = forbidden_region(situation.known.evidence, situation.rho)  # once, for every proof here
    proof = prove_no_path(situation.known.evidence, situation.position, situation.target, situation.rho, 0.0, forbidden)
    if proof.separated:
        return proof
    views = list(situation.place_views)
    last = situation.view
    if last is not None and len(last.evidence) and tuple(last.center) == tuple(situation.position):
        alone = prove_no_path_in_view(
            last.evidence,
            situation.position,
            situation.target,
            situation.rho,
            situation.view_shift_m,
            situation.view_turn_rad,
        )
        if alone.separated:
            return alone
        views.insert(0, PlaceView(last.center, last.evidence))
    for view in views:
        both = prove_no_path_with_view(
            situation.known.evidence,
            view.evidence,
            view.center,
            situation.position,
            situation.target,
            situation.rho,
            situation.view_shift_m,
            situation.view_turn_rad,
            forbidden=forbidden,
        )
        if both.separated:
            return both
    return proof


def _stop(situation: TargetInput, state: NavigationState, why: str) -> TargetChoice:
    """No way on: ``no_path`` if the walls seen prove it, else ``unresolved``."""
    proof = _proven(situation)
    if proof.separated:
        return TargetChoice(Verdict.NO_PATH, None, state, f"proven: {proof.reason}")
    return TargetChoice(Verdict.UNRESOLVED, None, state, f"{why}; not proven closed: {proof.reason}")


def _with_margin(situation: TargetInput, point) -> tuple[float, float]:
    """``point`` moved into the region that keeps the tracking margin too, if that is near."""
    if situation.margin_m <= 0:
        return point
    try:
        inner = reachable_region(situation.known, situation.position, situation.rho, situation.margin_m)
    except NoReachableRegion:
        return point
    q = nearest_points(inner, shapely.Point(point))[0]
    if math.dist((q.x, q.y), point) <= MARGIN_REACH * situation.margin_m:
        return (float(q.x), float(q.y))
    return point


def _still_reachable(region, point) -> tuple[float, float]:
    """A point remembered from an earlier map (Bug1's closest point), moved onto the reachable
    region as now known when walls seen since put it within rho of them (unchanged otherwise)."""
    p = shapely.Point(point)
    if region.is_empty or region.covers(p):
        return point
    q = nearest_points(region, p)[0]
    return (float(q.x), float(q.y))


def _go(situation: TargetInput, point, kind: TargetKind, state: NavigationState, reason: str) -> TargetChoice:
    """Go to ``point`` (already moved in by the tracking margin)."""
    return TargetChoice(Verdict.GO, target_of(point, kind, situation.target), state, reason)


def _closest_point(situation: TargetInput, region) -> tuple[float, float]:
    """The region's point closest to the target, moved in by the tracking margin."""
    p = nearest_points(region, shapely.Point(situation.target))[0]
    return _with_margin(situation, (float(p.x), float(p.y)))


def _progress(situation: TargetInput, point) -> float:
    return math.dist(situation.position, situation.target) - math.dist(point, situation.target)


def free_space_step(situation: TargetInput, region) -> TargetChoice:
    """The free-space strategy: head for the target on the optimistic map; where its way leaves
    the reachable region, go to the leave point; give up places that prove unreachable.

    Parameters
    ----------
    situation : TargetInput
        What the UAV knows, where it is, the target, rho and the strategy's state.
    region : shapely.Geometry
        The reachable region.

    Returns
    -------
    TargetChoice
        The temporary target (or a reasoned stop) and the next state.
    """
    zones = list(situation.state.given_up)
    flyable = flyable_keep_m(situation.rho, situation.margin_m)
    band = None  # _beside_band, made once when first needed (the region is the same each give-up)
    for _ in range(MAX_GIVE_UPS):
        path = None
        for keep in (flyable, None):  # a followable way first, then any
            path = optimistic_path(
                situation.known.evidence, zones, situation.position, situation.target, situation.rho, keep
            )
            if path is not None:
                break
        if path is None:
            state = replace(situation.state, given_up=tuple(zones))
            proof = _proven(situation)
            if proof.separated:  # the raster (disks rounded down) may leave open what GEOS proves closed
                return TargetChoice(Verdict.NO_PATH, None, state, f"proven: {proof.reason}")
            open_way = (
                optimistic_path(situation.known.evidence, (), situation.position, situation.target, situation.rho)
                if zones
                else None
            )
            if open_way is not None:
                places = tuple(_place_on_way(situation, open_way, z, flyable) for z in zones)
                return TargetChoice(
                    Verdict.UNRESOLVED,
                    None,
                    state,
                    f"every way left passes one of {len(zones)} places the camera could not "
                    f"certify from where the UAV went (not proven closed): " + "; ".join(p.describe() for p in places),
                    places,
                )
            gap = narrowest_gap(situation.known.evidence, situation.position, situation.target, situation.rho)
            places = ()
            if gap is not None:  # look at the way the proof leaves open from nearer, else name it
                centre, width = gap
                look = _look_pose(situation, region, centre)
                if look is not None:
                    return _go_look(
                        situation,
                        state,
                        look,
                        centre,
                        f"the walls seen leave a way {width:.1f} m wide at ({centre[0]:.0f}, {centre[1]:.0f}) m "
                        f"for a point keeping rho - u from them: looking at it from {math.dist(look, centre):.0f} m "
                        "to prove it closed",
                    )
                seen = describe_place(situation.known.evidence, situation.known.free, centre, situation.rho, flyable)
                why = (
                    f"the walls seen leave a way {width:.1f} m wide here for a point keeping rho - u from them: "
                    "too narrow for the optimistic map to plan through, not closed by the evidence"
                )
                places = (replace(seen, why=why),)
            return TargetChoice(
                Verdict.UNRESOLVED,
                None,
                state,
                f"no way on the optimistic map; not proven closed: {proof.reason}"
                + "".join(f"; {p.describe()}" for p in places),
                places,
            )
        leave, along, after = leave_point(path, region)
        point = _with_margin(situation, leave)
        way = f"the optimistic way ({shapely.LineString(path).length:.0f} m)"
        goal, why = None, ""
        if _leave_is_progress(situation, region, point, along) or after is None:
            goal, why = point, f"{way} leaves certified space after {along:.0f} m"
        else:
            band = _beside_band(situation, region) if band is None else band
            beside = _beside_leave_point(situation, path, region, band)
            if beside is not None:
                goal, why = beside, f"{way} runs beside certified space: following it there"
        if goal is not None:
            return _go(situation, goal, TargetKind.LEAVE_POINT, replace(situation.state, given_up=tuple(zones)), why)
        place = give_up_place(path, point, situation.rho)
        section = _throat_round(situation, path, place)
        aim = place if section is None else section.middle
        look = _look_pose(situation, region, aim)
        if look is not None:
            again = " again" if _earlier_looks(situation, aim) else ""
            return _go_look(
                situation,
                replace(situation.state, given_up=tuple(zones)),
                look,
                aim,
                f"the place at ({aim[0]:.0f}, {aim[1]:.0f}) m could not be certified from here: "
                f"looking at it{again} from the nearest safe pose, {math.dist(look, aim):.0f} m from it, "
                "before giving it up",
            )
        zones.append(place)
    return _stop(
        situation,
        replace(situation.state, given_up=tuple(zones)),
        f"gave up {MAX_GIVE_UPS} places in one iteration, none certifiable from here",
    )


def _leave_is_progress(situation: TargetInput, region, point, along: float) -> bool:
    """Whether going to the leave point (``point``, moved in by the tracking margin) is progress:
    at least rho / 2 from the UAV, and, for a UAV inside the reachable region, at least rho / 2
    along the way too. A way that leaves reach a metre ahead is no progress however far the
    margin moves its point (sideways or back): going there and coming back beside the way, the
    UAV would swap between the two for ever (gap_11009 with Bug1, 100 iterations)."""
    step = PROGRESS_RHO * situation.rho
    if math.dist(point, situation.position) < step:
        return False
    return along >= step or not region.covers(shapely.Point(situation.position))


def _beside_band(situation: TargetInput, region):
    """The reachable region grown by ``BESIDE_RHO * rho`` (``_beside_leave_point``'s band)."""
    return region.buffer(BESIDE_RHO * situation.rho, quad_segs=4)


def _beside_leave_point(situation: TargetInput, path, region, band) -> tuple[float, float] | None:
    """Where the optimistic way, followed within ``band`` (``_beside_band``: the reachable region
    grown by ``BESIDE_RHO * rho``), leaves it, moved onto the region (``_nearest_inset``), when
    that is progress (rho / 2 from the UAV); None otherwise. The optimistic way keeps only rho - u
    from the walls seen, so down a corridor or out of a bay it can run a few metres outside the
    reachable region all along while the region itself goes the same way: its leave point would
    then be where the UAV stands, and the place ahead given up, although the region leads on."""
    leave, _, _ = leave_point(path, band)
    point = _nearest_inset(situation, region, (float(leave[0]), float(leave[1])))
    return point if math.dist(point, situation.position) >= PROGRESS_RHO * situation.rho else None


def _go_look(situation: TargetInput, state: NavigationState, look, aim, reason: str) -> TargetChoice:
    """Go and look at ``aim`` from ``look``; the look is remembered as (aim, its distance from
    ``look``, the area certified round it now) for ``_look_pose``'s rules."""
    seen_from = (*aim, math.dist(look, aim), _certified_round(situation, aim))
    return _go(situation, look, TargetKind.LOOK, replace(state, looked=(*state.looked, seen_from)), reason)


def _nearest_inset(situation: TargetInput, region, aim) -> tuple[float, float]:
    """The reachable point nearest to ``aim``, ``LOOK_INSET_RHO * rho`` inside the region's edge
    (a point drawn on the edge may fall a hair inside rho), m."""
    try:
        inset = reachable_region(situation.known, situation.position, situation.rho, LOOK_INSET_RHO * situation.rho)
    except NoReachableRegion:
        inset = region
    q = nearest_points(inset if not inset.is_empty else region, shapely.Point(aim))[0]
    return (float(q.x), float(q.y))


def _place_on_way(situation: TargetInput, way: np.ndarray, zone, keep_m: float) -> UncertainPlace:
    """A given-up place described where the way through it squeezes most: the narrowest
    cross-section (``throat``) within ``LOOK_WINDOW_RHO`` rho around the way's point
    nearest the zone's centre; at the centre itself when the way passes the zone by or no
    cross-section there has walls on both sides. The centre is where the give-up was made,
    some way past the gate; its own nearest walls would say how wide the place behind it is."""
    section = _throat_round(situation, way, zone)
    known = situation.known
    if section is None:
        return describe_place(known.evidence, known.free, zone, situation.rho, keep_m)
    return describe_place(known.evidence, known.free, section.middle, situation.rho, keep_m, section)


def _throat_round(situation: TargetInput, way: np.ndarray, zone) -> Section | None:
    """The way's narrowest cross-section (``throat``) within ``LOOK_WINDOW_RHO`` rho centred on
    its point nearest ``zone``: where a place given up there is named and looked at. None when
    the way passes the zone by, or no cross-section there has walls on both sides."""
    rho = situation.rho
    line = shapely.LineString(way)
    centre = shapely.Point(zone)
    if line.distance(centre) > GIVE_UP_RADIUS_RHO * rho:
        return None
    s = line.project(centre)
    start = line.interpolate(max(s - LOOK_WINDOW_RHO * rho / 2, 0.0))
    return throat(way, situation.known.evidence, (start.x, start.y), LOOK_WINDOW_RHO * rho)


def _look_pose(situation: TargetInput, region, aim) -> tuple[float, float] | None:
    """Where to look at a place about to be given up: the reachable point nearest to ``aim``
    (the way's throat there, ``throat``). A capture from there sees the place's walls at the
    shortest range the UAV may have, where the heading's share of the margins is smallest, and
    a gate from in front, down its axis. It is not moved in by the tracking margin (only by
    ``LOOK_INSET_RHO``): in front of a gate the reachable region is a spike and that would
    cost metres of range; a UAV that ends the look inside rho of what is uncertified plans its
    way out (``escape``).

    A place is looked at again while each look comes closer: when every earlier look at it
    (within a give-up disk) stood at least ``LOOK_STEP_RHO * rho`` farther from it than this
    pose does (a look certifies more, the reachable region grows toward the place, the next
    pose is nearer: a gate is approached look by look; the distances fall by a fixed step, so
    this ends). From no nearer pose within rho of it (in a gate's mouth: there it is the width
    across that is short, not the range), even where the UAV stands, it is looked at once, and
    again, up to ``LOOK_AGAIN`` times, while the last look certified more of it
    (``_looked_again``). Farther off, a look from no nearer, or from where the UAV stands, sees
    what the last capture saw. None when no rule leaves a look: the place is then given up."""
    step = LOOK_STEP_RHO * situation.rho
    look = _nearest_inset(situation, region, aim)
    d = math.dist(look, aim)
    earlier = _earlier_looks(situation, aim)
    # a log from before distances were kept has (x, y): looked at from the place itself
    nearer = not earlier or d <= min(seen[2] if len(seen) > 2 else 0.0 for seen in earlier) - step
    if nearer and math.dist(look, situation.position) >= step:
        return look
    if d > situation.rho:
        return None
    return look if not earlier or _looked_again(situation, earlier) else None


def _earlier_looks(situation: TargetInput, aim) -> list[tuple[float, ...]]:
    """The looks so far at the place round ``aim`` (within a give-up disk), oldest first."""
    radius = GIVE_UP_RADIUS_RHO * situation.rho
    return [seen for seen in situation.state.looked if math.dist(aim, seen[:2]) <= radius]


def _looked_again(situation: TargetInput, earlier) -> bool:
    """Whether a place looked at from no nearer pose is worth another look: fewer than
    ``LOOK_AGAIN`` looks at it so far beyond the first, and the last one certified more of it
    (at least ``LOOK_GAIN_SHARE`` of the disk of radius 2 rho round where that look aimed,
    certified since it was decided). Each capture's pose is off by an error of its own, and
    each certified region is eroded by the whole margin for it, so the union of two captures
    of a gate is wider than either by as much as their errors differ across it: a look from
    where the UAV already stands can still certify more."""
    last = earlier[-1]
    if len(earlier) > LOOK_AGAIN or len(last) < 4:
        return False
    gain = LOOK_GAIN_SHARE * math.pi * (2 * situation.rho) ** 2
    return _certified_round(situation, last[:2]) >= last[3] + gain


def _certified_round(situation: TargetInput, aim) -> float:
    """The area certified free within 2 rho of ``aim`` (m^2): a gate's walls on either side of
    its centre and their faces some way in."""
    disk = shapely.Point(aim).buffer(2 * situation.rho, quad_segs=16)
    return float(situation.known.free.intersection(disk).area)


def _bug1_unproven(situation: TargetInput, region, why: str) -> TargetChoice:
    """Bug1 can go no further: it says the target is unreachable, or its contour cannot be
    followed (no wall seen to go round, the contour ends where the UAV stands). With the walls
    seen proving it, ``no_path``; if they do not (the obstacle as seen is not the obstacle as it
    is: a spiral's mouth looks closed from outside), the mission goes on with the free-space
    strategy, and says so: every stop that is neither a proof nor a limit goes on."""
    proof = _proven(situation)
    if proof.separated:
        return TargetChoice(Verdict.NO_PATH, None, situation.state, f"proven: {proof.reason}")
    switched = replace(situation, state=replace(situation.state, strategy=Strategy.FREE_SPACE))
    out = free_space_step(switched, region)
    return replace(out, reason=f"{why}, but the walls seen do not close the way: on with free-space; {out.reason}")


def _ahead(situation: TargetInput) -> tuple[float, float]:
    """A point 2 rho from the UAV toward the target: where the obstacle in the way is."""
    d = math.dist(situation.position, situation.target)
    k = min(1.0, 2 * situation.rho / d) if d > 0 else 0.0
    return (
        situation.position[0] + k * (situation.target[0] - situation.position[0]),
        situation.position[1] + k * (situation.target[1] - situation.position[1]),
    )


def bug1_step(situation: TargetInput, region) -> TargetChoice:
    """Bug1: toward the target; at an obstacle, go round it (obstacle on the right) and leave it
    from the point closest to the target.

    Parameters
    ----------
    situation : TargetInput
        What the UAV knows, where it is, the target, rho and the strategy's state.
    region : shapely.Geometry
        The reachable region.

    Returns
    -------
    TargetChoice
        The temporary target (or a reasoned stop) and the next state.
    """
    b = situation.state.bug1
    if b.mode in (Bug1Mode.TOWARD, Bug1Mode.LEAVE):
        p = _closest_point(situation, region)
        if _progress(situation, p) > PROGRESS_RHO * situation.rho:
            state = replace(situation.state, bug1=replace(b, mode=Bug1Mode.TOWARD))
            return _go(situation, p, TargetKind.CLOSEST, state, "toward the target")
        walls = (
            walls_seen(situation.known.evidence, flyable_keep_m(situation.rho, situation.margin_m))
            if b.mode == Bug1Mode.LEAVE
            else None
        )
        if walls is not None and same_obstacle(walls, b.hit, _ahead(situation)):
            assert b.closest_distance_m is not None  # a lap (LEAVE) starts at a hit point, closest known
            better = closest_on_contour(obstacle_near(walls, b.hit), region, situation.target)
            if better is not None and better[1] < b.closest_distance_m - PROGRESS_RHO * situation.rho:
                b = replace(b, mode=Bug1Mode.RETURN, closest=better[0], closest_distance_m=better[1])
                return _go(
                    situation,
                    _with_margin(situation, better[0]),
                    TargetKind.BUG1_CLOSEST,
                    replace(situation.state, bug1=b),
                    "the obstacle grew while going round: back to its new closest point",
                )
            return _bug1_unproven(
                situation, region, "Bug1 went round the obstacle and its closest point leads no closer"
            )
        b = hit_state(b, situation.position, situation.target)  # a new obstacle (or the first)
    if b.mode == Bug1Mode.RETURN:
        assert b.closest is not None  # every way into RETURN sets it
        if math.dist(situation.position, b.closest) > PROGRESS_RHO * situation.rho:
            return _go(
                situation,
                _with_margin(situation, _still_reachable(region, b.closest)),
                TargetKind.BUG1_CLOSEST,
                replace(situation.state, bug1=b),
                "lap done: back to the contour's point closest to the target",
            )
        return bug1_step(
            replace(situation, state=replace(situation.state, bug1=replace(b, mode=Bug1Mode.LEAVE))), region
        )
    obstacle = obstacle_near(
        walls_seen(situation.known.evidence, flyable_keep_m(situation.rho, situation.margin_m)), b.hit
    )
    if obstacle is None:
        return _bug1_unproven(
            replace(situation, state=replace(situation.state, bug1=b)),
            region,
            "Bug1 met an obstacle but no wall was seen to go round",
        )
    walk = walk_contour(
        obstacle,
        region,
        situation.position,
        situation.target,
        situation.rho,
        situation.horizon_m,
        b,
        situation.known.evidence,
    )
    after = after_walk(b, walk)
    if walk.lap_done:
        return _go(
            situation,
            _with_margin(situation, _still_reachable(region, after.closest)),
            TargetKind.BUG1_CLOSEST,
            replace(situation.state, bug1=after),
            f"lap done after {after.travelled_m:.0f} m: back to the closest point",
        )
    if walk.walked_m < PROGRESS_RHO * situation.rho:
        return _bug1_unproven(
            replace(situation, state=replace(situation.state, bug1=after)),
            region,
            "the contour ends where the UAV stands",
        )
    return _go(
        situation,
        _with_margin(situation, walk.stop),
        TargetKind.BOUNDARY,
        replace(situation.state, bug1=after),
        f"following the obstacle: {walk.why}, {after.travelled_m:.0f} m round so far",
    )


def closest_step(situation: TargetInput, region) -> TargetChoice:
    """The paper's rule: the reachable point closest to the target (stops at a local minimum).

    Parameters
    ----------
    situation : TargetInput
        What the UAV knows, where it is, the target, rho and the strategy's state.
    region : shapely.Geometry
        The reachable region.

    Returns
    -------
    TargetChoice
        The temporary target (or a reasoned stop) and the next state.
    """
    p = _closest_point(situation, region)
    if _progress(situation, p) <= PROGRESS_RHO * situation.rho:
        return _stop(
            situation, situation.state, "the reachable point closest to the target leads no closer (a local minimum)"
        )
    return _go(situation, p, TargetKind.CLOSEST, situation.state, "the reachable point closest to the target")


STEPS = {Strategy.FREE_SPACE: free_space_step, Strategy.BUG1: bug1_step, Strategy.CLOSEST: closest_step}


def choose_target(situation: TargetInput) -> TargetChoice:
    """Paper step 3: the temporary target by ``situation.state.strategy``, or a reasoned stop.

    Parameters
    ----------
    situation : TargetInput
        What the UAV knows, where it is, the target, rho and the strategy's state.

    Returns
    -------
    TargetChoice
        The temporary target (or a reasoned stop) and the next state.
    """
    try:
        region = reachable_region(situation.known, situation.position, situation.rho)
    except NoReachableRegion as e:
        return _stop(situation, situation.state, str(e))
    near = None if region.covers(shapely.Point(situation.target)) else _near_target(situation, region)
    if near is not None:
        return near
    if region.covers(shapely.Point(situation.target)):
        t = (float(situation.target[0]), float(situation.target[1]))
        direct = TargetChoice(Verdict.GO, Target(t, TargetKind.TARGET, 0.0), situation.state, "the target is reachable")
        if situation.state.strategy != Strategy.FREE_SPACE:
            return direct
        return _shortcut(situation, region, direct)
    return STEPS[situation.state.strategy](situation, region)


def _near_target(situation: TargetInput, region) -> TargetChoice | None:
    """A destination in certified free space but too close to what is not (a wall, a shadow):
    ``no_path`` if the walls seen prove it closer than rho to one; else go to the nearest
    certifiable point (the reachable point nearest to it, just inside the region's edge,
    ``_nearest_inset``, when that is within rho of it), while that brings the UAV at least
    ``LOOK_STEP_RHO * rho`` nearer: each capture from nearer the wall certifies the ground
    closer to it, so the approach goes on look by look; once no such step is left,
    ``unresolved``, saying how close it could safely get (the mission has ended ``reached``
    before if that is within the arrival tolerance). None when the destination is not such a
    place, or when the inset point is farther than rho from it (the inset region parts from it
    at a gate): the strategy goes on.

    Parameters
    ----------
    situation : TargetInput
        What the UAV knows, where it is, the target, rho and the strategy's state.
    region : shapely.Geometry
        The reachable region (not covering the target).

    Returns
    -------
    TargetChoice or None
        Go to the nearest certifiable point, or stop there; None otherwise.
    """
    target = shapely.Point(situation.target)
    q = nearest_points(region, target)[0]
    if q.distance(target) > situation.rho:
        return None
    proof = _proven(situation)
    if proof.separated:  # closer than rho to a wall seen: no rho-safe way to it at all
        return TargetChoice(Verdict.NO_PATH, None, situation.state, f"proven: {proof.reason}")
    point = _nearest_inset(situation, region, situation.target)
    if math.dist(point, situation.target) > situation.rho:
        # the region reaches the target's side only through a gate the inset closes (ring_17008:
        # the nearest inset point was the UAV's own, 120 m off): not a place beside a wall
        return None
    clearance = float(situation.known.free.boundary.distance(target))
    needed = situation.rho * MARGIN + situation.margin_m
    short = math.dist(situation.position, situation.target)
    step = _progress(situation, point) >= LOOK_STEP_RHO * situation.rho
    hop = not step and _hop_again(situation, point, short)
    if step or hop:
        again = f" again: the last flight stopped {short:.1f} m short" if hop else ""
        return _go(
            situation,
            point,
            TargetKind.NEAREST,
            replace(situation.state, hops=situation.state.hops + 1) if hop else situation.state,
            f"the target is {clearance:.1f} m from what the camera could not certify free (a temporary "
            f"target keeps {needed:.1f} m): going to the nearest certifiable point{again}, "
            f"{math.dist(point, situation.target):.1f} m from it",
        )
    why = f"the nearest certifiable point, where the UAV stands, is {short:.1f} m short of it"
    place = UncertainPlace((float(situation.target[0]), float(situation.target[1])), None, needed, why, clearance)
    return TargetChoice(
        Verdict.UNRESOLVED,
        None,
        situation.state,
        f"as close as is safe: {place.describe()}",
        (place,),
    )


def _hop_again(situation: TargetInput, point, short: float) -> bool:
    """Whether to fly to the nearest certifiable point ``point`` once more although it is no
    step nearer: it lies within the arrival tolerance of the target while the UAV, ``short`` m
    from it, does not (the last flight stopped off its end by the GNSS error it steers on:
    tour_12016, 2.7 m short of a destination whose nearest certifiable point was 1.6 m from it,
    with 2.5 m to arrive). At most ``MAX_HOPS`` times a destination."""
    arrive = situation.arrival_m
    return situation.state.hops < MAX_HOPS and math.dist(point, situation.target) <= arrive < short


def _shortcut(situation: TargetInput, region, direct: TargetChoice) -> TargetChoice:
    """Free-space, with the target reachable through certified space: if that way is a long
    detour (``DETOUR`` times the optimistic way, and half a horizon more), go and look where
    the optimistic way first leaves certified space instead (giving up places that cannot be
    certified from here, as ``free_space_step`` does); else ``direct``. The known map only
    grows, so the certified way only shortens and the optimistic one only lengthens: this
    settles."""
    zones = list(situation.state.given_up)
    certified = None
    for _ in range(MAX_GIVE_UPS):
        path = optimistic_path(
            situation.known.evidence,
            zones,
            situation.position,
            situation.target,
            situation.rho,
            flyable_keep_m(situation.rho, situation.margin_m),
        )
        if path is None:
            break
        optimistic = float(shapely.LineString(path).length)
        if certified is None:
            certified = region_length(region, situation.position, situation.target)
        if certified <= DETOUR * optimistic or certified - optimistic <= situation.horizon_m / 2:
            break
        out = exit_point(path, region)
        if out is None:
            break
        point = _with_margin(situation, out)
        if math.dist(point, situation.position) >= PROGRESS_RHO * situation.rho:
            return _go(
                situation,
                point,
                TargetKind.LEAVE_POINT,
                replace(situation.state, given_up=tuple(zones)),
                f"the certified way (~{certified:.0f} m) is a detour: looking where the optimistic way "
                f"({optimistic:.0f} m) leaves certified space",
            )
        zones.append(give_up_place(path, point, situation.rho))
    return replace(direct, state=replace(situation.state, given_up=tuple(zones)))


def closest_reachable_target(problem, target) -> Target:
    """When the graph cannot reach the chosen point: its reachable vertex closest to the real
    ``target`` (``problem`` holds the map, the UAV's position as start, the point as goal).

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    target : tuple of float
        The target point (x, y), m.

    Returns
    -------
    Target
        The vertex, kind ``temporary (reachable vertex)``.
    """
    from uavplan.planning.interest_points.planner import reachable_points

    pts = reachable_points(problem)
    d = np.hypot(pts[:, 0] - target[0], pts[:, 1] - target[1])
    best = int(np.argmin(d))
    return Target((float(pts[best, 0]), float(pts[best, 1])), TargetKind.REACHABLE_VERTEX, float(d[best]))
