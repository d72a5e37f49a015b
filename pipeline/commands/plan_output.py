"""What ``uavplan plan`` prints and writes for a path: the JSON and text in ground metres, the
autopilot exports, the hint for a start too close to a GeoJSON map's box (shared by one goal,
``--method exact`` and tours)."""

from __future__ import annotations

import argparse
import json

from uavplan.mapping.errors import InputError
from uavplan.planning.errors import PlanningError, StartTooCloseError


def write_exports(args: argparse.Namespace, rho: float, speed: float, path, frame, places=()) -> list[str]:
    """The ``--export-*`` files of a path (a tour's whole path, its destinations as ``places``),
    written atomically by ``args.outputs`` (checked before the planning).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    rho : float
        The safety distance rho (m).
    speed : float
        Cruise speed (m/s).
    path : sequence of (x, y)
        The path (m).
    frame : LocalFrame or None
        The geographic frame (None: a world file in metres).
    places : sequence
        Destinations to mark, ((properties, (x, y)), ...).

    Returns
    -------
    list of str
        The files written.
    """
    from uavplan.pipeline.exports import autopilot_export as ax

    wanted = [f for f in (args.export_plan, args.export_waypoints, args.export_geojson) if f]
    if not wanted:
        return []
    if frame is None:
        raise InputError(
            "exports need geographic coordinates: use --geojson, or give the world file's origin with --origin LON,LAT",
            "command line",
            "--export-*",
        )
    path_lonlat = [frame.lonlat(p) for p in path]
    if args.export_plan:
        args.outputs.write_json("--export-plan", ax.qgc_plan(path_lonlat, args.altitude, speed))
    if args.export_waypoints:
        args.outputs.write_text("--export-waypoints", ax.qgc_wpl(path_lonlat, args.altitude))
    if args.export_geojson:
        args.outputs.write_json("--export-geojson", ax.path_geojson(path, rho, frame, places))
    return wanted


def with_boundary_hint(args: argparse.Namespace, planning, frame: dict | None = None):
    """``planning()``, with a start too close to a GeoJSON map's bounding box told how to fix it,
    and a planning error on a GeoJSON map told which rho it means.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    planning : callable
        The planning call.
    frame : dict, optional
        The map's ``frame`` extra (rho asked and planned), on a GeoJSON map.

    Returns
    -------
    object
        What ``planning()`` returns.

    Raises
    ------
    PlanningError
        No plan (the start too close to the GeoJSON map's box says which flag to use).
    """
    try:
        return planning()
    except PlanningError as e:
        if args.geojson and isinstance(e, StartTooCloseError) and e.obstacle == "boundary":
            raise PlanningError(f"{e}; the boundary is the footprints' bounding box: widen it with --pad M") from None
        raise _with_frame_note(e, frame) from None


def _with_frame_note(error: PlanningError, frame: dict | None) -> PlanningError:
    """The error, told that its rho is the frame's (widened: ``ground_report``) on a GeoJSON map."""
    if frame is None:
        return error
    return PlanningError(
        f"{error} (rho {frame['rho_m']:g} m on the ground is {frame['rho_planned_m']:.4f} m in the local frame "
        f"over this area: its scale error is added, docs/formats.md)"
    )


def print_json(out: dict, path, frame, extra: dict) -> None:
    """``--json``: the result, ``path_lonlat`` when there is a geographic frame, the map's extras.

    Parameters
    ----------
    out : dict
        The result's JSON.
    path : sequence of (x, y)
        The path (m).
    frame : LocalFrame or None
        The geographic frame.
    extra : dict
        The map's extra keys.
    """
    if frame is not None:
        out["path_lonlat"] = [list(frame.lonlat(p)) for p in path]
    out.update(extra)
    print(json.dumps(ground_report(out, extra)))


def ground_report(out: dict, extra: dict) -> dict:
    """A result's JSON in ground metres: with a GeoJSON map the plan keeps the widened rho in the
    frame (``extra["frame"]``), and every ``min_clearance_m`` (the legs' too) is divided by the
    frame's clearance scale, a value true on the ground and in the place's UTM zone; ``rho`` is
    the asked one, ``rho_planned_m`` the frame's.

    Parameters
    ----------
    out : dict
        The result's JSON (changed in place).
    extra : dict
        The map's extra keys (``frame`` when the map is geographic).

    Returns
    -------
    dict
        ``out``.
    """
    frame = extra.get("frame")
    if frame is None:
        return out

    def fix(node):
        if isinstance(node, dict):
            for key, value in node.items():
                if key == "min_clearance_m" and isinstance(value, (int, float)):
                    node[key] = value / frame["clearance_scale"]
                else:
                    fix(value)
        elif isinstance(node, list):
            for item in node:
                fix(item)

    fix(out)
    out["rho"] = frame["rho_m"]
    return out


def ground_clearance(clearance_m: float, extra: dict) -> float:
    """A clearance in the frame (m) as the ground value a person reads (see ``ground_report``).

    Parameters
    ----------
    clearance_m : float
        The planner's clearance in the frame (m).
    extra : dict
        The map's extra keys.

    Returns
    -------
    float
        The clearance true on the ground and in UTM (m).
    """
    frame = extra.get("frame")
    return clearance_m / frame["clearance_scale"] if frame else clearance_m


def clearance_text(clearance_m: float, rho: float, extra: dict, digits: int = 3) -> str:
    """``"X m (rho = R m)"`` in ground metres: the clearance through ``ground_clearance``, and on a
    GeoJSON map the rho asked (the frame's widened one otherwise shows).

    Parameters
    ----------
    clearance_m : float
        The planner's clearance in the frame (m).
    rho : float
        The planning problem's rho (m).
    extra : dict
        The map's extra keys.
    digits : int
        Decimals of the clearance.

    Returns
    -------
    str
        The text.
    """
    ground_rho = extra.get("frame", {}).get("rho_m", rho)
    return f"{ground_clearance(clearance_m, extra):.{digits}f} m (rho = {ground_rho:g} m)"
