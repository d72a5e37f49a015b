"""Damaged logs told apart: truncated (readable to a point, expected after a kill), corrupt (a
changed byte anywhere: CRC or decode error, with where) and not MCAP; exit codes to match."""

import json

import pytest

from tests.probe_faults import foreign_log
from tests.probe_faults import mcap_records as records
from uavplan.pipeline.cli import main
from uavplan.pipeline.log.mcap_log import STAGE_SCHEMA, MissionLog, read_log


@pytest.fixture(scope="module")
def small_log(tmp_path_factory) -> bytes:
    path = tmp_path_factory.mktemp("log") / "small.mcap"
    log = MissionLog(path)
    for i in range(4):
        log.write(
            "/stage/plan/input",
            "uavplan.StageRecord",
            STAGE_SCHEMA,
            {"iteration": i, "call": 0, "stage": "plan", "data": {"rho": 10.0 + i}},
            10**9 * i,
        )
    log.write_encoded(
        "/camera/photo",
        type("S", (), {"name": "foxglove.CompressedImage", "encoding": "protobuf", "data": b"\x0a\x00"})(),
        b"\x12\x03abc",
        5 * 10**9,
    )
    log.close()
    return path.read_bytes()


def state(contents) -> str:
    return "corrupt" if contents.corrupt else "complete" if contents.complete else "truncated"


def test_every_cut_is_truncated_never_corrupt_and_keeps_what_came_before(small_log, tmp_path):
    f = tmp_path / "cut.mcap"
    counts = []
    for k in range(9, len(small_log)):
        f.write_bytes(small_log[:k])
        c = read_log(f)
        assert state(c) == "truncated", (k, c.corrupt)  # a cut anywhere, the closing magic's last byte too
        counts.append(len(c.messages))
    assert counts == sorted(counts) and counts[-1] == 5  # a longer piece never reads less
    f.write_bytes(small_log)
    assert state(read_log(f)) == "complete"


def test_every_flipped_bit_is_found(small_log, tmp_path):
    f = tmp_path / "flip.mcap"
    for k in range(8, len(small_log)):
        damaged = bytearray(small_log)
        damaged[k] ^= 0x04
        f.write_bytes(bytes(damaged))
        assert read_log(f).corrupt, k


def test_the_commands_tell_the_three_apart(small_log, tmp_path, capsys):
    cut, flipped = tmp_path / "cut.mcap", tmp_path / "flipped.mcap"
    cut.write_bytes(small_log[: len(small_log) // 2])
    assert main(["log", str(cut)]) == 0 and "truncated" in capsys.readouterr().out
    damaged = bytearray(small_log)
    damaged[small_log.find(b"11.0")] = ord("7")  # still valid JSON: only the CRC can tell
    flipped.write_bytes(bytes(damaged))
    assert main(["log", str(flipped)]) == 2
    captured = capsys.readouterr()
    assert "corrupt" in captured.out and "CRC does not match" in captured.err
    assert main(["replay", str(flipped)]) == 2 and "corrupt log" in capsys.readouterr().err
    broken = bytearray(small_log)
    broken[small_log.find(b'"rho"')] = ord("?")  # not JSON any more: the message is named
    flipped.write_bytes(bytes(broken))
    assert main(["log", str(flipped)]) == 2
    assert "on /stage/plan/input" in capsys.readouterr().err
    text = tmp_path / "x.mcap"
    text.write_text(json.dumps({"not": "mcap"}))
    assert main(["log", str(text)]) == 2 and "not an MCAP file" in capsys.readouterr().err


HEADER, SCHEMA, CHANNEL, MESSAGE, DATA_END = 0x01, 0x03, 0x04, 0x05, 0x0F


def test_a_record_missing_from_the_middle_is_found_in_a_cut_log_as_in_a_finished_one(small_log, tmp_path):
    f = tmp_path / "gap.mcap"
    data_end = next(start for op, start, _ in records(small_log) if op == DATA_END)
    cut = small_log[:data_end]  # as a killed mission leaves it: every record, no end
    f.write_bytes(cut)
    assert state(read_log(f)) == "truncated" and len(read_log(f).messages) == 5
    middle = [(op, a, b) for op, a, b in records(cut) if op in (SCHEMA, CHANNEL, MESSAGE)][:-1]
    assert {op for op, _, _ in middle} == {SCHEMA, CHANNEL, MESSAGE}
    for op, a, b in middle:  # the last message alone could be the cut's own loss
        for whole in (cut, small_log):
            f.write_bytes(whole[:a] + whole[b:])
            c = read_log(f)
            assert state(c) == "corrupt", (op, a, whole is cut)
            if op == MESSAGE and whole is cut:
                assert "missing before it" in c.corrupt


def test_a_foreign_log_is_read_without_our_numbering_but_its_stage_topics_of_another_shape_refused(tmp_path, capsys):
    f = tmp_path / "foreign.mcap"
    foreign_log(f, [("/odom", {"x": 1}), ("/odom", {"x": 2})])  # sequence 0 throughout, as many writers leave it
    assert state(read_log(f)) == "complete"
    assert main(["log", str(f)]) == 0
    capsys.readouterr()
    good = {"iteration": 1, "call": 0, "stage": "plan", "data": {}}
    shapes = {
        "is list": [1, 2],
        "is str": "hello",
        "has iteration 'x'": {**good, "iteration": "x"},
        "has call -1": {**good, "call": -1},
        "has iteration True": {**good, "iteration": True},
        "names stage 'nope'": {**good, "stage": "nope"},
        "its topic is not /stage/extract": {**good, "stage": "extract"},
        "has no data object": {**good, "data": 3},
    }
    for said, message in shapes.items():
        foreign_log(f, [("/odom", {}), ("/stage/plan/input", message)])
        for command in ("log", "replay"):
            assert main([command, str(f)]) == 2, (said, command)
            err = capsys.readouterr().err
            assert "message 2 on /stage/plan/input" in err and said in err, (command, err)
    foreign_log(f, [("/mission/summary", {"outcome": "reached"})])
    assert main(["log", str(f)]) == 2 and "has reason None" in capsys.readouterr().err


def test_our_log_with_its_numbering_broken_is_corrupt(tmp_path):
    f = tmp_path / "renumbered.mcap"
    ok = [("/stage/plan/input", {"iteration": 1, "call": k, "stage": "plan", "data": {}}) for k in range(3)]
    foreign_log(f, ok, library="uavplan", sequence=lambda i: i + 1)
    assert state(read_log(f)) == "complete"
    foreign_log(f, ok, library="uavplan", sequence=lambda i: [1, 2, 2][i])
    assert "sequence number 2 again" in read_log(f).corrupt


def test_the_summary_line_rounds_the_clearance_and_says_when_there_is_none(tmp_path, capsys):
    f = tmp_path / "summary.mcap"
    summary = {"outcome": "reached", "reason": "at the target", "iterations": 3, "distance_m": 700.0}
    for clearance, said in ((12.249684609149526, "min clearance 12.25 m"), (None, "min clearance none")):
        foreign_log(f, [("/mission/summary", {**summary, "energy_used_j": 56000.0, "min_clearance_m": clearance})])
        assert main(["log", str(f)]) == 0
        assert said in capsys.readouterr().out
