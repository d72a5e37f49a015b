"""The bundled Foxglove layout and the official message builders."""

import json
from pathlib import Path

from foxglove import messages as fm

from uavplan.pipeline.log import foxglove_messages as fx
from uavplan.pipeline.log.foxglove_layout import layout_json

ROOT = Path(__file__).resolve().parents[2]


def test_the_bundled_layout_is_the_generators():
    bundled = (ROOT / "data" / "foxglove" / "mission_layout.json").read_text(encoding="utf-8").strip()
    assert json.loads(bundled) == json.loads(layout_json())


def test_the_layout_shows_the_topics_a_mission_writes():
    text = layout_json()
    for topic in ("/camera/photo", "/uav/fix", "/uav/state.speed_mps", "/uav/state.energy_left_j", "/mission/summary"):
        assert topic in text
    panels = {p["panelType"] for p in _panels(json.loads(text)["content"])}
    assert panels == {"ThreeDee", "Image", "Map", "Plot", "RawMessages"}
    assert '"followTf":"uav"' in text  # the child frame of /tf


def _panels(node):
    if node.get("type") == "panel":
        return [node]
    return [p for item in node.get("items", []) for p in _panels(item["content"])]


def test_messages_carry_the_sdks_schemas():
    schema, payload = fx.frame_transform(10**18, 1.0, 2.0, 15.0)
    assert schema.name == fm.FrameTransform.get_schema().name == "foxglove.FrameTransform"
    assert schema.encoding == "protobuf" and len(payload) > 0
    schema, _ = fx.scene_entity_update(0, "iteration_1/map", lines=[fx.line([(0, 0), (1, 1)], (1, 0, 0, 1), 0.0)])
    assert schema.name == "foxglove.SceneUpdate"
