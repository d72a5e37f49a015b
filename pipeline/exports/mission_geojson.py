"""A flown mission as GeoJSON (RFC 7946, WGS84 lon/lat): what a map shows over the real place.

``uavplan mission --export-geojson`` writes it at the end: the known map's certified free
region, the flown track (one LineString per leg), the temporary targets (their kind), the start
and each destination with its status. The log's ``/map/geojson`` topic draws the same features
so far (``flight_features``), iteration by iteration, for Foxglove's Map panel.
"""

from __future__ import annotations

import numpy as np
import shapely

from uavplan.mapping.geodesy import LocalFrame, rfc7946


def lonlat_geometry(geom, frame: LocalFrame) -> dict:
    """A local-frame geometry (m) as a GeoJSON geometry in lon/lat, rings oriented per RFC 7946.

    Parameters
    ----------
    geom : shapely.Geometry
        The geometry (m, local frame).
    frame : LocalFrame
        The frame it is in.

    Returns
    -------
    dict
        The GeoJSON geometry.
    """

    def to_lonlat(c):
        lon, lat = frame.to_lonlat(c[:, 0], c[:, 1])
        return np.column_stack([lon, lat])

    return shapely.geometry.mapping(rfc7946(shapely.transform(geom, to_lonlat)))


def _feature(geom, frame: LocalFrame, **properties) -> dict:
    return {"type": "Feature", "properties": properties, "geometry": lonlat_geometry(geom, frame)}


def flight_features(frame: LocalFrame, known, tracks, targets, kinds) -> list[dict]:
    """The certified free region, the flown legs and the temporary targets as GeoJSON features.

    Parameters
    ----------
    frame : LocalFrame
        The mission's frame.
    known : KnownMap or None
        The known map (its certified free region), if any yet.
    tracks : sequence of sequence of (x, y)
        The legs flown (m).
    targets : sequence of (x, y)
        The temporary targets (m), in order.
    kinds : sequence of str
        Each temporary target's kind.

    Returns
    -------
    list of dict
        The features, named by their ``name`` property.
    """
    features = []
    if known is not None:
        features.append(_feature(known.free, frame, name="certified free"))
    for k, track in enumerate(tracks):
        if len(track) > 1:
            features.append(_feature(shapely.LineString(track), frame, name="flown", leg=k))
    for k, (point, kind) in enumerate(zip(targets, kinds)):
        features.append(_feature(shapely.Point(point), frame, name="temporary target", kind=kind, index=k))
    return features


def mission_geojson(scenario, summary) -> dict:
    """The mission's map, track and places as a GeoJSON FeatureCollection.

    Parameters
    ----------
    scenario : Scenario
        The mission's scenario (its frame).
    summary : MissionSummary
        How it went (``known`` at the end, tracks, temporary targets, destinations).

    Returns
    -------
    dict
        The FeatureCollection: features named by their ``name`` property.
    """
    frame = scenario.frame
    kinds = list(summary.target_kinds) or ["temporary"] * len(summary.temporary_targets)
    features = flight_features(frame, summary.known, summary.flown_tracks, summary.temporary_targets, kinds)
    features.append(_feature(shapely.Point(scenario.start), frame, name="start"))
    for e in summary.destinations:
        features.append(_feature(shapely.Point(e["point"]), frame, name=e["name"], status=str(e["status"])))
    return {"type": "FeatureCollection", "features": features}
