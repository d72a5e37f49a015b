"""The viewing topics' messages, built with the official ``foxglove-sdk`` typed messages.

Each function returns ``(schema, payload)``: the official schema as the SDK ships it (name
``foxglove.X``, protobuf encoding, the FileDescriptorSet of Foxglove's published .proto files)
and the message encoded by the SDK. Nothing here is a hand-written copy of a Foxglove schema:
``pipeline.mcap_log.MissionLog.write_encoded`` registers the schema and writes the bytes with
our own unchunked, flushed-per-message MCAP writer (a killed mission keeps its log; see the
README for why that writer and not the SDK's).
"""

from __future__ import annotations

from foxglove import messages as fm


def timestamp(ns: int) -> fm.Timestamp:
    return fm.Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def encoded(message) -> tuple[object, bytes]:
    """(the SDK's schema for the message's type, the encoded message)."""
    return type(message).get_schema(), message.encode()


def compressed_image(ns: int, frame_id: str, jpeg: bytes):
    return encoded(fm.CompressedImage(timestamp=timestamp(ns), frame_id=frame_id, data=jpeg, format="jpeg"))


def location_fix(ns: int, lat: float, lon: float, altitude: float, sigma_m: float):
    var = sigma_m ** 2
    return encoded(fm.LocationFix(timestamp=timestamp(ns), frame_id="uav", latitude=lat, longitude=lon,
                                  altitude=altitude, position_covariance=[var, 0, 0, 0, var, 0, 0, 0, var],
                                  position_covariance_type=fm.LocationFixPositionCovarianceType.DiagonalKnown))


def line(points, rgba, z: float, thickness: float = 1.0) -> fm.LinePrimitive:
    """A line strip through ``points`` (m, in the map frame) at height ``z``."""
    return fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineStrip,
                            pose=fm.Pose(position=fm.Vector3(x=0, y=0, z=0),
                                         orientation=fm.Quaternion(x=0, y=0, z=0, w=1)),
                            thickness=thickness, scale_invariant=False,
                            points=[fm.Point3(x=float(x), y=float(y), z=float(z)) for x, y in points],
                            color=fm.Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3]))


def scene_update(ns: int, entity_id: str, lines: list):
    """One entity (``iteration_3/plan_0``...) in the map frame, kept until replaced."""
    entity = fm.SceneEntity(timestamp=timestamp(ns), frame_id="map", id=entity_id,
                            lifetime=fm.Duration(sec=0, nsec=0), frame_locked=False, lines=lines)
    return encoded(fm.SceneUpdate(entities=[entity]))


def geojson(text: str):
    return encoded(fm.GeoJson(geojson=text))


def frame_transform(ns: int, x: float, y: float, z: float):
    """map -> uav: where the UAV is (m)."""
    return encoded(fm.FrameTransform(timestamp=timestamp(ns), parent_frame_id="map", child_frame_id="uav",
                                     translation=fm.Vector3(x=float(x), y=float(y), z=float(z)),
                                     rotation=fm.Quaternion(x=0, y=0, z=0, w=1)))
