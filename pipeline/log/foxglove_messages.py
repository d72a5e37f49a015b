"""The viewing topics' messages, built with the official ``foxglove-sdk`` typed messages.

Each function returns ``(schema, payload)``: the official schema as the SDK ships it (name
``foxglove.X``, protobuf encoding, the FileDescriptorSet of Foxglove's published .proto files)
and the message encoded by the SDK. Nothing here is a hand-written copy of a Foxglove schema:
``pipeline.log.mcap_log.MissionLog.write_encoded`` registers the schema and writes the bytes with
our own unchunked, flushed-per-message MCAP writer (a killed mission keeps its log; see the
README for why that writer and not the SDK's).
"""

from __future__ import annotations

from foxglove import messages as fm


def timestamp(ns: int) -> fm.Timestamp:
    """A Foxglove timestamp.

    Parameters
    ----------
    ns : int
        Log time (ns since the Unix epoch, the mission's clock).

    Returns
    -------
    foxglove.messages.Timestamp
        Seconds and nanoseconds.
    """
    return fm.Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def encoded(message) -> tuple[object, bytes]:
    """(the SDK's schema for the message's type, the encoded message).

    Parameters
    ----------
    message : object
        A foxglove-sdk message.

    Returns
    -------
    schema : foxglove.Schema
        The SDK's schema of its type.
    payload : bytes
        The encoded message.
    """
    return type(message).get_schema(), message.encode()


def compressed_image(ns: int, frame_id: str, jpeg: bytes):
    """A foxglove.CompressedImage (JPEG), encoded.

    Parameters
    ----------
    ns : int
        Log time (ns since the Unix epoch, the mission's clock).
    frame_id : str
        The camera's frame.
    jpeg : bytes
        The JPEG data.

    Returns
    -------
    tuple
        (schema, payload), as ``encoded``.
    """
    return encoded(fm.CompressedImage(timestamp=timestamp(ns), frame_id=frame_id, data=jpeg, format="jpeg"))


def location_fix(ns: int, lat: float, lon: float, altitude: float, sigma_m: float):
    """A foxglove.LocationFix of the UAV, encoded.

    Parameters
    ----------
    ns : int
        Log time (ns since the Unix epoch, the mission's clock).
    lat, lon : float
        WGS84 degrees.
    altitude : float
        Metres.
    sigma_m : float
        The fix's standard deviation (m): the covariance's diagonal.

    Returns
    -------
    tuple
        (schema, payload), as ``encoded``.
    """
    var = sigma_m**2
    return encoded(
        fm.LocationFix(
            timestamp=timestamp(ns),
            frame_id="uav",
            latitude=lat,
            longitude=lon,
            altitude=altitude,
            position_covariance=[var, 0, 0, 0, var, 0, 0, 0, var],
            position_covariance_type=fm.LocationFixPositionCovarianceType.DiagonalKnown,
        )
    )


def line(points, rgba, z: float, thickness: float = 1.0) -> fm.LinePrimitive:
    """A line strip through ``points`` (m, in the map frame) at height ``z``.

    Parameters
    ----------
    points : sequence of (x, y)
        The line's points (m).
    rgba : tuple of float
        Colour, red, green, blue, alpha in 0..1.
    z : float
        Height (m).
    thickness : float
        Line width (pixels).

    Returns
    -------
    foxglove.messages.LinePrimitive
        The primitive.
    """
    return fm.LinePrimitive(
        type=fm.LinePrimitiveLineType.LineStrip,
        pose=_pose(),
        thickness=thickness,
        scale_invariant=False,
        points=[fm.Point3(x=float(x), y=float(y), z=float(z)) for x, y in points],
        color=_color(rgba),
    )


def geojson(text: str):
    """A foxglove.GeoJSON message, encoded.

    Parameters
    ----------
    text : str
        The GeoJSON text.

    Returns
    -------
    tuple
        (schema, payload), as ``encoded``.
    """
    return encoded(fm.GeoJson(geojson=text))


def frame_transform(ns: int, x: float, y: float, z: float, child: str = "uav"):
    """map -> ``child`` (the UAV, or V(t) as ``virtual_point``): where it is (m).

    Parameters
    ----------
    ns : int
        Log time (ns since the Unix epoch, the mission's clock).
    x, y, z : float
        The child's position in the map frame (m).
    child : str
        The child frame.

    Returns
    -------
    tuple
        (schema, payload), as ``encoded``.
    """
    return encoded(
        fm.FrameTransform(
            timestamp=timestamp(ns),
            parent_frame_id="map",
            child_frame_id=child,
            translation=fm.Vector3(x=float(x), y=float(y), z=float(z)),
            rotation=fm.Quaternion(x=0, y=0, z=0, w=1),
        )
    )


