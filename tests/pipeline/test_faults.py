"""Faults from outside the input end in one line on standard error and a stated exit code, never
a traceback: outputs that cannot be written, seeds out of range, Ctrl-C, SIGTERM, a full disk,
a closed standard output. Each case is run as a user would, in a process of its own."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
WORLD = "bundled:paper19_to_19000_19000"


def uavplan(*args, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "uavplan.pipeline.cli", *args],
        capture_output=True,
        text=True,
        timeout=kw.pop("timeout", 300),
        cwd=kw.pop("cwd", ROOT),
        **kw,
    )


def _one_line(err: str) -> None:
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("uavplan: ")


@pytest.mark.parametrize(
    "args, words",
    [
        (["plan", WORLD, "--plot", "/proc/uavplan-test.png"], "cannot be written"),
        (["plan", WORLD, "--plot", "x.xyz"], "unknown format '.xyz'"),
        (["plan", WORLD, "--plot", "plan.mcap"], "unknown format '.mcap'"),
        (["plan", WORLD, "--plot", "a" * 300 + ".png"], "cannot be written"),
        (["plan", WORLD, "--export-plan", "/proc/uavplan-test.plan"], "cannot be written"),
        (["plan", WORLD, "--plot", "/dev/full"], "unknown format"),
        (["mission", "--plot", "/proc/uavplan-test.png", "--max-iterations", "1"], "cannot be written"),
        (["mission", "--seed", str(2**64), "--max-iterations", "1"], "0 .. 2^63 - 1"),
        (["mission", "--seed", str(10**100), "--max-iterations", "1"], "0 .. 2^63 - 1"),
        (["plan", "bundled:no_such_world"], "no bundled file 'no_such_world'; shipped: "),
        (["mission", "--scenario", "bundled:no_such_town"], "no bundled file 'no_such_town'"),
        (["bench", "missions", "--families", "maze,no_such_family"], "unknown families ['no_such_family']"),
        (["bench", "missions", "--families", "maze", "--count", "0"], "--count: must be >= 1, got 0"),
        (["bench", "missions", "--families", "maze", "--seed-base", "-1"], "--seed-base: must be in [0, 2^31)"),
        (["bench", "gates", "--widths", "30:12:1"], "--widths: expected FIRST:LAST:STEP"),
        (["bench", "gates", "--widths", "12,-3"], "--widths: needs widths > 0"),
        (["bench", "gates", "--seeds", "0"], "--seeds: must be >= 1, got 0"),
        (["bench", "towns", "--buildings", "0"], "--buildings: must be >= 1, got 0"),
        (["bench", "towns", "--distance", "-5"], "--distance: must be a number > 0"),
        (["bench", "missions", "--workers", "0"], "--workers: must be >= 1, got 0"),
    ],
)
def test_outputs_and_numbers_that_cannot_be_are_named_exit_2(tmp_path, args, words):
    out = uavplan(*args, cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    _one_line(out.stderr)
    assert words in out.stderr
    assert not list(tmp_path.glob("*.mcap"))  # refused before any work: no log begun


def test_the_largest_seed_is_flown(tmp_path):
    out = uavplan("mission", "--seed", str(2**63 - 1), "--max-iterations", "1", "--json", cwd=tmp_path)
    assert out.returncode in (0, 3) and "Traceback" not in out.stderr


def test_a_full_disk_under_standard_output_is_one_line_exit_1():
    with open("/dev/full", "w") as full:
        out = subprocess.run(
            [sys.executable, "-m", "uavplan.pipeline.cli", "plan", WORLD, "--json"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=300,
            cwd=ROOT,
        )
    assert out.returncode == 1
    _one_line(out.stderr)
    assert "No space left on device" in out.stderr


def test_a_closed_standard_output_is_one_line_exit_1():
    read, write = os.pipe()
    os.close(read)  # nobody will read: the first write fails with EPIPE
    proc = subprocess.run(
        [sys.executable, "-m", "uavplan.pipeline.cli", "plan", WORLD, "--json"],
        stdout=write,
        stderr=subprocess.PIPE,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    os.close(write)
    assert proc.returncode == 1
    _one_line(proc.stderr)
    assert "standard output closed" in proc.stderr


def _as_from_a_terminal() -> None:
    """A command started from a terminal has Ctrl-C at its default; one started in the
    background of a shell without job control (a CI runner may be) inherits it ignored, and a
    command rightly keeps it so (``pipeline.signals.install``)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_ctrl_c_and_sigterm_end_a_mission_in_one_line_and_keep_its_log(tmp_path, sig, code):
    log = tmp_path / "m.mcap"
    proc = subprocess.Popen(
        [sys.executable, "-m", "uavplan.pipeline.cli", "mission", "--log", str(log)],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_as_from_a_terminal,
    )
    deadline = time.time() + 240
    while time.time() < deadline and not (log.exists() and b"/stage/extract/output" in log.read_bytes()):
        time.sleep(0.2)
    proc.send_signal(sig)
    err = proc.communicate(timeout=120)[1]
    assert proc.returncode == code, err
    _one_line(err)
    from uavplan.pipeline.log.mcap_log import read_log

    assert read_log(log).on("/stage/extract/output")  # readable up to what was recorded


