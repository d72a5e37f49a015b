"""The orchestrator: runs the mission loop, recording every stage call and the viewing topics.

``/stage/<name>/input`` and ``/stage/<name>/output`` carry ``{"iteration", "call", "stage",
"data"}`` (or ``"error"`` when the stage raised); ``/mission/scenario`` opens the log and
``/mission/summary`` closes it. Viewing topics (Foxglove schemas): ``/camera/photo``
(foxglove.CompressedImage, JPEG), ``/map/scene`` (foxglove.SceneUpdate: the blocked map, the
planned path and the flown track), ``/uav/fix`` (foxglove.LocationFix, WGS84 via pyproj),
``/map/geojson`` (foxglove.GeoJSON: the known map in lon/lat, rings per RFC 7946).

Every message's log time (and every ``timestamp``) is the *mission's* clock: a fixed epoch
(``MISSION_EPOCH_NS``, take-off) plus the simulated seconds so far (``PHOTO_S`` per photo while
turning on the spot, each leg's flight until V stops plus hovering at its end), so
Foxglove's timeline plays the mission, not the computer's run. Stage records carry the
mission time at which the stage ran; wall-clock durations stay in the summary as data.
"""

from __future__ import annotations

import json
import time
from collections import defaultdict

import cv2
import numpy as np
import shapely

from uavplan.mapping.codec import encode_dataclass
from uavplan.mapping.scenario import Scenario
from uavplan.mission.flight import REPORT_EVERY_S
from uavplan.mission.mission_loop import MISSION_METHOD, MissionSummary, run_mission
from uavplan.mission.navigation import Strategy
from uavplan.mission.stages import PHOTO_S, PLAN_STAGES, STAGES, MapSource, StageName
from uavplan.pipeline.exports.mission_geojson import flight_features
from uavplan.pipeline.log import foxglove_messages as fx
from uavplan.pipeline.log import topics
from uavplan.pipeline.log.mcap_log import MISSION_SCHEMA, STAGE_SCHEMA, MissionLog
from uavplan.pipeline.log.topics import message_name, stage_topic
from uavplan.pipeline.signals import deferring, raise_pending
from uavplan.planning.result import Method

MISSION_EPOCH_NS = 1_767_225_600 * 1_000_000_000  # 2026-01-01T00:00:00Z: take-off, on the log's timeline
TRANSFORM_HZ = 10.0  # map -> uav on /tf, and /uav/state, while flying
FRUSTUM_M = 30.0  # how far the camera frustums reach in the 3D scene
PHOTO_JPEG_QUALITY = 65  # the photos are for viewing only (replay renders them again): keeps the log near 10 MB
_NUMBER = {"type": "number"}
UAV_STATE_SCHEMA = {
    "title": "uavplan.UavState",
    "type": "object",
    "properties": {
        "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
        "x_m": _NUMBER,
        "y_m": _NUMBER,
        "speed_mps": _NUMBER,
        "tracking_error_m": _NUMBER,
        "nearest_building_m": {"type": ["number", "null"]},
        "energy_left_j": _NUMBER,
    },
}


def track_at(track, start_s: float, duration_s: float, hz: float):
    """(time s, (x, y)) at ``hz`` along a flown track (the flight report keeps a point every
    ``REPORT_EVERY_S`` and the last one: positions between are interpolated).

    Parameters
    ----------
    track : sequence of (x, y)
        The flight report's track (m).
    start_s : float
        When the leg started (s, mission time).
    duration_s : float
        How long it took (s).
    hz : float
        Samples per second.

    Returns
    -------
    list of tuple
        (time s, (x, y) m).
    """
    pts = np.asarray(track, dtype=float)
    if len(pts) < 2 or duration_s <= 0:
        return [(start_s, tuple(pts[-1]))] if len(pts) else []
    t_pts = np.minimum(np.arange(len(pts)) * REPORT_EVERY_S, duration_s)
    t_pts[-1] = duration_s  # the report's last point is the flight's end
    t = np.arange(0.0, duration_s + 1e-9, 1.0 / hz)
    xy = np.column_stack([np.interp(t, t_pts, pts[:, 0]), np.interp(t, t_pts, pts[:, 1])])
    return [(start_s + float(a), (float(b[0]), float(b[1]))) for a, b in zip(t, xy)]