def _pose(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> fm.Pose:
    return fm.Pose(
        position=fm.Vector3(x=float(x), y=float(y), z=float(z)), orientation=fm.Quaternion(x=0, y=0, z=0, w=1)
    )


def _color(rgba) -> fm.Color:
    return fm.Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def loop(points, rgba, z: float, thickness: float = 0.5) -> fm.LinePrimitive:
    """A closed line through ``points`` (m) at height ``z``.

    Parameters
    ----------
    points : sequence of (x, y)
        The loop's points (m).
    rgba : tuple of float
        Colour, red, green, blue, alpha in 0..1.
    z : float
        Height (m).
    thickness : float
        Line width (pixels).

    Returns
    -------
    foxglove.messages.LinePrimitive
        The primitive.
    """
    return fm.LinePrimitive(
        type=fm.LinePrimitiveLineType.LineLoop,
        pose=_pose(),
        thickness=thickness,
        scale_invariant=False,
        points=[fm.Point3(x=float(x), y=float(y), z=float(z)) for x, y in points],
        color=_color(rgba),
    )


def segments(pairs, rgba, thickness: float = 0.3) -> fm.LinePrimitive:
    """Separate segments ((x, y, z), (x, y, z)) as one line list.

    Parameters
    ----------
    pairs : sequence of ((x, y, z), (x, y, z))
        The segments (m).
    rgba : tuple of float
        Colour, red, green, blue, alpha in 0..1.
    thickness : float
        Line width (pixels).

    Returns
    -------
    foxglove.messages.LinePrimitive
        The primitive.
    """
    pts = [fm.Point3(x=float(p[0]), y=float(p[1]), z=float(p[2])) for a, b in pairs for p in (a, b)]
    return fm.LinePrimitive(
        type=fm.LinePrimitiveLineType.LineList,
        pose=_pose(),
        thickness=thickness,
        scale_invariant=False,
        points=pts,
        color=_color(rgba),
    )


def triangles(vertices, rgba) -> fm.TriangleListPrimitive:
    """A triangle list: ``vertices`` (K, 3), every three one triangle (m).

    Parameters
    ----------
    vertices : array_like, shape (K, 3)
        The vertices (m).
    rgba : tuple of float
        Colour, red, green, blue, alpha in 0..1.

    Returns
    -------
    foxglove.messages.TriangleListPrimitive
        The primitive.
    """
    return fm.TriangleListPrimitive(
        pose=_pose(), points=[fm.Point3(x=float(x), y=float(y), z=float(z)) for x, y, z in vertices], color=_color(rgba)
    )


def sphere(x: float, y: float, z: float, size: float, rgba) -> fm.SpherePrimitive:
    """A sphere primitive at (x, y, z).

    Parameters
    ----------
    x, y, z : float
        Its centre (m).
    size : float
        Its diameter (m).
    rgba : tuple of float
        Colour, red, green, blue, alpha in 0..1.

    Returns
    -------
    foxglove.messages.SpherePrimitive
        The primitive.
    """
    return fm.SpherePrimitive(pose=_pose(x, y, z), size=fm.Vector3(x=size, y=size, z=size), color=_color(rgba))


def scene_entity_update(
    ns: int,
    entity_id: str,
    *,
    lines=(),
    triangle_lists=(),
    spheres=(),
    frame_id: str = "map",
    frame_locked: bool = False,
):
    """One entity with any mix of lines, triangle lists and spheres (in ``frame_id``; a
    frame-locked one moves with its frame's transform).

    Parameters
    ----------
    ns : int
        Log time (ns since the Unix epoch, the mission's clock).
    entity_id : str
        The entity's id (unique per kind and iteration).
    lines : sequence of LinePrimitive
        Lines.
    triangle_lists : sequence of TriangleListPrimitive
        Triangle lists.
    spheres : sequence of SpherePrimitive
        Spheres.
    frame_id : str
        The frame it is drawn in.
    frame_locked : bool
        Whether it moves with its frame.

    Returns
    -------
    tuple
        (schema, payload) of a foxglove.SceneUpdate.
    """
    entity = fm.SceneEntity(
        timestamp=timestamp(ns),
        frame_id=frame_id,
        id=entity_id,
        lifetime=fm.Duration(sec=0, nsec=0),
        frame_locked=frame_locked,
        lines=list(lines),
        triangles=list(triangle_lists),
        spheres=list(spheres),
    )
    return encoded(fm.SceneUpdate(entities=[entity]))
