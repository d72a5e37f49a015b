"""Replay has no blind spot: one number of any stage's recorded output changed by 0.1 % (the log
written whole again, CRCs right) is found, stage by stage; and a log is readable while its
writer is still open, after a single small message (each message flushed, not buffered)."""

import math

import pytest

from tests.pipeline.test_mission import rewrite_records, small
from uavplan.mapping.scenario import parse_scenario
from uavplan.pipeline.log.mcap_log import STAGE_SCHEMA, MissionLog, read_log
from uavplan.pipeline.log.replay import replay
from uavplan.pipeline.mission_run import run_recorded


def _first_number(node, path=()):
    """The path to the first finite float other than 0 in ``node`` (None if there is none)."""
    if isinstance(node, float) and math.isfinite(node) and node != 0.0:
        return path
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, value in items:
        found = _first_number(value, (*path, key))
        if found is not None:
            return found
    return None


def _scale(node, path, factor):
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] *= factor


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tamper")
    raw = small(5)
    log = folder / "m.mcap"
    run_recorded(parse_scenario(raw), raw, log, max_iterations=3, progress=None)
    return folder, log


def _stages_with_numbers(log):
    out = {}
    for topic, _, message, _ in read_log(log).messages:
        if topic.startswith("/stage/") and topic.endswith("/output") and "data" in message:
            name = topic.split("/")[2]
            if name not in out and _first_number(message["data"]) is not None:
                out[name] = _first_number(message["data"])
    return out


def test_a_number_changed_by_a_thousandth_in_any_stage_is_found(recorded):
    folder, log = recorded
    stages = _stages_with_numbers(log)
    assert {"capture", "extract", "build_map", "choose_target", "check_energy", "plan_exact", "fly"} <= set(stages)
    missed = []
    for name, path in stages.items():
        rewritten = folder / f"{name}.mcap"
        done = False

        def change(topic, message, name=name, path=path):
            nonlocal done
            if topic == f"/stage/{name}/output" and not done and "data" in message:
                _scale(message["data"], path, 1.001)
                done = True

        rewrite_records(log, rewritten, change)
        assert done
        rows, _ = replay(rewritten, stage=name)
        if all(r.match for r in rows):
            missed.append(f"{name} {'/'.join(map(str, path))}")
    assert not missed


def test_a_log_is_readable_while_its_writer_is_open(tmp_path):
    path = tmp_path / "open.mcap"
    log = MissionLog(path)
    log.write("/stage/x/input", "uavplan.StageRecord", STAGE_SCHEMA, {"iteration": 1, "call": 1, "stage": "x"}, 1)
    contents = read_log(path)  # the writer is still open: nothing closed, nothing buffered
    assert [m[0] for m in contents.messages] == ["/stage/x/input"] and not contents.complete
    log.close()
    assert read_log(path).complete


def test_a_cut_log_names_the_last_stage_it_recorded(tmp_path):
    """The last stage in the log's order, not the alphabetically last of its iteration."""
    path = tmp_path / "cut.mcap"
    log = MissionLog(path)
    for at, stage in enumerate(("extract", "fly", "capture"), start=1):  # fly sorts after capture
        log.write(
            f"/stage/{stage}/input",
            "uavplan.StageRecord",
            STAGE_SCHEMA,
            {"iteration": 2, "call": 1, "stage": stage, "data": {}},
            at,
        )
    _, ending = replay(path)  # never closed: as a killed mission leaves it
    assert "truncated" in ending and ending.endswith("it ends at iteration 2, stage capture")
    log.close()