class Recorder:
    """The ``run(name, input)`` callback of the mission loop, recording as it goes."""

    def __init__(self, scenario: Scenario, log: MissionLog | None, progress=None):
        self.scenario, self.log, self.progress = scenario, log, progress
        self.iteration = 0
        self.calls: defaultdict[tuple[int, str], int] = defaultdict(int)  # (iteration, stage) -> calls
        self.timings: defaultdict[str, float] = defaultdict(float)
        self.blocked = None
        self.shared: dict[int, tuple] = {}  # id -> (an output later inputs hold, where it is recorded)
        self.mission_s = 0.0  # simulated seconds since take-off: the log's timeline
        self.started_s = 0.0  # when the last stage started (s): its photos are stamped from there
        self.energy_left_j = scenario.battery_j  # for /uav/state
        self.tracks: list = []  # the legs flown so far (m), for /map/geojson
        self.targets: list = []  # (point m, kind) of each temporary target so far, for /map/geojson

    @property
    def now_ns(self) -> int:
        """The mission's clock on the log's timeline (ns)."""
        return self._ns(self.mission_s)

    @staticmethod
    def _ns(at_s: float) -> int:
        """Simulated seconds since take-off -> the log's timeline (ns)."""
        return MISSION_EPOCH_NS + int(round(at_s * 1e9))

    def _write(self, topic, schema, message, at_s: float | None = None):
        """One JSON record on ``topic``, under the message name ``pipeline.log.topics`` gives it."""
        if self.log is not None:
            at = self._ns(self.mission_s if at_s is None else at_s)
            self.log.write(topic, message_name(topic), schema, message, at)

    def __call__(self, stage: StageName, stage_input):
        raise_pending()  # a Ctrl-C dropped where it arrived (pipeline.signals) stops the mission here
        with deferring():  # a signal during the stage is raised when its output is recorded
            return self._stage(stage, stage_input)

    def _stage(self, stage: StageName, stage_input):
        """One stage run and recorded: its input, its output (or its error), its views."""
        spec = STAGES[StageName(stage)]
        name = spec.name.value
        if spec.starts_iteration:
            self.iteration += 1
        call = self.calls[(self.iteration, name)]
        self.calls[(self.iteration, name)] += 1
        head = {"iteration": self.iteration, "call": call, "stage": name}
        if self.log is not None:  # without a log nothing is encoded (a sweep's missions)
            data = self._input_record(stage_input)
            self._write(stage_topic(name, "input"), STAGE_SCHEMA, {**head, "data": data})
        t0 = time.perf_counter()
        try:
            out = spec.run(stage_input)
        except Exception as e:
            self._write(
                stage_topic(name, "output"),
                STAGE_SCHEMA,
                {**head, "error": {"type": type(e).__name__, "message": str(e)}},
            )
            raise
        finally:
            self.timings[name] += time.perf_counter() - t0
        self.started_s = self.mission_s
        self._view(self._DURING, spec.name, stage_input, out)  # what spans the stage's simulated time
        self.mission_s += spec.simulated_s(stage_input, out)
        if self.log is not None:
            self._write(stage_topic(name, "output"), STAGE_SCHEMA, {**head, "data": out.to_dict()})
        if spec.shared:
            self.shared[id(out)] = (out, head)
        self._view(self._AFTER, spec.name, stage_input, out)  # what its output adds to the scene
        return out

    def _input_record(self, stage_input) -> dict:
        """The input as recorded: a field holding an output of a ``shared`` stage (the photos,
        the extraction, the known map) is referred to as ``<field>_from`` ({"iteration",
        "call", "stage"} of that output) instead of being copied (or encoded at all)."""
        refs = {}
        for f in getattr(stage_input, "__dataclass_fields__", {}):
            value = getattr(stage_input, f)
            ref = self.shared.get(id(value))
            if ref is not None and ref[0] is value:
                refs[f] = ref[1]
        data = encode_dataclass(stage_input, skip=frozenset(refs))
        data.update({f"{f}_from": dict(ref) for f, ref in refs.items()})
        return data

    # -- what a person looks at in Foxglove (official foxglove-sdk messages) ----------------
    def _encoded(self, topic: str, built, at_s: float | None = None) -> None:
        if self.log is not None:
            schema, payload = built
            at = self._ns(self.mission_s if at_s is None else at_s)
            self.log.write_encoded(topic, schema, payload, at)

    def _view(self, viewers, name, stage_input, out) -> None:
        """The stage's viewer from ``viewers`` (``_DURING``: what spans the stage's simulated
        time, the photos over the turn, the UAV's frame and state along a leg; ``_AFTER``: what
        its output adds to the 3D scene), when there is a log."""
        viewer = viewers.get(name)
        if self.log is not None and viewer is not None:
            viewer(self, name, stage_input, out)

    def _capture_viewed(self, name, stage_input, out) -> None:
        """The photos over the turn on the spot (and, at the first capture, the town)."""
        if self.iteration == 1:
            self._buildings()
            self._encoded(
                topics.SCENE,
                fx.scene_entity_update(
                    self.now_ns,
                    "world/virtual_point",
                    frame_id="virtual_point",
                    frame_locked=True,
                    spheres=[fx.sphere(0.0, 0.0, 0.0, 2.5, (0.1, 0.8, 0.2, 0.9))],
                ),
            )
        self._fix(stage_input.position)
        for k, p in enumerate(out.photos):
            ok, jpg = cv2.imencode(
                ".jpg", cv2.cvtColor(p.rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, PHOTO_JPEG_QUALITY]
            )
            at = self.started_s + PHOTO_S * k
            self._encoded(topics.PHOTO, fx.compressed_image(self._ns(at), f"camera_{k}", jpg.tobytes()), at)
        self._frustums(stage_input, out)

    def _flight_viewed(self, name, stage_input, out) -> None:
        """The UAV's and the virtual point's frames and the UAV's state at 10 Hz along the leg."""
        duration = out.flight_time_s + stage_input.flight.settle_s
        samples = track_at(out.track, self.started_s, duration, TRANSFORM_HZ)
        virtual = track_at(out.virtual, self.started_s, duration, TRANSFORM_HZ) if out.virtual else samples
        errors = (
            np.interp(
                [at - self.started_s for at, _ in samples],
                np.minimum(np.arange(len(out.errors_m)) * REPORT_EVERY_S, duration),
                out.errors_m,
            )
            if out.errors_m
            else np.full(len(samples), out.max_error_m)
        )
        xy = np.array([p for _, p in samples])
        gaps = self.scenario.world.distances(self.scenario.altitude, xy)  # the truth, for viewing only
        flown = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
        speed = np.concatenate([[0.0], np.hypot(*np.diff(xy, axis=0).T) * TRANSFORM_HZ])
        left = self.energy_left_j
        z = self.scenario.altitude
        for k, ((at, (x, y)), (_, (vx, vy))) in enumerate(zip(samples, virtual)):
            self._encoded(topics.TRANSFORMS, fx.frame_transform(self._ns(at), x, y, z), at)
            self._encoded(topics.TRANSFORMS, fx.frame_transform(self._ns(at), vx, vy, z, child="virtual_point"), at)
            self._write(
                topics.STATE,
                UAV_STATE_SCHEMA,
                {
                    "timestamp": {"sec": self._ns(at) // 10**9, "nsec": self._ns(at) % 10**9},
                    "x_m": round(x, 3),
                    "y_m": round(y, 3),
                    "speed_mps": round(float(speed[k]), 3),
                    "tracking_error_m": round(float(errors[k]), 3),
                    "nearest_building_m": None if not np.isfinite(gaps[k]) else round(float(gaps[k]), 3),
                    "energy_left_j": round(left - self.scenario.energy_per_m * float(flown[k]), 1),
                },
                at,
            )
        self.energy_left_j -= self.scenario.energy_per_m * out.length_m

    def _map_viewed(self, name, stage_input, out) -> None:
        """The blocked part of the known map, and the certified map for the Map panel."""
        self.blocked = out.blocked()
        self._scene("map", lines=self._blocked_lines())
        self._geojson(out)

    def _rectangles_viewed(self, name, stage_input, out) -> None:
        """The paper's rectangles of this capture."""
        self._scene("rectangles", lines=[fx.loop(r.corners(), (0.95, 0.6, 0.1, 0.9), 0.3) for r in out.rectangles])

    def _target_viewed(self, name, stage_input, out) -> None:
        """The temporary target, when there is one."""
        if out.target is None:
            return
        k = self.iteration
        self.targets.append((tuple(out.target.point), out.target.kind.value))
        x, y = out.target.point
        self._scene(
            f"target_{self.calls[(k, 'choose_target')] - 1}",
            spheres=[fx.sphere(x, y, self.scenario.altitude, 3.0, (0.8, 0.1, 0.8, 0.9))],
        )

    def _plan_viewed(self, name, stage_input, out) -> None:
        """The planned path and its rho-contour (either planner's: ``PLAN_STAGES``)."""
        k = self.iteration
        c = self.calls[(k, name)] - 1
        contour = shapely.LineString(out.path).buffer(out.rho, quad_segs=8) if len(out.path) > 1 else None
        lines = [fx.line(out.path, (0.0, 0.0, 0.0, 1.0), self.scenario.altitude, 1.5)]
        if contour is not None:
            lines += [
                fx.loop(np.asarray(p.exterior.coords)[:-1], (1.0, 0.0, 0.0, 0.7), self.scenario.altitude, 0.4)
                for p in getattr(contour, "geoms", [contour])
            ]
        self._scene(f"{name}_{c}", lines=lines)

    def _track_viewed(self, name, stage_input, out) -> None:
        """The flown track, and the fix where the leg ended."""
        k = self.iteration
        self.tracks.append(out.track)
        self._scene(
            f"track_{self.calls[(k, 'fly')] - 1}",
            lines=[fx.line(out.track, (1.0, 0.55, 0.0, 1.0), self.scenario.altitude, 1.0)],
        )
        self._fix(out.end)

    # stage -> viewer: what the 3D scene shows while a stage runs, and once it has run
    _DURING = {StageName.CAPTURE: _capture_viewed, StageName.FLY: _flight_viewed}
    _AFTER = {
        StageName.BUILD_MAP: _map_viewed,
        StageName.EXTRACT: _rectangles_viewed,
        StageName.CHOOSE_TARGET: _target_viewed,
        **dict.fromkeys(PLAN_STAGES, _plan_viewed),
        StageName.FLY: _track_viewed,
    }

    def _buildings(self) -> None:
        """The ground truth once: every building as an extruded prism (tall ones dark)."""
        from uavplan.mapping.world import prism_mesh

        tall: list[np.ndarray] = []
        low: list[np.ndarray] = []
        for b in self.scenario.world.buildings:
            mesh = prism_mesh(b.to_shapely(), b.height)
            (tall if b.height >= self.scenario.altitude else low).append(mesh.vertices[mesh.faces].reshape(-1, 3))
        lists = [
            fx.triangles(np.vstack(v), rgba)
            for v, rgba in ((tall, (0.24, 0.35, 0.5, 0.9)), (low, (0.75, 0.8, 0.86, 0.9)))
            if v
        ]
        self._encoded(topics.SCENE, fx.scene_entity_update(self.now_ns, "world/buildings", triangle_lists=lists))

    def _frustums(self, stage_input, out) -> None:
        """One camera frustum per photo (its four corner rays, FRUSTUM_M long)."""
        cam = stage_input.camera
        pairs = []
        for p in out.photos:
            apex = np.asarray(p.position, dtype=float)
            corners = cam.rays(
                p.yaw, np.array([0.0, cam.width, cam.width, 0.0]), np.array([0.0, 0.0, cam.height, cam.height])
            )
            ends = apex + FRUSTUM_M * corners
            pairs += [(apex, e) for e in ends] + [(ends[i], ends[(i + 1) % 4]) for i in range(4)]
        self._scene("frustums", lines=[fx.segments(pairs, (0.2, 0.6, 1.0, 0.8))])

    def _fix(self, xy):
        lon, lat = self.scenario.frame.lonlat(xy)
        self._encoded(
            topics.FIX, fx.location_fix(self.now_ns, lat, lon, self.scenario.altitude, self.scenario.noise.gnss_sigma_m)
        )

    def _blocked_lines(self) -> list:
        lines = []
        pieces: list = list(getattr(self.blocked, "geoms", [self.blocked])) if self.blocked is not None else []
        for poly in pieces:
            if isinstance(poly, shapely.Polygon) and not poly.is_empty:
                lines.append(fx.line(np.asarray(poly.exterior.coords), (0.9, 0.1, 0.1, 0.8), 0.0))
        return lines

    def _scene(self, kind: str, **primitives) -> None:
        """One entity per kind and iteration (``iteration_3/map``, ``iteration_3/plan_0``,
        ``iteration_3/track_0``, ...): a later one never replaces an earlier one of another kind."""
        self._encoded(
            topics.SCENE, fx.scene_entity_update(self.now_ns, f"iteration_{self.iteration}/{kind}", **primitives)
        )

    def _geojson(self, known):
        """The certified free region, the legs flown and the temporary targets so far, in lon/lat."""
        points, kinds = [p for p, _ in self.targets], [k for _, k in self.targets]
        features = flight_features(self.scenario.frame, known, self.tracks, points, kinds)
        for f in features:
            f["properties"]["iteration"] = self.iteration
        self._encoded(topics.GEOJSON, fx.geojson(json.dumps({"type": "FeatureCollection", "features": features})))


SIMULATED = "simulated_s"  # run_recorded's timings: how long the mission itself takes (s), not a stage


def stage_seconds(timings: dict) -> dict:
    """The wall time per stage (s) and ``total`` of ``run_recorded``'s timings.

    Parameters
    ----------
    timings : dict
        ``run_recorded``'s timings.

    Returns
    -------
    dict
        Without ``SIMULATED``.
    """
    return {k: v for k, v in timings.items() if k != SIMULATED}


def run_recorded(
    scenario: Scenario,
    raw_scenario: dict,
    log_path=None,
    *,
    strategy: Strategy = Strategy.FREE_SPACE,
    max_iterations: int = 100,
    turn_profile: bool = False,
    map_source: MapSource = MapSource.FREE_REGION,
    method: Method = MISSION_METHOD,
    progress=print,
) -> tuple[MissionSummary, dict]:
    """Fly the mission, recording every stage to the MCAP log ``log_path`` (none if None).

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario.
    raw_scenario : dict
        The scenario as read, written first to the log (``/mission/scenario``).
    log_path : str or Path or MissionLog, optional
        The MCAP file, created exclusively (``pipeline.log.mcap_log.MissionLog``: it must not
        exist), or a log already opened.
    strategy, max_iterations, turn_profile, map_source, method
        As for ``mission.mission_loop.run_mission``.
    progress : callable or None
        Told one line per leg flown (None: silent).

    Returns
    -------
    (MissionSummary, dict)
        The summary, and the wall time per stage (s) with ``total``, and ``SIMULATED``: the
        mission's own duration (s: flying and photographing, the log's timeline). A mission that
        raises leaves its log readable up to the last stage recorded.
    """
    log = log_path if isinstance(log_path, MissionLog) or log_path is None else MissionLog(log_path)
    rec = Recorder(scenario, log)
    if log is not None:
        log.write(topics.SCENARIO, message_name(topics.SCENARIO), MISSION_SCHEMA, raw_scenario, MISSION_EPOCH_NS)
    t0 = time.perf_counter()

    def run(name, stage_input):
        out = rec(name, stage_input)
        if name == StageName.FLY and progress:
            s = rec.iteration
            progress(
                f"iteration {s}: flew {out.length_m:.0f} m to ({out.end[0]:.1f}, {out.end[1]:.1f}), "
                f"tracking error <= {out.max_error_m:.2f} m, clearance to buildings {out.min_clearance_m:.1f} m"
            )
        return out

    summary = run_mission(
        scenario,
        run,
        strategy=strategy,
        max_iterations=max_iterations,
        turn_profile=turn_profile,
        map_source=map_source,
        method=method,
    )  # a crash leaves the log as it is
    wall = time.perf_counter() - t0
    timings = dict(rec.timings)
    timings["total"] = wall
    timings[SIMULATED] = rec.mission_s
    if log is not None:
        log.write(
            topics.SUMMARY,
            message_name(topics.SUMMARY),
            MISSION_SCHEMA,
            {**summary.to_dict(), "mission_s": rec.mission_s, "wall_s": wall, "stage_seconds": stage_seconds(timings)},
            rec.now_ns,
        )
        log.close()
    return summary, timings


def run_unrecorded(scenario: Scenario, **options) -> MissionSummary:
    """Fly the mission with no log (``uavplan.run_mission``, the library's entry point).

    Parameters
    ----------
    scenario : Scenario
        The parsed scenario (``uavplan.load_scenario``).
    **options
        ``strategy``, ``max_iterations``, ``turn_profile``, ``map_source``, ``method``: as for
        ``mission.mission_loop.run_mission``.

    Returns
    -------
    MissionSummary
        The outcome and why, distances (m), energy (J), clearances (m), paths and tracks.
    """
    return run_recorded(scenario, {}, None, progress=None, **options)[0]
