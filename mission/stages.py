"""The mission's stages as pure functions of one serialisable input (docs/ARCHITECTURE.md).

Each stage is ``fn(input) -> output`` where both sides have ``to_dict`` / ``from_dict`` (the
generic codec, ``mapping.codec``), so the orchestrator (``pipeline.mission_run``) can record
them to MCAP and ``uavplan replay`` can run any stage again from its recorded input and
compare. No stage does I/O, reads a clock or global random state: seeds are inputs.
``STAGES`` maps each ``StageName`` to its ``Stage`` record (function, input and output types,
and how it is recorded: whether later inputs refer to its output, whether that output must be
re-run to be resolved, the simulated time it takes); the mission loop, the recorder, replay
and the command line take everything from there, so adding a stage touches this file only.
"""

from __future__ import annotations

import base64
import hashlib
from collections.abc import Callable
from dataclasses import dataclass, replace

import cv2
import numpy as np

from uavplan.mapping.codec import Codec, TextEnum, json_dataclass, json_field
from uavplan.mapping.known_map import KnownMap, merge_view
from uavplan.mapping.obstacle_map import ObstacleMap
from uavplan.mapping.world import World
from uavplan.mapping.world_file import PlanningProblem
from uavplan.mission.energy import EnergyInput, EnergyVerdict, check_energy
from uavplan.mission.flight import FlightInput, FlightReport, fly
from uavplan.mission.navigation import TargetChoice, TargetInput, choose_target, closest_reachable_target
from uavplan.mission.pose import pose_error
from uavplan.mission.targets import Escape, EscapeInput, Target, escape_point
from uavplan.mission.tour import TourChoice, TourInput, order_tour
from uavplan.mission.turn_speed import plan_turn_speeds
from uavplan.perception.camera import Camera
from uavplan.perception.extract import Extraction, ExtractionSettings, extract
from uavplan.perception.synthetic import Photo, capture
from uavplan.planning.exact.method import ExactResult, plan_exact
from uavplan.planning.interest_points.planner import plan
from uavplan.planning.result import Method, PlanResult

PHOTO_S = 1.0  # s per photo: the UAV turns on the spot, one photo a second (the log's timeline)


# ---- photos: recorded by digest ---------------------------------------------------------


def photo_digests(photos: tuple[Photo, ...]) -> list[dict]:
    """Per photo its SHA-256 (of the pixels), shape, position and yaw: what the log keeps
    (photos are noisy, so they hardly compress; capture is deterministic, so replay renders
    them again and compares).

    Parameters
    ----------
    photos : tuple of Photo
        The photos.

    Returns
    -------
    list of dict
        One record per photo.
    """
    return [
        {
            "sha256": hashlib.sha256(p.rgb.tobytes()).hexdigest(),
            "shape": list(p.rgb.shape),
            "position": list(p.position),
            "yaw": p.yaw,
        }
        for p in photos
    ]


def photos_from_records(records: list[dict]) -> tuple[Photo, ...]:
    """Photos from a log that carried their pixels (PNG, logs before digests). A digest cannot
    be decoded: replay renders the capture again instead.

    Parameters
    ----------
    records : list of dict
        The recorded photos.

    Returns
    -------
    tuple of Photo
        The photos.

    Raises
    ------
    ValueError
        The records are digests.
    """
    if records and "png_base64" not in records[0]:
        raise ValueError("the log keeps only the photos' digests: run their capture again (uavplan replay does)")
    out: list[Photo] = []
    for data in records:
        png = np.frombuffer(base64.b64decode(data["png_base64"]), np.uint8)
        bgr = cv2.imdecode(png, cv2.IMREAD_COLOR)
        if bgr is None:
            raise ValueError(f"photo {len(out) + 1} of the record is not an image OpenCV can read")
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        out.append(Photo(rgb, tuple(data["position"]), data["yaw"]))
    return tuple(out)


# ---- the stages -------------------------------------------------------------------------


