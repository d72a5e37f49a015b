"""Damaged logs told apart: truncated (readable to a point, expected after a kill), corrupt (a
changed byte anywhere: CRC or decode error, with where) and not MCAP; exit codes to match."""

import json

import pytest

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
