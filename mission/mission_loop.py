"""The mission of paper section III, steps 1-7, as a sequence of named steps over the stages.

``run_mission(scenario, run, ...)`` drives the stages through ``run(stage_name, input) ->
output``, which the orchestrator (``pipeline.mission_run``) provides to record every call;
the loop itself does no I/O. Each iteration (``Mission.iterate``):

1. ``look``: capture and extract at the current pose, merge into the known map;
2. ``choose``: the temporary target by the strategy (``mission.navigation``), or a stop;
3. ``check the energy`` on the straight distance there plus the straight way home;
4. ``plan``: from the UAV (out of rho first, by the shortest way, if a leg ended a little
   inside it: ``escape``) to the temporary target in the certified map, by the exact method
   (``plan_exact``, ``planning.exact.method``: ``MISSION_METHOD``), or by the paper's interest
   points (``plan``) and, where that graph cannot reach it (a passage barely wider than 2
   rho), the exact method;
5. the way home from there: planned in the certified map, or back along the route flown if
   that is shorter; ``check the energy`` for the leg and that way home;
6. ``fly``; the UAV's real position after the leg is the next pose.

It ends (``Outcome``) ``reached``; ``energy`` (the next leg and the way home no longer fit:
the UAV flies home first, by the shorter of the planned way and the route flown);
``no_path`` (proven from the walls seen); ``unresolved`` (no way found, none proven closed:
the reason says why); or ``iteration_limit``.

A scenario with several destinations (``targets``) is a tour: before every leg the
``order_tour`` stage (``mission.tour``) orders the destinations left from what the UAV
knows and leaves out those the energy cannot take (*not attempted*); a destination proven
unreachable (``no_path``) is *skipped* with its reason, and the tour goes on to the next; one
the strategy cannot resolve (``unresolved``) is *deferred* once: tried again, afresh, after the
others, when the map knows more, and skipped only if it is unresolved again; after the last,
home is the target, found by the same strategy (every leg keeps a known way home in the
energy, so that is never a risk; should the strategy find no way, the UAV flies the known way
home). The tour ends
``reached`` (every destination reached), ``partial`` (some skipped), ``energy`` or
``iteration_limit``; ``MissionSummary.destinations`` says what became of each.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import field

from uavplan.mapping.codec import Codec, TextEnum, always, json_dataclass, json_field
from uavplan.mapping.known_map import KnownMap, planning_map
from uavplan.mapping.obstacle_map import ObstacleMap
from uavplan.mapping.points import xy as point_xy
from uavplan.mapping.scenario import Scenario
from uavplan.mapping.world_file import PlanningProblem
from uavplan.mission.energy import EnergyInput, check_energy
from uavplan.mission.flight import Disturbances, FlightInput
from uavplan.mission.navigation import NavigationState, PlaceView, Strategy, TargetInput, Verdict, views_at_places
from uavplan.mission.pose import gauss_markov_error, pose_error
from uavplan.mission.stages import (
    PLAN_STAGE,
    STAGES,
    CaptureInput,
    ExtractInput,
    FlyInput,
    MapInput,
    MapSource,
    StageName,
    check_energy_stage,
)
from uavplan.mission.targets import EscapeInput, Target, TargetKind
from uavplan.mission.tour import TourInput
from uavplan.perception.camera import Camera
from uavplan.perception.evidence import pose_margins
from uavplan.perception.extract import Extraction, ExtractionSettings
from uavplan.planning.errors import GoalTooCloseError, NoPathError, PlanningError, StartTooCloseError
from uavplan.planning.result import Method

REACHED_M = 1.0  # the UAV is at the target when it stops this close, plus 3 sigma of its GNSS error
TRACKING_MARGIN_M = 1.0  # kept beyond rho at a temporary target, plus 3 sigma GNSS
FLIGHT_OVERHEAD = 0.02  # a flight's track beyond its plan, besides its ends' offsets (docs/navigation.md)
TURN_ERROR_RHO = 0.5  # with the turn profile, V slows so that the tracking error stays under rho / 2
HOME_SEED = 10_000  # the flight home draws its noise from seed + HOME_SEED
FLIGHT_GNSS_STREAM = 0xF1 << 48  # a flight's step of the GNSS error draws from its seed + this


class Outcome(TextEnum):
    RUNNING = "running"
    REACHED = "reached"
    ENERGY = "energy"
    NO_PATH = "no_path"
    UNRESOLVED = "unresolved"
    ITERATION_LIMIT = "iteration_limit"
    PARTIAL = "partial"  # a tour flown to its end, with some destinations skipped (their reasons say why)


class DestinationStatus(TextEnum):
    """What became of one destination of the mission."""

    PENDING = "pending"
    REACHED = "reached"
    SKIPPED = "skipped"  # proven unreachable, or no way found: the reason says which
    NOT_ATTEMPTED = "not attempted"  # the energy (or the iteration limit) did not allow it


def _straight(points) -> tuple[float, tuple]:
    """The straight stretches through ``points``: their length (m), and the same as the exact
    method's pieces (``("segment", a, b)``), for a way flown on its pieces; (0, ()) for fewer
    than two points."""
    pairs = list(zip(points, points[1:]))
    return sum(math.dist(a, b) for a, b in pairs), tuple(("segment", tuple(a), tuple(b)) for a, b in pairs)


def arrival_tolerance(scenario: Scenario) -> float:
    """How close (m) counts as arrived: the UAV steers on its GNSS fix, which wanders by sigma.

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario (world, start, targets, camera, noise, battery).

    Returns
    -------
    float
        The tolerance (m).
    """
    return REACHED_M + 3 * scenario.noise.gnss_sigma_m


def capture_seed(scenario: Scenario, iteration: int) -> int:
    """The photos' noise seed of an iteration: distinct per iteration and per scenario seed.

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario (world, start, targets, camera, noise, battery).
    iteration : int
        The iteration (1-based).

    Returns
    -------
    int
        The seed: ``seed * 1000 + iteration``, reduced modulo 2^63 (the same number for every
        scenario seed below 9.2e15; beyond, the stated rule keeps it a 64-bit seed).
    """
    return (scenario.seed * 1000 + iteration) % 2**63


MISSION_METHOD = Method.EXACT
"""How the mission plans its legs by default: the exact method (tangents and arcs), which the
mission benchmark measured better than the paper's interest points (``uavplan bench missions
--method interest-points --method exact``: the same missions right, no contact, less flown;
README, ``uavplan mission``). ``uavplan plan`` keeps the paper's method as its default."""