@dataclass(frozen=True)
class CaptureInput(Codec):
    """The true pose (``position``: the simulator renders from it) and the noise of what the
    UAV knows of it: each photo carries the estimated pose (``mission.pose``, seeded by
    ``seed``), which is all the extractor sees. Logs before the estimate: no pose error."""

    world: World
    position: tuple[float, float]
    altitude: float
    camera: Camera
    photos: int
    pixel_sigma: float
    seed: int
    max_range: float
    gnss_sigma_m: float = 0.0
    heading_sigma_deg: float = 0.0
    # the estimate's error (dx m, dy m, dyaw rad) when the mission drew it (a correlated model,
    # mission.pose.gauss_markov_error); None: drawn here from ``seed`` (independent)
    pose_error: tuple[float, float, float] | None = None


@json_dataclass(frozen=True)
class Photos(Codec):
    """The capture's photos, recorded by digest (``photo_digests``)."""

    photos: tuple[Photo, ...] = json_field(encode=photo_digests, decode=photos_from_records)


def capture_stage(inputs: CaptureInput) -> Photos:
    """Paper step 2, first half: rotate in place and photograph. The photos are rendered at
    the true pose and carry the estimated one (GNSS fix, heading estimate: ``mission.pose``).

    Parameters
    ----------
    inputs : dataclass
        The stage's input (its fields are the stage's arguments).

    Returns
    -------
    Photos
        The photos, one per heading, each with the estimated position and yaw.
    """
    taken = capture(
        inputs.world,
        inputs.position,
        inputs.altitude,
        inputs.camera,
        inputs.photos,
        pixel_sigma=inputs.pixel_sigma,
        seed=inputs.seed,
        max_range=inputs.max_range,
    )
    if inputs.pose_error is not None:
        dx, dy, dyaw = inputs.pose_error
    else:
        dx, dy, dyaw = pose_error(inputs.seed, inputs.gnss_sigma_m, inputs.heading_sigma_deg)
    believed = (inputs.position[0] + dx, inputs.position[1] + dy, inputs.altitude)
    return Photos(tuple(replace(p, position=believed, yaw=p.yaw + dyaw) for p in taken))


@dataclass(frozen=True)
class ExtractInput(Codec):
    photos: Photos  # recorded as ``photos_from``: the capture that took them
    camera: Camera
    horizon: float
    settings: ExtractionSettings


def extract_stage(inputs: ExtractInput) -> Extraction:
    """Paper step 2, second half: conservative rectangles within the horizon.

    Parameters
    ----------
    inputs : dataclass
        The stage's input (its fields are the stage's arguments).

    Returns
    -------
    Extraction
        The free region, the rectangles and the walls seen.
    """
    return extract(list(inputs.photos.photos), inputs.camera, inputs.horizon, inputs.settings)


class MapSource(TextEnum):
    """What a view adds to the known map: the certified free region (default), or the
    horizon disk less the conservative rectangles, as the paper plans (``--map rectangles``)."""

    FREE_REGION = "free-region"
    RECTANGLES = "rectangles"


@dataclass(frozen=True)
class MapInput(Codec):
    known: KnownMap | None
    extraction: Extraction
    source: MapSource = MapSource.FREE_REGION  # logs before --map rectangles: the free region


def build_map_stage(inputs: MapInput) -> KnownMap:
    """Merge the new view into what is known (union of certified free space).

    Parameters
    ----------
    inputs : dataclass
        The stage's input (its fields are the stage's arguments).

    Returns
    -------
    KnownMap
        What is known after this view.
    """
    e = inputs.extraction
    free = e.certified_region if inputs.source == MapSource.FREE_REGION else e.free_of_rectangles()
    return merge_view(inputs.known, e.center, e.horizon_m, free, e.evidence)


def choose_target_stage(inputs: TargetInput) -> TargetChoice:
    """Paper step 3: the temporary target by the mission's strategy (or a reasoned stop).

    Parameters
    ----------
    inputs : dataclass
        The stage's input (its fields are the stage's arguments).

    Returns
    -------
    TargetChoice
        The temporary target (or a reasoned stop) and the next state.
    """
    return choose_target(inputs)


