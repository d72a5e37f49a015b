"""The world file (README, World file) (one planning problem) and its validation.

``{"rho": 10, "speed": 7, "start": [x, y], "goal": [x, y], "bounds": [xmin, ymin, xmax, ymax],
"rectangles": [{"center": [x, y], "width": w, "length": l, "angle_deg": a}],
"polygons": [[[x, y], ...], ...]}`` with ``speed``, ``bounds``, ``rectangles``, ``polygons``
optional. A tour gives ``"goals": [[x, y] or {"x", "y", "name"}, ...]`` beside (or instead
of) ``"goal"``: the destinations are ``goal`` (if given) and then ``goals``, in that order.
Parsing is pure: the caller reads the file (``pipeline``) and passes its name as
``source`` so every error names the file and the field.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from uavplan.mapping.codec import Codec, json_dataclass, json_field
from uavplan.mapping.errors import InputError
from uavplan.mapping.obstacle_map import ObstacleMap, PolygonObstacle, box_ring
from uavplan.mapping.rectangle import Rectangle, radians_of_degrees
from uavplan.mapping.validate import Fields, check_number, check_point

DEFAULT_SPEED = 7.0  # m/s, the paper's figure 10 speed
WORLD_KEYS = {"rho", "speed", "start", "goal", "goals", "bounds", "rectangles", "polygons", "name", "description"}
RECTANGLE_KEYS = {"center", "width", "length", "angle_deg", "height", "name"}


@json_dataclass(frozen=True)
class PlanningProblem(Codec):
    """One planning problem: obstacles, start A, goal B, safety distance rho (m), speed v (m/s).
    JSON (a stage record, not the world file: see ``parse_world``): the fields, the obstacles
    under ``map``."""

    obstacle_map: ObstacleMap = json_field(key="map")
    start: tuple[float, float]
    goal: tuple[float, float]
    rho: float
    speed: float = DEFAULT_SPEED


@dataclass(frozen=True)
class Destination:
    """One place a tour visits (m), and the name every message and output uses for it."""

    name: str
    point: tuple[float, float]


def check_destinations(start, destinations, source: str | None, field: str = "goals") -> tuple[Destination, ...]:
    """At least one destination, none at the start, none twice (errors name index and name).

    Parameters
    ----------
    start : tuple of float
        A (m).
    destinations : sequence of Destination
        As parsed.
    source : str or None
        The input's file name, for error messages (None: not from a file).
    field : str
        The key they came from, for the message.

    Returns
    -------
    tuple of Destination
        The destinations, checked.

    Raises
    ------
    InputError
        None given, one at the start, or one given twice.
    """
    if not destinations:
        raise InputError('no destination: give "goal" or a non-empty "goals" list', source, field)
    seen: dict[tuple[float, float], int] = {}
    for i, d in enumerate(destinations):
        if d.point == tuple(start):
            raise InputError(f"destination {i} ({d.name!r}) {list(d.point)} is the start itself", source, field)
        if d.point in seen:
            j = seen[d.point]
            raise InputError(
                f"destination {i} ({d.name!r}) {list(d.point)} repeats destination {j} ({destinations[j].name!r})",
                source,
                field,
            )
        seen[d.point] = i
    names = [d.name for d in destinations]
    for i, name in enumerate(names):
        if names.index(name) != i:
            raise InputError(
                f"destination {i} has the same name {name!r} as destination {names.index(name)}", source, field
            )
    return tuple(destinations)


def destination_name(item: dict, default: str, source: str | None, where: str) -> str:
    """A destination's ``name`` (``default`` when absent): a non-empty text, or an InputError.

    Parameters
    ----------
    item : dict
        The destination's JSON object.
    default : str
        The name when none is given.
    source : str or None
        The input's file name, for error messages (None: not from a file).
    where : str
        Where it is in the file, for the message.

    Returns
    -------
    str
        The name.

    Raises
    ------
    InputError
        A name that is not a non-empty text.
    """
    name = item.get("name", default)
    if not isinstance(name, str) or not name:
        raise InputError(f"expected a non-empty text, got {name!r}", source, f"{where}.name")
    return name


def parse_destinations(data, source: str | None = None) -> tuple[Destination, ...]:
    """The destinations of a world file: ``goal`` (named "goal") then each of ``goals``
    (``[x, y]``, named "goal K" by its 0-based position in the tour's list, or
    ``{"x", "y", "name"}``); validated by :func:`check_destinations`.

    Parameters
    ----------
    data : dict
        The world object.
    source : str or None
        The input's file name, for error messages (None: not from a file).

    Returns
    -------
    tuple of Destination
        The destinations, in order.

    Raises
    ------
    InputError
        A bad or missing destination (named).
    """
    f = Fields(data, source)
    out = []
    if "goal" in f.data:
        out.append(Destination("goal", f.point("goal")))
    for i, item in enumerate(f.list("goals")):
        where = f"goals[{i}]"
        if isinstance(item, dict):
            g = Fields(item, source, where)
            g.reject_unknown({"x", "y", "name"})
            point = (g.number("x"), g.number("y"))
            name = destination_name(item, f"goal {len(out)}", source, where)
        else:
            point, name = check_point(item, source, where), f"goal {len(out)}"
        out.append(Destination(name, point))
    return check_destinations(f.point("start"), out, source, "goals" if "goals" in f.data else "goal")


def parse_rectangle(data, source: str | None, path: str) -> Rectangle:
    """A rectangle from its file form, validated (sizes finite and > 0).

    Parameters
    ----------
    data : dict
        The rectangle's JSON object.
    source : str or None
        The input's file name, for error messages (None: not from a file).
    path : str
        Where it is in the file (``rectangles[2]``).

    Returns
    -------
    Rectangle
        The rectangle.

    Raises
    ------
    InputError
        A bad field (named).
    """
    f = Fields(data, source, path)
    f.reject_unknown(RECTANGLE_KEYS)
    return Rectangle(
        center=f.point("center"),
        width=f.number("width", positive=True),
        length=f.number("length", positive=True),
        angle=radians_of_degrees(f.number("angle_deg", 0.0)),
    )


def parse_ring(value, source: str | None, path: str) -> tuple[tuple[float, float], ...]:
    """A simple polygon ring [[x, y], ...] (closing point optional), at least 3 corners.

    Parameters
    ----------
    value : object
        The ring as read.
    source : str or None
        The input's file name, for error messages (None: not from a file).
    path : str
        Where it is in the file.

    Returns
    -------
    tuple of tuple of float
        The corners (m).

    Raises
    ------
    InputError
        Not a list of at least 3 [x, y] pairs, or not a simple ring.
    """
    if not isinstance(value, list):
        raise InputError(f"expected a list of [x, y] points, got {value!r}", source, path)
    pts = [check_point(p, source, f"{path}[{i}]") for i, p in enumerate(value)]
    if len(pts) > 1 and pts[0] == pts[-1]:
        pts = pts[:-1]
    dedup = [p for i, p in enumerate(pts) if i == 0 or p != pts[i - 1]]
    if len(set(dedup)) < 3:
        raise InputError(f"a polygon needs at least 3 distinct corners, got {len(set(dedup))}", source, path)
    poly = shapely.Polygon(dedup)
    if not poly.is_valid:
        raise InputError(f"not a simple polygon: {shapely.is_valid_reason(poly)}", source, path)
    if poly.area <= 0:
        raise InputError("polygon has zero area", source, path)
    return tuple(dedup)


def parse_bounds(value, source: str | None, path: str = "bounds"):
    """``[xmin, ymin, xmax, ymax]`` with xmin < xmax and ymin < ymax.

    Parameters
    ----------
    value : object
        The bounds as read.
    source : str or None
        The input's file name, for error messages (None: not from a file).
    path : str
        Where they are in the file.

    Returns
    -------
    tuple of float
        (xmin, ymin, xmax, ymax), m.

    Raises
    ------
    InputError
        Not four finite numbers in order.
    """
    if not isinstance(value, list) or len(value) != 4:
        raise InputError(f"expected [xmin, ymin, xmax, ymax], got {value!r}", source, path)
    xmin, ymin, xmax, ymax = (check_number(v, source, f"{path}[{i}]") for i, v in enumerate(value))
    if not (xmin < xmax and ymin < ymax):
        raise InputError(f"needs xmin < xmax and ymin < ymax, got {value!r}", source, path)
    return xmin, ymin, xmax, ymax


def parse_world(
    data, source: str | None = None, *, rho: float | None = None, speed: float | None = None
) -> PlanningProblem:
    """Validate a world object and build the :class:`PlanningProblem`.

    Parameters
    ----------
    data : dict
        The decoded JSON object.
    source : str, optional
        The file name, used in every error message.
    rho, speed : float, optional
        Overrides (the command line's ``--rho`` / ``--speed``); validated the same way.

    Returns
    -------
    PlanningProblem
        The obstacles, start, goal, rho and speed.

    Raises
    ------
    InputError
        Naming the file, the field and the bad value.
    """
    f = Fields(data, source)
    f.reject_unknown(WORLD_KEYS)
    overrides = Fields({"rho": rho, "speed": speed}, "command line")
    rho_v = overrides.number("rho", positive=True) if rho is not None else f.number("rho", positive=True)
    speed_v = (
        overrides.number("speed", positive=True)
        if speed is not None
        else f.number("speed", DEFAULT_SPEED, positive=True)
    )
    start = f.point("start")
    tour = parse_destinations(data, source) if "goals" in f.data else ()
    goal = tour[0].point if tour else f.point("goal")
    count = len(f.list("rectangles")) + len(f.list("polygons"))
    if count > MAX_OBSTACLES:
        raise InputError(
            f"at most {MAX_OBSTACLES:,} obstacles (README, Limits), got {count:,}", source, "rectangles + polygons"
        )
    corners = sum(len(p) if isinstance(p, list) else 0 for p in f.list("polygons"))
    if corners > MAX_POLYGON_CORNERS:
        raise InputError(
            f"at most {MAX_POLYGON_CORNERS:,} polygon corners in all (README, Limits), got {corners:,}",
            source,
            "polygons",
        )
    rectangles = tuple(parse_rectangle(r, source, f"rectangles[{i}]") for i, r in enumerate(f.list("rectangles")))
    polygons = tuple(PolygonObstacle(parse_ring(p, source, f"polygons[{i}]")) for i, p in enumerate(f.list("polygons")))
    boundary = None
    if f.has("bounds"):
        xmin, ymin, xmax, ymax = parse_bounds(data["bounds"], source)
        boundary = box_ring(xmin, ymin, xmax, ymax)
        for name, p in (("start", start), ("goal", goal)):
            if not (xmin < p[0] < xmax and ymin < p[1] < ymax):
                raise InputError(f"{list(p)} lies outside bounds {data['bounds']}", source, name)
        for i, d in enumerate(tour):
            if not (xmin < d.point[0] < xmax and ymin < d.point[1] < ymax):
                raise InputError(
                    f"destination {i} ({d.name!r}) {list(d.point)} lies outside bounds {data['bounds']}",
                    source,
                    "goals",
                )
    problem = PlanningProblem(ObstacleMap(rectangles, polygons, boundary), start, goal, rho_v, speed_v)
    check_scale(problem, source)
    return problem


MAX_OBSTACLES = 250_000
"""The most obstacles a world file may hold: planning 10^5 small squares peaks near 2 GB, so this
is about 5 GB (docs/benchmarks.md); beyond it, refused before parsing instead of running out."""
MAX_POLYGON_CORNERS = 2_000_000
"""The most polygon corners in all (a polygon of 10^5 corners plans in under a minute, 0.8 GB)."""
MIN_RHO_M = 1e-3  # a millimetre: below it, the kernels' absolute epsilons (1e-12) matter
COORDINATE_LIMIT_M = 1e7  # |x|, |y| at most 10 000 km: a local frame, not the solar system
SCALE_LIMIT = 1e6  # the problem's extent over rho: beyond it, rounding of the coordinates
#                    (1e-16 of the extent) reaches the rho tolerance (1e-9 of rho, planning/tolerance.py)


def check_scale(problem: PlanningProblem, source: str | None) -> None:
    """Refuse a problem whose numbers float arithmetic cannot plan faithfully.

    Every ``>= rho`` test allows 1e-9 of rho; coordinates carry about 1e-16 of their size in
    rounding. With coordinates beyond ``COORDINATE_LIMIT_M`` or an extent more than
    ``SCALE_LIMIT`` times rho, the planner could report a solvable world enclosed, or worse;
    it says so instead (a world scaled by 1e200, or rho = 1e-300 in an open world).

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    source : str or None
        The input's file name, for error messages (None: not from a file).

    Raises
    ------
    InputError
        Coordinates, rho or the extent outside the supported range (named).
    """
    if not (MIN_RHO_M <= problem.rho <= COORDINATE_LIMIT_M):
        raise InputError(
            f"must be in [{MIN_RHO_M:g}, {COORDINATE_LIMIT_M:.0e}] m, got {problem.rho:.3g} "
            "(the kernels' geometric tolerances are absolute below a millimetre)",
            source,
            "rho",
        )
    segs = problem.obstacle_map.segments()
    pts = np.vstack([segs[:, :2], segs[:, 2:], [problem.start, problem.goal]])
    worst = float(np.abs(pts).max())
    if worst > COORDINATE_LIMIT_M:
        raise InputError(
            f"a coordinate of {worst:.3g} m is beyond the supported {COORDINATE_LIMIT_M:.0e} m "
            "(use a local frame in metres)",
            source,
            "coordinates",
        )
    extent = float((pts.max(axis=0) - pts.min(axis=0)).max())
    if extent > SCALE_LIMIT * problem.rho:
        raise InputError(
            f"the world spans {extent:.3g} m, more than {SCALE_LIMIT:.0e} x rho = {problem.rho:.3g} m: "
            "float arithmetic cannot keep rho's tolerance at that scale",
            source,
            "rho",
        )


def world_to_dict(problem: PlanningProblem) -> dict:
    """The world file form of a problem whose boundary (if any) is an axis-aligned box.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).

    Returns
    -------
    dict
        The world file's JSON object (``bounds`` for the boundary).
    """
    m = problem.obstacle_map
    out: dict = {"rho": problem.rho, "speed": problem.speed, "start": list(problem.start), "goal": list(problem.goal)}
    if m.boundary is not None:
        b = np.asarray(m.boundary)
        out["bounds"] = [float(b[:, 0].min()), float(b[:, 1].min()), float(b[:, 0].max()), float(b[:, 1].max())]
    out["rectangles"] = [r.to_dict() for r in m.rectangles]
    if m.polygons:
        out["polygons"] = [[list(p) for p in poly.exterior] for poly in m.polygons]
    return out