def test_inputs_that_are_not_regular_files_are_refused_by_name(tmp_path):
    """A FIFO would block the command, a device never end: each is named, exit 2, at once."""
    fifo = tmp_path / "world.json"
    os.mkfifo(fifo)
    for args, words in [
        (["plan", str(fifo)], "is a FIFO, not a regular file: expected a JSON file"),
        (["mission", "--scenario", "/dev/zero"], "is a device or socket, not a regular file"),
        (["log", str(fifo)], "expected an MCAP log"),
        (["replay", "/dev/null"], "expected an MCAP log"),
    ]:
        out = uavplan(*args, cwd=tmp_path)
        assert out.returncode == 2, (args, out.stderr)
        _one_line(out.stderr)
        assert words in out.stderr


def test_an_input_over_the_size_limit_is_refused_before_it_is_read(tmp_path):
    from uavplan.pipeline.files import MAX_INPUT_BYTES

    big = tmp_path / "big.json"
    with open(big, "wb") as f:  # sparse: nothing is written
        f.truncate(MAX_INPUT_BYTES + 1)
    out = uavplan("plan", str(big), cwd=tmp_path)
    assert out.returncode == 2 and "1024 MiB an input may be" in out.stderr
    _one_line(out.stderr)


def test_camera_and_town_beyond_the_limits_are_named(monkeypatch):
    from uavplan.mapping import scenario as sc
    from uavplan.mapping.errors import InputError
    from uavplan.pipeline.files import bundled, read_json

    raw = read_json(bundled("scenarios/default_town.json"))
    with pytest.raises(InputError, match=r"camera: at most 16,777,216 pixels"):
        sc.parse_scenario({**raw, "camera": {"width": 8192, "height": 4096}}, "town.json")
    with pytest.raises(InputError, match=r"64 photos"):
        sc.parse_scenario({**raw, "camera": {"photos": 65}}, "town.json")
    monkeypatch.setattr(sc, "MAX_BUILDINGS", 3)
    with pytest.raises(InputError, match=r"buildings: at most 3"):
        sc.parse_scenario(raw, "town.json")


@pytest.mark.parametrize("key, value", [("heading_sigma_deg", 3000.0), ("gnss_sigma_m", 10.5), ("pixel_sigma", 65.0)])
def test_noise_beyond_its_limit_is_named(key, value):
    from uavplan.mapping.errors import InputError
    from uavplan.mapping.scenario import parse_scenario
    from uavplan.pipeline.files import bundled, read_json

    raw = read_json(bundled("scenarios/default_town.json"))
    with pytest.raises(InputError, match=rf"noise.{key}: at most .* got {value:g}"):
        parse_scenario({**raw, "noise": {key: value}}, "town.json")
    parse_scenario({**raw, "noise": {key: 3.0}}, "town.json")  # within the limits: accepted


def test_a_target_beyond_the_batterys_reach_is_refused_at_once_and_the_log_replays(tmp_path):
    import json

    from uavplan.pipeline.files import bundled, read_json

    raw = read_json(bundled("scenarios/default_town.json"))
    far = {**raw, "target": {"lat": raw["origin"]["lat"], "lon": raw["origin"]["lon"] + 13.6}}  # ~1000 km east
    (tmp_path / "far.json").write_text(json.dumps(far))
    out = uavplan("mission", "--scenario", "far.json", "--log", "far.mcap", "--json", cwd=tmp_path, timeout=120)
    summary = json.loads(out.stdout)
    assert out.returncode == 0 and summary["outcome"] == "energy" and summary["iterations"] == 0
    km = float(summary["reason"].split("to go ")[1].split(" m")[0]) / 1e3
    assert 990 < km < 1010 and "even in a straight line" in summary["reason"]
    replayed = uavplan("replay", "far.mcap", cwd=tmp_path)
    assert replayed.returncode == 0 and "check_energy" in replayed.stdout and "0 mismatches" in replayed.stdout