def escape_stage(inputs: EscapeInput) -> Escape:
    """The UAV ended a leg a little inside rho: the shortest way out to where it may plan from.

    Parameters
    ----------
    inputs : dataclass
        The stage's input (its fields are the stage's arguments).

    Returns
    -------
    Escape
        The point to fly to first (m) and its distance.
    """
    return escape_point(inputs.known, inputs.position, inputs.rho)


def check_energy_stage(inputs: EnergyInput) -> EnergyVerdict:
    """Paper step 4: enough to reach the temporary target and get back home?

    Parameters
    ----------
    inputs : dataclass
        The stage's input (its fields are the stage's arguments).

    Returns
    -------
    EnergyVerdict
        Go or not, and the energy figures (J).
    """
    return check_energy(
        inputs.available_j, inputs.leg_m, inputs.home_m, inputs.energy_per_m, inputs.overhead, inputs.per_flight_m
    )


@dataclass(frozen=True)
class ReachableInput(Codec):
    problem: PlanningProblem
    target: tuple[float, float]


def reachable_target_stage(inputs: ReachableInput) -> Target:
    """When the graph cannot reach the chosen point: the reachable vertex closest to the target.
    The mission no longer calls it (``plan_exact`` passes where the graph cannot); it stays
    registered so that logs written before replay.

    Parameters
    ----------
    inputs : dataclass
        The stage's input (its fields are the stage's arguments).

    Returns
    -------
    Target
        The vertex.
    """
    return closest_reachable_target(inputs.problem, inputs.target)


def order_tour_stage(inputs: TourInput) -> TourChoice:
    """A tour's order before every leg, from what the UAV knows, within the energy left.

    Parameters
    ----------
    inputs : dataclass
        The stage's input (its fields are the stage's arguments).

    Returns
    -------
    TourChoice
        The next destination and those the energy cannot take.
    """
    return order_tour(inputs)


def plan_exact_stage(inputs: PlanningProblem) -> ExactResult:
    """Where the paper's graph finds no path (a passage barely wider than 2 rho): the exact
    method (``planning.exact.method``), complete, flown as its circumscribed polyline; untimed.

    Parameters
    ----------
    inputs : PlanningProblem
        The leg's planning problem.

    Returns
    -------
    ExactResult
        The path, its arcs and its polyline.
    """
    return plan_exact(inputs, timed=False)


def plan_stage(inputs: PlanningProblem) -> PlanResult:
    """Paper step 5: the interest-point planner, A* (same path as Dijkstra, fewer expansions),
    untimed: the recorder times every stage, no stage reads a clock.

    Parameters
    ----------
    inputs : PlanningProblem
        The leg's planning problem.

    Returns
    -------
    PlanResult
        The path.
    """
    return plan(inputs, "astar", timed=False)


@dataclass(frozen=True)
class FlyInput(Codec):
    flight: FlightInput
    obstacles: ObstacleMap  # the ground truth, to measure the UAV's own clearance
    turn_error_m: float | None = None  # fly the turn speed profile with this error budget (m)


def fly_stage(inputs: FlyInput) -> FlightReport:
    """Paper step 6: fly the path; the UAV's real position at the end is the next pose. With
    ``turn_error_m``, V slows before each vertex to the corner speed that keeps the tracking
    error within it (``mission.turn_speed``: assumption 2 at sharp turns).

    Parameters
    ----------
    inputs : dataclass
        The stage's input (its fields are the stage's arguments).

    Returns
    -------
    FlightReport
        The track, the end position and the tracking error.
    """
    flight = inputs.flight
    if inputs.turn_error_m is not None and len(flight.path) > 2 and not flight.pieces:  # arcs turn smoothly
        profile = plan_turn_speeds(
            flight.path,
            flight.speed,
            inputs.turn_error_m,
            vehicle=flight.vehicle,
            controller=flight.controller,
            dt=flight.dt,
        ).profile
        flight = replace(flight, profile=profile)
    return FlightReport.of(fly(flight), inputs.obstacles)


