"""The mission of paper section III, steps 1-7, as a state machine over the stages.

``run_mission(scenario, run)`` drives the stages through ``run(name, input) -> output``,
which the orchestrator (``pipeline.mission_run``) provides to record every call; the loop
itself does no I/O. Each iteration: capture and extract at the current pose, merge into the
known map, choose the temporary target (Bug1), check the energy on the straight distance,
plan, check the energy again on the planned length, fly; the UAV's real position after the
leg is the next pose. It ends when the target is reached, or for a stated reason:

- ``energy``: the leg there and the way home no longer fit; the UAV flies home along the way
  it came (a route known to be safe) before it would start a leg it could not finish;
- ``no_path``: nothing in the known map joins the UAV to its temporary target;
- ``stuck``: the same temporary target again without getting closer;
- ``iteration_limit``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from mapping.known_map import planning_map
from mapping.scenario import Scenario
from mapping.world_file import PlanningProblem
from mission.bug1 import NoReachableRegion
from mission.flight import Disturbances, FlightInput
from mission.stages import CaptureInput, EnergyInput, ExtractInput, FlyInput, MapInput, ReachableInput, TargetInput
from perception.camera import Camera
from perception.extract import ExtractionSettings
from planning.errors import NoPathError, PlanningError

REACHED_M = 1.0  # the UAV is at the target when it stops this close, plus 3 sigma of its GNSS error


def arrival_tolerance(scenario: Scenario) -> float:
    """How close (m) counts as arrived: the UAV steers on its GNSS fix, which wanders by sigma."""
    return REACHED_M + 3 * scenario.noise.gnss_sigma_m


@dataclass
class MissionSummary:
    """What happened (SI units); ``iterations`` counts the captures."""

    outcome: str = "running"
    reason: str = ""
    iterations: int = 0
    distance_m: float = 0.0
    energy_used_j: float = 0.0
    energy_left_j: float = 0.0
    min_clearance_m: float = math.inf
    max_tracking_error_m: float = 0.0
    position: tuple[float, float] = (0.0, 0.0)
    temporary_targets: list = field(default_factory=list)
    planned_paths: list = field(default_factory=list)
    flown_tracks: list = field(default_factory=list)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["position"] = list(self.position)
        if not math.isfinite(d["min_clearance_m"]):
            d["min_clearance_m"] = None
        return d


def run_mission(scenario: Scenario, run, *, max_iterations: int = 30, turn_profile: bool = False) -> MissionSummary:
    """Fly the scenario's mission; ``run(stage_name, input)`` executes (and records) a stage."""
    cam = Camera.of_settings(scenario.camera)
    settings = ExtractionSettings.for_noise(scenario.noise)
    truth = scenario.world.obstacles(scenario.altitude)
    target = scenario.target
    s = MissionSummary(energy_left_j=scenario.battery_j, position=tuple(scenario.start))
    route = [tuple(scenario.start)]  # the way flown, planned vertices: the known-safe way home
    route_m = 0.0
    known = None

    def fly_path(path, iteration_seed):
        noise = Disturbances(wind=scenario.wind, gnss_sigma=scenario.noise.gnss_sigma_m, seed=iteration_seed)
        report = run("fly", FlyInput(FlightInput(tuple(map(tuple, path)), scenario.speed, disturbances=noise), truth))
        s.distance_m += report.length_m
        s.energy_used_j += scenario.energy_per_m * report.length_m
        s.energy_left_j = scenario.battery_j - s.energy_used_j
        s.min_clearance_m = min(s.min_clearance_m, report.min_clearance_m)
        s.max_tracking_error_m = max(s.max_tracking_error_m, report.max_error_m)
        s.flown_tracks.append([list(p) for p in report.track])
        s.position = report.end
        return report

    def go_home(reason: str):
        s.outcome, s.reason = "energy", reason
        if len(route) > 1:
            fly_path(list(reversed(route)), scenario.seed + 10_000)

    last_target, last_distance = None, math.inf
    while True:
        if s.iterations >= max_iterations:
            s.outcome, s.reason = "iteration_limit", f"{max_iterations} iterations without reaching the target"
            return s
        s.iterations += 1
        k = s.iterations
        photos = run("capture", CaptureInput(scenario.world, s.position, scenario.altitude, cam, scenario.camera.photos,
                                             scenario.noise.pixel_sigma, scenario.seed * 1000 + k, scenario.horizon + 50))
        extraction = run("extract", ExtractInput(photos, cam, scenario.horizon, settings))
        known = run("build_map", MapInput(known, extraction))
        try:
            goal = run("choose_target", TargetInput(known, s.position, target, scenario.rho))
        except NoReachableRegion as e:
            s.outcome, s.reason = "no_path", str(e)
            return s
        s.temporary_targets.append(list(goal.point))
        progress = math.dist(s.position, target)
        if last_target is not None and math.dist(goal.point, last_target) < REACHED_M and progress >= last_distance - REACHED_M:
            s.outcome, s.reason = "stuck", f"the same temporary target {goal.point} again, no closer to the target"
            return s
        last_target, last_distance = goal.point, progress
        verdict = run("check_energy", EnergyInput(s.energy_left_j, math.dist(s.position, goal.point), route_m,
                                                  scenario.energy_per_m))
        if not verdict.go:
            go_home(verdict.reason)
            return s
        problem = PlanningProblem(planning_map(known, s.position), tuple(s.position), goal.point, scenario.rho,
                                  scenario.speed)
        try:
            result = run("plan", problem)
        except NoPathError:
            # the Bug1 point lies where the interest-point graph cannot go (a passage barely
            # wider than 2 rho): take the graph's reachable vertex closest to the target instead
            goal = run("reachable_target", ReachableInput(problem, target))
            s.temporary_targets[-1] = list(goal.point)
            if math.dist(goal.point, s.position) < REACHED_M:
                s.outcome, s.reason = "no_path", "no point reachable from here is closer to the target"
                return s
            problem = PlanningProblem(problem.obstacle_map, problem.start, goal.point, scenario.rho, scenario.speed)
            try:
                result = run("plan", problem)
            except PlanningError as e:
                s.outcome, s.reason = "no_path", str(e)
                return s
        except PlanningError as e:
            s.outcome, s.reason = "no_path", str(e)
            return s
        verdict = run("check_energy", EnergyInput(s.energy_left_j, result.length_m, route_m, scenario.energy_per_m))
        if not verdict.go:
            go_home(verdict.reason)
            return s
        s.planned_paths.append([list(p) for p in result.path])
        fly_path(result.path, scenario.seed + k)
        route.extend(tuple(p) for p in result.path[1:])
        route_m += result.length_m
        if goal.kind == "target" and math.dist(s.position, target) <= arrival_tolerance(scenario):
            s.outcome, s.reason = "reached", f"at the target after {k} iterations"
            return s