def test_worlds_and_maps_over_the_obstacle_limits_are_named(monkeypatch, tmp_path):

    from uavplan.mapping import world_file
    from uavplan.mapping.errors import InputError
    from uavplan.mapping.geodesy import LocalFrame
    from uavplan.mapping.geojson import read_footprints

    square = {"center": [50, 50], "width": 1, "length": 1, "angle_deg": 0}
    world = {
        "rho": 1,
        "start": [0, 0],
        "goal": [100, 100],
        "rectangles": [square] * 3,
        "polygons": [[[9, 9], [9, 8], [8, 8]]],
    }
    world_file.parse_world(world, "w.json")  # 4 obstacles, 3 corners: within the limits below
    monkeypatch.setattr(world_file, "MAX_OBSTACLES", 3)
    with pytest.raises(InputError, match=r"at most 3 obstacles .* got 4"):
        world_file.parse_world(world, "w.json")
    monkeypatch.setattr(world_file, "MAX_POLYGON_CORNERS", 2)
    with pytest.raises(InputError, match=r"polygons: at most 2 polygon corners in all .* got 3"):
        world_file.parse_world({**world, "rectangles": []}, "w.json")
    from uavplan.mapping import geojson

    monkeypatch.setattr(geojson, "MAX_OBSTACLES", 1)
    features = [{"type": "Feature", "geometry": None, "properties": {}}] * 2
    with pytest.raises(InputError, match=r"features: at most 1 .* got 2"):
        read_footprints({"type": "FeatureCollection", "features": features}, LocalFrame(24.9, 60.1), source="m.geojson")


@pytest.mark.parametrize("wind", [[7.0, 0.0], [1e6, 0.0], [1e300, -1e300]])
def test_a_wind_the_uav_cannot_fly_against_is_named(wind):
    from uavplan.mapping.errors import InputError
    from uavplan.mapping.scenario import parse_scenario
    from uavplan.pipeline.files import bundled, read_json

    raw = read_json(bundled("scenarios/default_town.json"))
    with pytest.raises(InputError, match=r"wind: must be under 0.9 x the speed \(6.3 m/s\)"):
        parse_scenario({**raw, "speed": 7, "wind": wind}, "town.json")
    assert parse_scenario({**raw, "speed": 7, "wind": [4.4, 4.4]}, "town.json").wind == (4.4, 4.4)  # 6.22 m/s


def test_a_ctrl_c_dropped_where_it_arrived_still_stops_the_next_stage(capsys):
    """A KeyboardInterrupt raised inside a finalizer is printed and dropped by Python (as when a
    first run's kernels compile: llvmlite disposes from ``__del__``); the handler remembered it,
    so the recorder raises it again before the next stage."""
    import gc

    from uavplan.pipeline.signals import install, raise_pending, restore

    class Interrupts:  # the handler runs inside a finalizer, as Python would run it there
        def __del__(self):
            signal.getsignal(signal.SIGINT)(signal.SIGINT, None)

    pytests_hook, sys.unraisablehook = sys.unraisablehook, sys.__unraisablehook__  # Python's own: prints
    inherited = signal.signal(signal.SIGINT, signal.default_int_handler)  # as from a terminal
    previous = install()
    try:
        Interrupts()  # dropped at once: its __del__ raises, Python prints "Exception ignored"
        gc.collect()
        with pytest.raises(KeyboardInterrupt):
            raise_pending()
        raise_pending()  # raised once: forgotten after
        assert "Exception ignored" not in capsys.readouterr().err  # no traceback for it either
    finally:
        restore(previous)
        sys.unraisablehook = pytests_hook
        signal.signal(signal.SIGINT, inherited)


def test_a_command_started_with_ctrl_c_ignored_keeps_it_ignored():
    from uavplan.pipeline.signals import install, restore

    inherited = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        previous = install()
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        restore(previous)
    finally:
        signal.signal(signal.SIGINT, inherited)


def test_a_signal_during_a_deferring_block_is_raised_when_it_ends_and_a_second_at_once():
    """Inside ``deferring()`` (each mission stage) the first SIGTERM is only remembered: the block
    runs to its end and the signal is raised there; a second signal inside a block raises where
    it arrives. Outside any block a signal raises at once, as before."""
    from uavplan.pipeline.signals import Terminated, deferring, install, restore

    def busy():  # Python work after the signal: the handler would run here
        return sum(range(200_000))

    previous = install()
    try:
        finished = []
        with pytest.raises(Terminated):
            with deferring():
                os.kill(os.getpid(), signal.SIGTERM)
                busy()
                finished.append(True)
        assert finished == [True]  # the block ran to its end first
        reached = []
        with pytest.raises(Terminated):
            with deferring():
                os.kill(os.getpid(), signal.SIGTERM)
                busy()
                os.kill(os.getpid(), signal.SIGTERM)
                busy()
                reached.append(True)
        assert reached == []  # the second one broke in
        with pytest.raises(Terminated):
            os.kill(os.getpid(), signal.SIGTERM)
            busy()
    finally:
        restore(previous)