class StageName(TextEnum):
    """The stages, in the order an iteration calls them (``order_tour`` only on a tour of
    several destinations, ``escape`` and ``plan_exact`` only when needed, ``reachable_target``
    only in logs written before ``plan_exact``; ``plan`` also plans the way home)."""

    CAPTURE = "capture"
    EXTRACT = "extract"
    BUILD_MAP = "build_map"
    ORDER_TOUR = "order_tour"
    CHOOSE_TARGET = "choose_target"
    CHECK_ENERGY = "check_energy"
    ESCAPE = "escape"
    PLAN = "plan"
    PLAN_EXACT = "plan_exact"
    REACHABLE_TARGET = "reachable_target"
    FLY = "fly"


def photo_seconds(_inputs: CaptureInput, out: Photos) -> float:
    """Simulated time of a capture (s): ``PHOTO_S`` per photo, turning on the spot.

    Parameters
    ----------
    _inputs : CaptureInput
        The capture's input (not used).
    out : Photos
        The photos taken.

    Returns
    -------
    float
        The time (s).
    """
    return PHOTO_S * len(out.photos)


def flight_seconds(inputs: FlyInput, out: FlightReport) -> float:
    """Simulated time of a leg (s): until V stops, then hovering at its end.

    Parameters
    ----------
    inputs : FlyInput
        The leg's input (its hover time).
    out : FlightReport
        The flight.

    Returns
    -------
    float
        The time (s).
    """
    return out.flight_time_s + inputs.flight.settle_s


def no_time(_input, _output) -> float:
    """Planning, mapping and choosing take no simulated time.

    Parameters
    ----------
    _input : object
        The stage's input (not used).
    _output : object
        The stage's output (not used).

    Returns
    -------
    float
        0.
    """
    return 0.0


@dataclass(frozen=True)
class Stage:
    """One stage: its pure function, the types of its input and output (both with ``to_dict``
    / ``from_dict``) and how the log keeps it.

    ``starts_iteration``: an iteration begins with this stage. ``shared``: inputs that hold this
    stage's output object refer to its record (``<field>_from``: stage, iteration, call) instead
    of copying it. ``rerun``: the output record is a digest (the photos), so a reference to it
    is resolved by running the stage again on its recorded input and checking the digest.
    ``simulated_s(input, output)``: the mission time the stage takes (s), the log's timeline.
    """

    name: StageName
    run: Callable
    input_type: type[Codec]
    output_type: type[Codec]
    starts_iteration: bool = False
    shared: bool = False
    rerun: bool = False
    simulated_s: Callable = no_time


STAGES = {
    s.name: s
    for s in (
        Stage(
            StageName.CAPTURE,
            capture_stage,
            CaptureInput,
            Photos,
            starts_iteration=True,
            shared=True,
            rerun=True,
            simulated_s=photo_seconds,
        ),
        Stage(StageName.EXTRACT, extract_stage, ExtractInput, Extraction, shared=True),
        Stage(StageName.BUILD_MAP, build_map_stage, MapInput, KnownMap, shared=True),
        Stage(StageName.ORDER_TOUR, order_tour_stage, TourInput, TourChoice),
        Stage(StageName.CHOOSE_TARGET, choose_target_stage, TargetInput, TargetChoice),
        Stage(StageName.CHECK_ENERGY, check_energy_stage, EnergyInput, EnergyVerdict),
        Stage(StageName.ESCAPE, escape_stage, EscapeInput, Escape),
        Stage(StageName.PLAN, plan_stage, PlanningProblem, PlanResult),
        Stage(StageName.PLAN_EXACT, plan_exact_stage, PlanningProblem, ExactResult),
        Stage(StageName.REACHABLE_TARGET, reachable_target_stage, ReachableInput, Target),
        Stage(StageName.FLY, fly_stage, FlyInput, FlightReport, simulated_s=flight_seconds),
    )
}
"""StageName -> Stage: the registry the mission loop, the recorder and replay use."""

PLAN_STAGE = {Method.INTEREST_POINTS: StageName.PLAN, Method.EXACT: StageName.PLAN_EXACT}
"""The stage that plans a leg by each ``planning.methods`` planner."""
PLAN_STAGES = frozenset(PLAN_STAGE.values())
"""The stages whose output is a planned path (``PlanResult`` or ``ExactResult``)."""
