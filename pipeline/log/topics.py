"""Every topic of a mission log, in one table: what the recorder writes (``pipeline.mission_run``),
what ``log`` and ``replay`` read, and the list ``docs/formats.md`` gives (a test holds them equal).

A stage's records are two topics per stage name (``STAGE_INPUT.format(stage="plan")``); the
others are written under their names. ``message`` is the schema name in the file: our JSON
records (``uavplan.*``, JSON Schema) or the official Foxglove messages (``foxglove.*``, protobuf,
schemas from the ``foxglove-sdk``).
"""

from __future__ import annotations

from typing import NamedTuple


class Topic(NamedTuple):
    """One topic: its message's schema name and what it carries."""

    message: str
    what: str


SCENARIO = "/mission/scenario"
SUMMARY = "/mission/summary"
STAGE_INPUT = "/stage/{stage}/input"
STAGE_OUTPUT = "/stage/{stage}/output"
PHOTO = "/camera/photo"
SCENE = "/map/scene"
GEOJSON = "/map/geojson"
TRANSFORMS = "/tf"
FIX = "/uav/fix"
STATE = "/uav/state"

TOPICS: dict[str, Topic] = {
    SCENARIO: Topic("uavplan.MissionRecord", "the scenario as given; the log's first message"),
    STAGE_INPUT: Topic("uavplan.StageRecord", "a stage's input: iteration, call, stage, data"),
    STAGE_OUTPUT: Topic("uavplan.StageRecord", "a stage's output (or the error it raised)"),
    PHOTO: Topic("foxglove.CompressedImage", "each photo of a capture, JPEG, over the turn on the spot"),
    SCENE: Topic("foxglove.SceneUpdate", "the 3D scene: the town, and per iteration map, plans, tracks"),
    GEOJSON: Topic("foxglove.GeoJSON", "the certified free region, legs and targets so far, lon/lat"),
    TRANSFORMS: Topic("foxglove.FrameTransform", "map -> uav and map -> virtual_point at 10 Hz in flight"),
    FIX: Topic("foxglove.LocationFix", "the GNSS fix at each capture and at the end of each leg"),
    STATE: Topic("uavplan.UavState", "position, speed, tracking error, clearance, energy at 10 Hz"),
    SUMMARY: Topic("uavplan.MissionRecord", "the outcome and its numbers; the log's last message"),
}


def stage_topic(stage: str, side: str) -> str:
    """``/stage/<stage>/input`` or ``/stage/<stage>/output``.

    Parameters
    ----------
    stage : str
        The stage's name (``mission.stages.StageName``).
    side : {"input", "output"}
        Which record.

    Returns
    -------
    str
        The topic.
    """
    return (STAGE_INPUT if side == "input" else STAGE_OUTPUT).format(stage=stage)


def message_name(topic: str) -> str:
    """The schema name a written topic's messages carry (``TOPICS``).

    Parameters
    ----------
    topic : str
        A topic as written (a stage's records included).

    Returns
    -------
    str
        Its message's schema name.
    """
    return TOPICS[topic_pattern(topic)].message


def topic_pattern(topic: str) -> str:
    """The ``TOPICS`` key a written topic belongs to (a stage's records to their pattern).

    Parameters
    ----------
    topic : str
        A topic as written.

    Returns
    -------
    str
        Its key in ``TOPICS`` (the topic itself when it is not a stage's).
    """
    parts = topic.split("/")
    if len(parts) == 4 and parts[1] == "stage" and parts[3] in ("input", "output"):
        return STAGE_INPUT if parts[3] == "input" else STAGE_OUTPUT
    return topic