@json_dataclass
class MissionSummary(Codec):
    """What happened (SI units); ``iterations`` counts the captures."""

    outcome: Outcome = Outcome.RUNNING
    reason: str = ""
    strategy: Strategy = Strategy.FREE_SPACE
    map_source: MapSource = MapSource.FREE_REGION
    method: Method = Method.INTEREST_POINTS  # a log from before the field: the only method then
    iterations: int = 0
    distance_m: float = 0.0
    energy_used_j: float = 0.0
    energy_left_j: float = 0.0
    min_clearance_m: float = json_field(infinite_as_null=True, default=math.inf)
    max_tracking_error_m: float = 0.0
    position: tuple[float, float] = (0.0, 0.0)
    escapes: int = 0
    temporary_targets: list = field(default_factory=list)
    target_kinds: list = field(default_factory=list)
    planned_paths: list = field(default_factory=list)
    escaped_legs: list = field(default_factory=list)  # planned paths that begin by leaving rho (``start_point``)
    flown_tracks: list = field(default_factory=list)
    destinations: list = field(default_factory=list)  # per destination: index, name, point, status, reason
    visit_order: list = field(default_factory=list)  # the destinations reached, by name, in order
    # an ``unresolved`` ending's places (centre, width seen, width needed, why: UncertainPlace)
    uncertain_places: list = field(default_factory=list)
    known: KnownMap | None = json_field(omit=always, default=None)  # the map at the end (plots only)


