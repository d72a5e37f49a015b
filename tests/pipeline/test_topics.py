"""The log's topics: one table in the code (``pipeline.log.topics.TOPICS``), one in the docs
(``docs/formats.md``), and what a recorded mission writes: all three the same."""

import re
from pathlib import Path

from uavplan.mapping.scenario import parse_scenario
from uavplan.mapping.scenes.synthetic_worlds import town_scenario
from uavplan.pipeline.log.mcap_log import read_log
from uavplan.pipeline.log.topics import TOPICS, topic_pattern
from uavplan.pipeline.mission_run import run_recorded

ROOT = Path(__file__).resolve().parents[2]


def documented_topics() -> dict[str, str]:
    """Topic -> message, from the table under "The log's topics" in docs/formats.md."""
    text = (ROOT / "docs" / "formats.md").read_text(encoding="utf-8")
    section = text.split("## The log's topics", 1)[1].split("\n## ", 1)[0]
    rows = re.findall(r"^\| `([^`]+)` \| `([^`]+)` \|", section, re.M)
    assert rows, "no topic table in docs/formats.md"
    return dict(rows)


def test_the_documented_topics_are_the_codes():
    assert documented_topics() == {topic: t.message for topic, t in TOPICS.items()}


def test_a_recorded_mission_writes_exactly_the_listed_topics_with_their_messages(tmp_path):
    raw = town_scenario(4)
    raw["camera"] = {"width": 160, "height": 120, "photos": 8}
    log = tmp_path / "m.mcap"
    run_recorded(parse_scenario(raw), raw, log, progress=None)
    written: dict[str, set[str]] = {}
    for topic, schema, _, _ in read_log(log).messages:
        written.setdefault(topic_pattern(topic), set()).add(schema)
    assert set(written) == set(documented_topics())
    for pattern, schemas in written.items():
        assert schemas == {documented_topics()[pattern]}, pattern
