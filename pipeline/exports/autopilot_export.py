"""Autopilot mission files from a planned path: QGroundControl .plan, QGC WPL 110, GeoJSON.

Both autopilot formats start with a takeoff at the start (MAV_CMD_NAV_TAKEOFF, 22) and then
fly one MAV_CMD_NAV_WAYPOINT (16) per path vertex, at a fixed altitude relative to home
(MAV_FRAME_GLOBAL_RELATIVE_ALT, 3). Coordinates are written with 15 decimals (about 1e-10 m),
so a waypoint that sits exactly rho from a building is still rho away when read back.
"""

from __future__ import annotations

import shapely

from uavplan.mapping.geodesy import LocalFrame
from uavplan.pipeline.exports.mission_geojson import lonlat_geometry

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_TAKEOFF = 22
MAV_FRAME_GLOBAL = 0
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
MAV_TYPE_QUADROTOR = 2
MAV_AUTOPILOT_ARDUPILOTMEGA = 3


def _items(path_lonlat, altitude: float):
    """(command, lon, lat, alt) per mission item: takeoff over the start, then the path."""
    lon0, lat0 = path_lonlat[0]
    yield MAV_CMD_NAV_TAKEOFF, lon0, lat0, altitude
    for lon, lat in path_lonlat[1:]:
        yield MAV_CMD_NAV_WAYPOINT, lon, lat, altitude


def qgc_plan(path_lonlat, altitude: float, speed: float) -> dict:
    """A QGroundControl plan (``fileType`` "Plan", version 1) flying the path at ``altitude`` m.

    Parameters
    ----------
    path_lonlat : sequence of (lon, lat)
        The path (WGS84 degrees).
    altitude : float
        Flight altitude (m above home).
    speed : float
        Cruise speed (m/s).

    Returns
    -------
    dict
        The ``.plan`` JSON object.
    """
    items = []
    for i, (command, lon, lat, alt) in enumerate(_items(path_lonlat, altitude), start=1):
        items.append(
            {
                "type": "SimpleItem",
                "autoContinue": True,
                "command": command,
                "doJumpId": i,
                "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
                "Altitude": alt,
                "AltitudeMode": 1,
                "AMSLAltAboveTerrain": None,
                "params": [0, 0, 0, None, lat, lon, alt],
            }
        )
    lon0, lat0 = path_lonlat[0]
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "uavplan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "mission": {
            "version": 2,
            "firmwareType": MAV_AUTOPILOT_ARDUPILOTMEGA,
            "vehicleType": MAV_TYPE_QUADROTOR,
            "cruiseSpeed": speed,
            "hoverSpeed": speed,
            "plannedHomePosition": [lat0, lon0, 0],
            "items": items,
        },
    }


def qgc_wpl(path_lonlat, altitude: float) -> str:
    """The "QGC WPL 110" text: home (index 0, current), takeoff, then one waypoint per vertex.

    Parameters
    ----------
    path_lonlat : sequence of (lon, lat)
        The path (WGS84 degrees).
    altitude : float
        Flight altitude (m above home).

    Returns
    -------
    str
        The file's text.
    """
    lon0, lat0 = path_lonlat[0]
    rows = [(0, 1, MAV_FRAME_GLOBAL, MAV_CMD_NAV_WAYPOINT, lon0, lat0, 0.0)]
    rows += [
        (i, 0, MAV_FRAME_GLOBAL_RELATIVE_ALT, c, lon, lat, alt)
        for i, (c, lon, lat, alt) in enumerate(_items(path_lonlat, altitude), start=1)
    ]
    lines = ["QGC WPL 110"]
    for index, current, frame, command, lon, lat, alt in rows:
        lines.append(
            "\t".join(
                [
                    str(index),
                    str(current),
                    str(frame),
                    str(command),
                    "0",
                    "0",
                    "0",
                    "0",
                    f"{lat:.15f}",
                    f"{lon:.15f}",
                    f"{alt:.6f}",
                    "1",
                ]
            )
        )
    return "\n".join(lines) + "\n"


def path_geojson(path_xy, rho: float, frame: LocalFrame, places=()) -> dict:
    """The path as a LineString and the rho contour around it as a Polygon, in WGS84; each of
    ``places`` ((properties, (x, y)): a tour's destinations) as a Point.

    Parameters
    ----------
    path_xy : sequence of (x, y)
        The path (m, local frame).
    rho : float
        The safety distance rho (m).
    frame : LocalFrame
        The local frame (origin and projection).
    places : sequence of (dict, (x, y))
        Points to add, with their properties.

    Returns
    -------
    dict
        A GeoJSON FeatureCollection.
    """

    line = shapely.LineString(path_xy)
    return {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {"name": "path"},
                "geometry": lonlat_geometry(line, frame),
            },
            {
                "type": "Feature",
                "properties": {"name": "rho contour", "rho_m": rho},
                "geometry": lonlat_geometry(line.buffer(rho, quad_segs=16), frame),
            },
            *(
                {
                    "type": "Feature",
                    "properties": dict(props),
                    "geometry": {"type": "Point", "coordinates": list(frame.lonlat(xy))},
                }
                for props, xy in places
            ),
        ],
    }