class Mission:
    """One mission's state; each method is a named step of the loop (``run_mission``)."""

    def __init__(
        self,
        scenario: Scenario,
        run,
        strategy: Strategy,
        turn_profile: bool,
        map_source: MapSource = MapSource.FREE_REGION,
        method: Method = MISSION_METHOD,
    ):
        self.scenario, self._record, self.turn_profile, self.map_source = scenario, run, turn_profile, map_source
        self.clock_s = 0.0  # mission time (s): each stage's simulated time (mission.stages), as the log's
        # the last capture's pose error and the mission time it was taken at (gauss-markov); the
        # GNSS error's last known value and time apart from it: a flight carries it on
        self._captured: tuple[tuple[float, float, float], float] | None = None
        self._gnss: tuple[tuple[float, float], float] | None = None
        self.view: Extraction | None = None  # the last capture's extraction (a proof from it alone)
        self.views: list[PlaceView] = []  # every capture's fix and walls seen (proofs with the map)
        self.plan_stage = PLAN_STAGE[method]
        self.camera = Camera.of_settings(scenario.camera)
        self.settings = ExtractionSettings.for_noise(scenario.noise)
        self.destinations = scenario.destinations
        self.is_tour = len(self.destinations) > 1 or scenario.return_home  # a tour comes home
        self.current: int | None = None if self.is_tour else 0
        self.target = self.destinations[0].point
        self.last_decision = ""  # the last choose_target's reason (an iteration limit repeats it)
        self.summary = MissionSummary(
            strategy=strategy,
            map_source=map_source,
            method=method,
            energy_left_j=scenario.battery_j,
            position=point_xy(scenario.start),
        )
        self.summary.destinations = [
            {
                "index": k,
                "name": d.name,
                "point": list(d.point),
                "status": DestinationStatus.PENDING,
                "reason": "",
                "iteration": None,
            }
            for k, d in enumerate(self.destinations)
        ]
        self._looked_at: tuple[float, float] | None = None  # where the last capture was taken
        self.deferred: set[int] = set()  # tour destinations once unresolved: tried again after the others
        self.homing = False  # a tour after its last destination: home is the target
        self.route = [tuple(scenario.start)]  # the way flown (planned vertices): known safe
        self.route_m = 0.0
        self.known: KnownMap | None = None
        self.state = NavigationState(strategy)
        self._map: tuple[KnownMap, tuple[float, float], ObstacleMap] | None = None  # see planning_map()
        # What the UAV knows of where it is (its GNSS fix): every decision and plan starts
        # there; ``summary.position`` is the truth, for rendering and judging only.
        self.fix = self.fix_at(scenario.start, 1)

    def run(self, stage: StageName, inputs):
        """Run one stage through the recorder, and advance the mission's clock by its time.

        Parameters
        ----------
        stage : StageName
            The stage.
        inputs : object
            Its input record.

        Returns
        -------
        object
            Its output.
        """
        out = self._record(stage, inputs)
        self.clock_s += STAGES[StageName(stage)].simulated_s(inputs, out)
        return out

    def pose_error_at(self, iteration: int) -> tuple[float, float, float]:
        """The pose estimate's error at iteration ``iteration``'s capture, taken now: a fresh
        draw (``independent``) or the Gauss-Markov step from the last capture's error over the
        mission time since (``gauss-markov``, ``mission.pose.gauss_markov_error``).

        Parameters
        ----------
        iteration : int
            The iteration whose capture comes next (1-based).

        Returns
        -------
        tuple of float
            (dx m, dy m, dyaw rad).
        """
        noise, seed = self.scenario.noise, capture_seed(self.scenario, iteration)
        if noise.model != "gauss-markov":
            return pose_error(seed, noise.gnss_sigma_m, noise.heading_sigma_deg)
        sigmas, taus = (noise.gnss_sigma_m, noise.heading_sigma_deg), (noise.gnss_tau_s, noise.heading_tau_s)
        if self._captured is None or self._gnss is None:
            return gauss_markov_error(None, 0.0, seed, sigmas, taus)
        (_, _, dyaw), heading_at = self._captured
        gnss, gnss_at = self._gnss
        elapsed = (self.clock_s - gnss_at, self.clock_s - heading_at)
        return gauss_markov_error((*gnss, dyaw), elapsed, seed, sigmas, taus)

    def gnss_error_now(self, seed: int) -> tuple[float, float] | None:
        """The GNSS fix's error now, for a flight to carry on (``gauss-markov``): the last known
        error stepped over the mission time since (``mission.pose.gauss_markov_error``, seeded by
        the flight's seed); None under ``independent`` or before any capture (the flight then
        draws its own).

        Parameters
        ----------
        seed : int
            The flight's disturbances' seed.

        Returns
        -------
        tuple of float or None
            (dx, dy), m.
        """
        noise = self.scenario.noise
        if noise.model != "gauss-markov" or self._gnss is None:
            return None
        gnss, at_s = self._gnss
        sigmas, taus = (noise.gnss_sigma_m, 0.0), (noise.gnss_tau_s, noise.heading_tau_s)
        own = (seed + FLIGHT_GNSS_STREAM) % 2**63  # apart from every capture's seed
        dx, dy, _ = gauss_markov_error((*gnss, 0.0), self.clock_s - at_s, own, sigmas, taus)
        return (dx, dy)

    def fix_at(self, xy, iteration: int) -> tuple[float, float]:
        """The GNSS fix the UAV has at true position ``xy`` when it takes iteration
        ``iteration``'s photos: the capture stage's own draw (same seed), so the photos and the
        decisions share one estimate.

        Parameters
        ----------
        xy : tuple of float
            The true position (m).
        iteration : int
            The iteration whose capture comes next (1-based).

        Returns
        -------
        tuple of float
            The fix (m).
        """
        dx, dy, _ = self.pose_error_at(iteration)
        return (float(xy[0]) + dx, float(xy[1]) + dy)

    # -- endings -------------------------------------------------------------------------------
    def settle(self, k: int, status: DestinationStatus, reason: str) -> None:
        """Destination ``k`` is done with: reached, skipped or not attempted, and why.

        Parameters
        ----------
        k : int
            The destination's index.
        status : DestinationStatus
            How it ended.
        reason : str
            Why, for the summary.
        """
        entry = self.summary.destinations[k]
        entry["status"], entry["reason"], entry["iteration"] = status, reason, self.summary.iterations
        if status == DestinationStatus.REACHED:
            self.summary.visit_order.append(self.destinations[k].name)
        if k == self.current and self.is_tour:
            self.current = None

    def pending(self) -> tuple[int, ...]:
        """The destinations not yet reached, skipped or left out, by index; the deferred ones
        only when no other is left.

        Returns
        -------
        tuple of int
            Their indices.
        """
        waiting = tuple(e["index"] for e in self.summary.destinations if e["status"] == DestinationStatus.PENDING)
        fresh = tuple(k for k in waiting if k not in self.deferred)
        return fresh or waiting

    def end(self, outcome: Outcome, reason: str) -> None:
        """The mission ends; on a tour, ``no_path`` and ``unresolved`` end only the current
        destination (skipped), and the tour goes on.

        Parameters
        ----------
        outcome : Outcome
            How it ends.
        reason : str
            Why, for the summary.
        """
        if self.is_tour and outcome in (Outcome.NO_PATH, Outcome.UNRESOLVED) and not self.done:
            if self.homing:  # no way home found by the strategy: the known way
                self.fly_home()
                self.end_tour(f"the strategy found no way home ({reason}): flew the known way")
            elif self.current is not None and self._defers(outcome):
                self.deferred.add(self.current)  # tried again after the others: the map will know more
                self.summary.destinations[self.current]["reason"] = (
                    f"deferred after iteration {self.summary.iterations}: {reason}"
                )
                self.current = None
            elif self.current is not None:
                self.settle(self.current, DestinationStatus.SKIPPED, f"{outcome.value}: {reason}")
            return
        if not self.is_tour and outcome in (Outcome.REACHED, Outcome.NO_PATH, Outcome.UNRESOLVED):
            status = DestinationStatus.REACHED if outcome == Outcome.REACHED else DestinationStatus.SKIPPED
            self.settle(0, status, reason)
        for k in self.pending():
            self.settle(k, DestinationStatus.NOT_ATTEMPTED, f"{outcome.value}: {reason}")
        self.summary.outcome, self.summary.reason = outcome, reason
        self.summary.known = self.known

    def _defers(self, outcome: Outcome) -> bool:
        """Whether ending ``outcome`` now only defers the tour's current destination: its first
        ``unresolved``, before home is the target."""
        return (
            self.is_tour
            and not self.done
            and not self.homing
            and self.current is not None
            and outcome == Outcome.UNRESOLVED
            and self.current not in self.deferred
        )

    @property
    def seen(self) -> KnownMap:
        """The known map, which every step after the first capture reads."""
        if self.known is None:
            raise RuntimeError("the known map was read before the first capture")
        return self.known

    @property
    def done(self) -> bool:
        return self.summary.outcome != Outcome.RUNNING

    # -- the steps -----------------------------------------------------------------------------
    def look(self) -> None:
        """Paper step 2 and the map: photograph on the spot, extract, merge. (On a tour, not
        again where the UAV already looked: after a destination skipped it has not moved.)"""
        if self.is_tour and self._looked_at == point_xy(self.summary.position):
            return
        self.summary.iterations += 1
        self._looked_at = point_xy(self.summary.position)
        sc, k = self.scenario, self.summary.iterations
        seen_within = sc.horizon + 50  # m: the camera's range (perception.synthetic's default margin)
        error, taken_at = self.pose_error_at(k), self.clock_s
        photos = self.run(
            StageName.CAPTURE,
            CaptureInput(
                sc.world.around(self.summary.position, seen_within),  # the buildings in the camera's range
                self.summary.position,
                sc.altitude,
                self.camera,
                sc.camera.photos,
                sc.noise.pixel_sigma,
                capture_seed(sc, k),
                seen_within,
                sc.noise.gnss_sigma_m,
                sc.noise.heading_sigma_deg,
                error if sc.noise.model == "gauss-markov" else None,  # independent: drawn by the stage
            ),
        )
        self._captured, self._gnss = (error, taken_at), ((error[0], error[1]), taken_at)
        self.fix = point_xy(photos.photos[0].position)
        extraction = self.run(StageName.EXTRACT, ExtractInput(photos, self.camera, sc.horizon, self.settings))
        self.view = extraction
        self.views.append(PlaceView(self.fix, extraction.evidence))
        self.known = self.run(StageName.BUILD_MAP, MapInput(self.known, extraction, self.map_source))

    def margin_m(self) -> float:
        """Kept beyond rho at a temporary target: the worst tracking error so far, at least
        ``TRACKING_MARGIN_M``, plus 3 sigma of GNSS.

        Returns
        -------
        float
            The margin (m).
        """
        return max(TRACKING_MARGIN_M, self.summary.max_tracking_error_m) + 3 * self.scenario.noise.gnss_sigma_m

    def order(self) -> bool:
        """A tour's next destination: the ``order_tour`` stage before every leg; the ones the
        energy cannot take are not attempted; with none left, home (False).

        Returns
        -------
        bool
            True when there is a destination to go to; False when the UAV goes home.
        """
        sc = self.scenario
        choice = self.run(
            StageName.ORDER_TOUR,
            TourInput(
                self.known,
                self.fix,
                point_xy(sc.start),
                self.destinations,
                self.pending(),
                self.current,
                sc.rho,
                self.summary.energy_left_j,
                sc.energy_per_m,
            ),
        )
        for k in choice.not_attempted:
            self.settle(
                k,
                DestinationStatus.NOT_ATTEMPTED,
                f"energy: the estimated rest of the tour and the way home do not fit ({choice.reason})",
            )
        if not choice.order:
            self.homing, self.target = True, point_xy(sc.start)
            self.state = NavigationState(self.summary.strategy)
            if math.dist(self.fix, sc.start) <= arrival_tolerance(sc):
                self.end_tour("home")
                return False
            return True
        if choice.order[0] != self.current:
            self.current = choice.order[0]
            self.target = self.destinations[self.current].point
            self.state = NavigationState(self.summary.strategy)  # a new destination: the strategy starts afresh
        return True

    def end_tour(self, how: str) -> None:
        """The tour is over and the UAV home: ``reached`` (all), ``energy`` (some not
        attempted) or ``partial`` (some skipped).

        Parameters
        ----------
        how : {"reached", "energy", "partial"}
            How the tour ended.
        """
        statuses = [e["status"] for e in self.summary.destinations]
        reached = statuses.count(DestinationStatus.REACHED)
        if DestinationStatus.NOT_ATTEMPTED in statuses:
            outcome = Outcome.ENERGY
        else:
            outcome = Outcome.REACHED if reached == len(statuses) else Outcome.PARTIAL
        self.end(outcome, f"tour done: {reached} of {len(statuses)} destinations reached; {how}")

    def fly_home(self) -> None:
        """Home by the shorter of the planned way and the route flown back."""
        if len(self.route) <= 1 or math.dist(self.fix, self.scenario.start) < REACHED_M:
            return
        _, planned = self.way_home_from_here()
        if planned is None:
            path, pieces = list(reversed(self.route)), ()
            path[0] = tuple(self.fix)
        else:  # an exact way home is flown on its arcs
            path, pieces = planned
        self.fly(path, self.scenario.seed + HOME_SEED, pieces)

    def choose(self) -> Target | None:
        """Paper step 3, by the strategy; None when the mission must stop (and why).

        Returns
        -------
        Target or None
            The temporary target, or None (the summary says why).
        """
        choice = self.run(
            StageName.CHOOSE_TARGET,
            TargetInput(
                self.seen,
                self.fix,
                self.target,
                self.scenario.rho,
                self.margin_m(),
                self.scenario.horizon,
                self.state,
                arrival_tolerance(self.scenario),
                self.view,
                *pose_margins(self.settings),
                views_at_places(self.views, self.state, self.scenario.rho),
            ),
        )
        self.state = choice.state
        self.last_decision = choice.reason
        if choice.verdict == Verdict.NO_PATH:
            self.end(Outcome.NO_PATH, choice.reason)
            return None
        if choice.verdict == Verdict.UNRESOLVED:
            if not self._defers(Outcome.UNRESOLVED):
                self.summary.uncertain_places.extend(p.to_dict() for p in choice.places)  # not when only deferred
            self.end(Outcome.UNRESOLVED, choice.reason)
            return None
        self.summary.temporary_targets.append(list(choice.target.point))
        self.summary.target_kinds.append(choice.target.kind.value)
        return choice.target

    def energy_input(self, leg_m: float, home_m: float) -> EnergyInput:
        """The energy check of a leg and the way home from its end, with what the flights may
        add to their planned lengths: ``FLIGHT_OVERHEAD`` of them, and at each flight's two ends
        the margin the UAV may stop off a plan by (``margin_m``).

        Parameters
        ----------
        leg_m, home_m : float
            The leg's length and the way home from its end (m).

        Returns
        -------
        EnergyInput
            The stage's input.
        """
        sc = self.scenario
        return EnergyInput(
            self.summary.energy_left_j, leg_m, home_m, sc.energy_per_m, FLIGHT_OVERHEAD, 2 * self.margin_m()
        )

    def energy_allows(self, leg_m: float, home_m: float) -> bool:
        """Paper step 4: go iff the leg and the way home from its end fit in what is left.

        Parameters
        ----------
        leg_m : float
            The leg's length (m).
        home_m : float
            The way home from its end (m).

        Returns
        -------
        bool
            Whether to go (else the UAV goes home).
        """
        verdict = self.run(StageName.CHECK_ENERGY, self.energy_input(leg_m, home_m))
        if not verdict.go:
            self.go_home(verdict.reason)
        return verdict.go

    def planning_map(self) -> ObstacleMap:
        """The certified map to plan in, built once per known map and position (the leg, the
        escape check and the way home of one iteration share it).

        Returns
        -------
        ObstacleMap
            The known map as obstacles inside its known area.
        """
        known, fix = self.seen, self.fix
        if self._map is None or self._map[0] is not known or self._map[1] != fix:
            self._map = (known, fix, planning_map(known, fix))
        return self._map[2]

    def problem(self, start, goal) -> PlanningProblem:
        """The planning problem from ``start`` to ``goal`` in the certified map.

        Parameters
        ----------
        start, goal : tuple of float
            A and B (m).

        Returns
        -------
        PlanningProblem
            The map, ends, rho and speed.
        """
        return PlanningProblem(self.planning_map(), tuple(start), tuple(goal), self.scenario.rho, self.scenario.speed)

    def start_point(self) -> tuple[tuple[float, float], list]:
        """Where to plan from, and the straight way out first when the UAV stands inside rho.

        Returns
        -------
        start : tuple of float
            The point to plan from (m).
        lead : list
            The way out to it, [] when the UAV may plan from where it is.
        """
        here = self.fix
        problem = self.problem(here, here)
        from uavplan.planning.interest_points.planner import check_endpoints

        try:
            check_endpoints(problem)
            return here, []
        except StartTooCloseError:
            out = self.run(StageName.ESCAPE, EscapeInput(self.seen, here, self.scenario.rho))
            self.summary.escapes += 1
            return out.point, [here]
        except PlanningError:
            return here, []

    def plan(self, goal: Target):
        """Paper step 5 (the leg, planned in the certified map).

        Parameters
        ----------
        goal : Target
            The temporary target.

        Returns
        -------
        tuple or None
            (path, length in m, goal, pieces, escaped): ``pieces`` are the exact method's
            segments and arcs when it planned the leg (V then flies the arcs), else ();
            ``escaped`` whether the path begins with the way out of rho from where the UAV
            stands; None when no path exists (the summary then says why).
        """
        start, lead = self.start_point()
        problem = self.problem(start, goal.point)
        try:
            result = self.run(self.plan_stage, problem)
        except NoPathError:
            if self.plan_stage == StageName.PLAN_EXACT:  # the exact method is complete: no way there
                self.end(Outcome.UNRESOLVED, "cannot plan to the temporary target, not even exactly")
                return None
            # a passage barely wider than 2 rho holds no interest point: the exact method passes it
            try:
                result = self.run(StageName.PLAN_EXACT, problem)
            except PlanningError as e:
                self.end(Outcome.UNRESOLVED, f"cannot plan to the temporary target, not even exactly: {e}")
                return None
        except PlanningError as e:
            self.end(Outcome.UNRESOLVED, f"cannot plan to the temporary target: {e}")
            return None
        path = [*lead, *result.path]
        lead_m, lead_pieces = _straight([*lead, start])
        pieces = (*lead_pieces, *result.pieces) if result.pieces else ()
        return path, result.polyline_length_m + lead_m, goal, pieces, bool(lead)

    def way_home_from_here(self) -> tuple[float, tuple[list, tuple] | None]:
        """``way_home_m`` from where the UAV stands: a flight ends off its plan, often a little
        inside rho, so the way starts with the escape a leg would start with (``start_point``).

        Returns
        -------
        tuple
            As ``way_home_m``.
        """
        frm, lead = self.start_point()
        return self.way_home_m(frm, 0.0, lead)

    def way_home_m(self, frm, leg_m: float, lead=()) -> tuple[float, tuple[list, tuple] | None]:
        """The way home from ``frm`` (the leg's end): planned in the certified map
        (``plan_home``), or the leg back and the route flown, whichever is shorter.

        Parameters
        ----------
        frm : tuple of float
            Where the leg ends (m).
        leg_m : float
            The leg's length (m).
        lead : sequence of (x, y)
            The way out of rho to ``frm`` flown first (``start_point``), () for none.

        Returns
        -------
        tuple
            (length in m, the way home planned as (path, pieces), or None when the route flown
            is shorter).
        """
        back = leg_m + self.route_m
        if math.dist(lead[0] if lead else frm, self.scenario.start) < REACHED_M:  # where the way starts
            return 0.0, None
        try:
            length, path, pieces = self.plan_home(frm, lead)
        except PlanningError:
            return back, None
        return (length, (path, pieces)) if length < back else (back, None)

    def plan_home(self, frm, lead=()) -> tuple[float, list, tuple]:
        """The way home from ``frm`` planned in the certified map: (length m, path, pieces).

        A start beside a wall (within rho of what is not certified free: the first leg began
        with an escape) is no goal a plan may have, and the route flown back from anywhere
        can be kilometres. So the plan then goes to the first vertex of the route flown that
        keeps rho, and on along the route back from it, the way the UAV came out.

        Parameters
        ----------
        frm : tuple of float
            Where the way home is planned from (m).
        lead : sequence of (x, y)
            The way out of rho to ``frm`` flown first (``way_home_from_here``), () for none.

        Returns
        -------
        tuple
            Its length (m), its vertices, and its pieces (the exact method's segments and arcs,
            () for a polyline).

        Raises
        ------
        PlanningError
            No way planned to home nor to any vertex of the route (``NoPathError`` and the like from the plan).
        """
        anchors = [(0, tuple(self.scenario.start))]
        anchors += [(k, self.route[k]) for k in range(1, len(self.route))]
        for k, anchor in anchors:
            try:
                home = self.run(self.plan_stage, self.problem(frm, anchor))
            except GoalTooCloseError:
                continue
            tail = list(reversed(self.route[:k]))  # from the anchor's predecessor back to the start
            lead_m, lead_pieces = _straight([*lead, frm])
            tail_m, tail_pieces = _straight([anchor, *tail])
            pieces = (*lead_pieces, *home.pieces, *tail_pieces) if home.pieces else ()
            return home.polyline_length_m + lead_m + tail_m, [*lead, *home.path, *tail], pieces
        raise PlanningError("home lies within rho of what is not certified free, and so does every vertex of the route")

    def fly(self, path, seed: int, pieces: tuple = ()) -> None:
        """Paper step 6: fly the path; the real end position is the next pose.

        Parameters
        ----------
        path : sequence of (x, y)
            The path to fly (m).
        seed : int
            The disturbances' seed.
        pieces : tuple
            The path as segments and arcs (the exact method's): V follows the arcs; (): the
            polyline.
        """
        sc = self.scenario
        carried = self.gnss_error_now(seed)  # gauss-markov: the captures' own error, carried on
        noise = Disturbances(wind=sc.wind, gnss_sigma=sc.noise.gnss_sigma_m, seed=seed)
        if carried is not None:
            noise = dataclasses.replace(noise, gnss_time=sc.noise.gnss_tau_s, gnss_start=carried)
        turn = TURN_ERROR_RHO * sc.rho if self.turn_profile else None
        flight = FlightInput(
            tuple(map(tuple, path)),
            sc.speed,
            disturbances=noise,
            start=point_xy(self.summary.position),
            pieces=tuple(pieces),
        )
        # the truth that can be nearest to this leg (the whole town's clearance, at a town's size
        # not recorded with every leg): the flight strays a few metres from the path, the
        # margin is the horizon
        truth = sc.world.obstacles_near(sc.altitude, [self.summary.position, *flight.path], sc.horizon)
        report = self.run(StageName.FLY, FlyInput(flight, truth, turn))
        s = self.summary
        s.distance_m += report.length_m
        s.energy_used_j += sc.energy_per_m * report.length_m
        s.energy_left_j = sc.battery_j - s.energy_used_j
        s.min_clearance_m = min(s.min_clearance_m, report.min_clearance_m)
        s.max_tracking_error_m = max(s.max_tracking_error_m, report.max_error_m)
        s.flown_tracks.append([list(p) for p in report.track])
        s.position = report.end
        if carried is not None:
            self._gnss = (report.gnss_error_end, self.clock_s)
        self.fix = self.fix_at(report.end, s.iterations + 1)

    def go_home(self, reason: str) -> None:
        """Energy: home by the shorter of the planned way and the route flown, then stop.

        Parameters
        ----------
        reason : str
            Why, for the summary.
        """
        if self.homing:
            self.fly_home()
            self.end_tour(f"flew the known way home ({reason})")
            return
        self.end(Outcome.ENERGY, reason)
        self.fly_home()

    def limit_reason(self, max_iterations: int) -> str:
        """Why an ``iteration_limit`` ends the mission, with what a user needs to judge it: the
        distance flown (m), where the UAV is and how far the target lies in a straight line (m),
        and the last decision's reason (whether it was still finding ways on). A dense real town
        can need more iterations than the default: ``--max-iterations`` goes on.

        Parameters
        ----------
        max_iterations : int
            The limit reached.

        Returns
        -------
        str
            The reason, for the summary.
        """
        x, y = self.summary.position
        away = math.dist(self.summary.position, self.target)
        why = (
            f"{max_iterations} iterations without reaching the target: {self.summary.distance_m:.0f} m flown, "
            f"the UAV at ({x:.0f}, {y:.0f}) m, {away:.0f} m from the target in a straight line"
        )
        if self.last_decision:
            why += f"; the last decision: {self.last_decision}"
        return why + "; more iterations (--max-iterations) may go on"

    def refuse_beyond_reach(self) -> None:
        """Before any capture: a single destination farther in a straight line than the whole
        battery flies (a lower bound on every way there) ends the mission at once with
        ``energy``, recorded as the energy check it is (a tour's order does the same for each
        of its destinations)."""
        straight = math.dist(self.scenario.start, self.target)
        if self.is_tour or check_energy(self.summary.energy_left_j, straight, 0.0, self.scenario.energy_per_m).go:
            return
        verdict = self.run(
            StageName.CHECK_ENERGY, EnergyInput(self.summary.energy_left_j, straight, 0.0, self.scenario.energy_per_m)
        )
        self.end(Outcome.ENERGY, f"the target is beyond the battery's reach even in a straight line: {verdict.reason}")

    def iterate(self) -> None:
        """One capture, (on a tour, the order,) one decision, one leg."""
        self.look()
        if self.is_tour and not self.homing and not self.order():
            return
        goal = self.choose()
        if goal is None:
            return
        straight_home = math.dist(goal.point, self.scenario.start)
        if not self.energy_allows(math.dist(self.fix, goal.point), straight_home):
            return
        planned = self.plan(goal)
        if planned is None:
            return
        path, length, goal, pieces, escaped = planned
        home_m = length + self.route_m  # the leg back and the route flown: a way home always known
        if not check_energy_stage(self.energy_input(length, home_m)).go:
            home_m, _ = self.way_home_m(goal.point, length)  # only then is a shorter way worth planning
        if not self.energy_allows(length, home_m):
            return
        if escaped:
            self.summary.escaped_legs.append(len(self.summary.planned_paths))
        self.summary.planned_paths.append([list(p) for p in path])
        self.fly(path, self.scenario.seed + self.summary.iterations, pieces)
        self.route.extend(tuple(p) for p in path[1:])
        self.route_m += length
        near = goal.kind in (TargetKind.TARGET, TargetKind.NEAREST)  # the nearest certifiable point may be close enough
        if near and math.dist(self.fix, self.target) <= arrival_tolerance(self.scenario):
            if self.homing:
                self.end_tour(f"home after {self.summary.iterations} iterations")
            elif self.is_tour and self.current is not None:
                self.settle(self.current, DestinationStatus.REACHED, f"after {self.summary.iterations} iterations")
            else:
                self.end(Outcome.REACHED, f"at the target after {self.summary.iterations} iterations")


