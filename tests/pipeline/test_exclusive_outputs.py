"""Two processes never share an output: a log is created exclusively and locked while written.

Races are real processes started together (a barrier in the file system), not threads; the
judge is the file system itself (names, inode numbers, what each file holds)."""

import json
import multiprocessing as mp
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from uavplan.mapping.errors import InputError
from uavplan.pipeline.files import create_output
from uavplan.pipeline.log.mcap_log import read_log

ROOT = Path(__file__).resolve().parents[2]
RACERS = 6


def _race(target: str, numbered: bool, replace: bool, go: str, results) -> None:
    while not os.path.exists(go):  # every racer waits for the same instant
        time.sleep(0.001)
    try:
        f, made = create_output(target, "--log", numbered=numbered, replace=replace)
        f.write(f"{os.getpid()}\n".encode())
        f.flush()
        results.put(("made", str(made)))
        time.sleep(0.5)  # still writing while the others try
        f.close()
    except InputError as e:
        results.put(("refused", str(e)))


def _run_race(tmp_path, numbered, replace):
    ctx = mp.get_context("fork")
    results = ctx.Queue()
    go = tmp_path / "go"
    target = tmp_path / "mission.mcap"
    procs = [ctx.Process(target=_race, args=(str(target), numbered, replace, str(go), results)) for _ in range(RACERS)]
    for p in procs:
        p.start()
    time.sleep(0.3)
    go.touch()
    for p in procs:
        p.join(30)
    return [results.get(timeout=5) for _ in procs]


def test_racing_on_one_name_one_wins_the_others_are_told(tmp_path):
    outcomes = _run_race(tmp_path, numbered=False, replace=False)
    made = [o for o in outcomes if o[0] == "made"]
    assert len(made) == 1
    assert all("exists" in msg for kind, msg in outcomes if kind == "refused")
    assert (tmp_path / "mission.mcap").read_text().count("\n") == 1


def test_racing_with_force_never_replaces_a_log_being_written(tmp_path):
    outcomes = _run_race(tmp_path, numbered=False, replace=True)
    made = [o for o in outcomes if o[0] == "made"]
    refused = [msg for kind, msg in outcomes if kind == "refused"]
    # each winner replaced a finished file or none; every loser was told it is being written
    assert made and all("being written by another running uavplan process" in msg for msg in refused)
    assert len(made) + len(refused) == RACERS
    assert len(made) < RACERS  # the racers overlapped: at least one found the file busy
    assert not list(tmp_path.glob(".*.partial"))


def test_racing_on_the_default_name_gives_each_its_own_file(tmp_path):
    outcomes = _run_race(tmp_path, numbered=True, replace=False)
    names = [msg for kind, msg in outcomes if kind == "made"]
    assert len(names) == RACERS and len(set(names)) == RACERS
    assert {Path(n).name for n in names} == {"mission.mcap"} | {f"mission-{k}.mcap" for k in range(1, RACERS)}
    pids = {Path(n).read_text() for n in names}
    assert len(pids) == RACERS  # no file was written by two processes


def test_a_symbolic_link_at_the_path_is_never_followed(tmp_path):
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    link = tmp_path / "mission.mcap"
    link.symlink_to(outside / "target.mcap")  # dangling
    with pytest.raises(InputError, match="exists"):
        create_output(link, "--log")
    f, made = create_output(link, "--log", numbered=True)
    f.close()
    assert made.name == "mission-1.mcap" and not (outside / "target.mcap").exists()
    f, made = create_output(link, "--log", replace=True)  # --force replaces the link itself
    f.write(b"log")
    f.close()
    assert not link.is_symlink() and link.read_bytes() == b"log" and not (outside / "target.mcap").exists()


def test_force_over_a_hard_link_leaves_the_other_name_intact(tmp_path):
    scenario = tmp_path / "scenario.json"
    scenario.write_text('{"kept": true}')
    os.link(scenario, tmp_path / "log.mcap")
    f, _ = create_output(tmp_path / "log.mcap", "--log", replace=True)
    f.write(b"new")
    f.close()
    assert json.loads(scenario.read_text()) == {"kept": True}


def test_two_missions_started_together_keep_both_logs(tmp_path):
    """End to end: two ``uavplan mission`` with the default log name in one folder, and two
    naming the same --log: no log is lost and none is reported that is not there."""
    from uavplan.pipeline.bundled_worlds import town_scenario

    raw = town_scenario(3)
    raw["camera"] = {"width": 160, "height": 120}
    scenario = tmp_path / "town.json"
    scenario.write_text(json.dumps(raw))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}

    def start(*extra):
        return subprocess.Popen(
            [
                sys.executable,
                "-m",
                "uavplan.pipeline.cli",
                "mission",
                "--scenario",
                str(scenario),
                "--max-iterations",
                "1",
                "--json",
                *extra,
            ],
            cwd=tmp_path,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )

    pair = [start(), start()]
    outs = [p.communicate(timeout=300) for p in pair]
    logs = [json.loads(out)["log"] for out, _ in outs]
    assert len(set(logs)) == 2
    for log in logs:
        assert read_log(tmp_path / log).complete
    same = [start("--log", "same.mcap"), start("--log", "same.mcap")]
    results = [(p.communicate(timeout=300), p.returncode) for p in same]
    codes = [code for _, code in results]
    assert codes.count(2) == 1 and set(codes) - {2} <= {0, 3}  # one flew (0 or 3), the other was refused
    refused = next(err for (out, err), code in results if code == 2)
    assert "same.mcap" in refused and "exists" in refused
    assert read_log(tmp_path / "same.mcap").complete