def run_mission(
    scenario: Scenario,
    run,
    *,
    strategy: Strategy = Strategy.FREE_SPACE,
    max_iterations: int = 100,
    turn_profile: bool = False,
    map_source: MapSource = MapSource.FREE_REGION,
    method: Method = MISSION_METHOD,
) -> MissionSummary:
    """Fly the scenario's mission; ``run(stage_name, input)`` executes (and records) a stage.

    Parameters
    ----------
    scenario : Scenario
        The town, the start, one target or a tour's targets, the UAV's budget.
    run : callable
        ``run(StageName, input) -> output``: runs the stage (``mission.stages.STAGES``); the
        orchestrator records it (``pipeline.mission_run``). The loop itself does no I/O.
    strategy : Strategy
        How the temporary target is chosen (``mission.navigation``).
    max_iterations : int
        Captures at most; then ``iteration_limit``.
    turn_profile : bool
        Fly the turn speed profile (``mission.turn_speed``) instead of the paper's constant
        speed.
    map_source : MapSource
        What each view adds to the known map: the certified free region, or the horizon disk
        less the paper's rectangles.
    method : Method
        How legs are planned: the exact method (``MISSION_METHOD``, the default), or the
        paper's interest points (the exact method where they find no path).

    Returns
    -------
    MissionSummary
        The outcome and why, distances (m), energy (J), clearances (m), the temporary targets,
        planned paths and flown tracks, and per destination what became of it.
    """
    mission = Mission(scenario, run, Strategy(strategy), turn_profile, MapSource(map_source), Method(method))
    mission.refuse_beyond_reach()
    while not mission.done:
        if mission.summary.iterations >= max_iterations:
            mission.end(Outcome.ITERATION_LIMIT, mission.limit_reason(max_iterations))
            break
        mission.iterate()
    mission.summary.known = mission.known
    return mission.summary
