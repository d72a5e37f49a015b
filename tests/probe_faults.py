"""The hostile user's probe, from outside: ``python -m tests.probe_faults [--only NAME,...]``.

Each case runs the installed command line as a separate process (bad files, huge inputs, odd
output paths, damaged logs, links, signals, closed streams) and is judged by what a user sees
and what the file system holds afterwards, never by the code's own checks:

- ``traceback``: "Traceback" on stderr; ``hang``: no answer within the case's time limit;
- ``clobbered``: a file the case protects changed (its bytes compared);
- ``wrong exit``: an exit code other than the one the case expects, or the expected words
  missing from the output.

The cases not in ``SLOW`` also run in the suite (``tests/pipeline/test_probe.py``); this
script is the whole probe, slow cases included (about a minute). It prints one row a case and a
total, and exits 1 if any case ended badly.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = json.loads((ROOT / "data" / "scenarios" / "default_town.json").read_text())
WORLD = ROOT / "data" / "worlds" / "paper19_to_5000_5000.json"


@dataclass
class Case:
    name: str
    argv: list
    code: int | tuple  # the exit code(s) a user should see
    words: str = ""  # expected in stdout + stderr
    setup: object = None  # callable(folder) run first
    protect: tuple = ()  # files (relative to the folder) whose bytes must not change
    timeout: float = 120.0
    signal_after: tuple | None = None  # (signal, file that must exist before it is sent)
    stdout: object = None  # a file object for stdout, or None for a pipe
    after: object = None  # callable(folder, proc) -> problem or None
    slow: bool = False  # flies a mission or plans for seconds: the script only, not the suite


def write(folder: Path, name: str, data) -> Path:
    p = folder / name
    p.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(data, bytes):
        p.write_bytes(data)
    else:
        p.write_text(data if isinstance(data, str) else json.dumps(data))
    return p


def scenario(**changes) -> dict:
    return {**DEFAULT, **changes}


def _log_bytes() -> bytes:
    """A finished mission log of a few records, made once (by the command line itself)."""
    if not hasattr(_log_bytes, "data"):
        with tempfile.TemporaryDirectory() as d:
            subprocess.run(
                [sys.executable, "-m", "uavplan.pipeline.cli", "mission", "--log", "m.mcap", "--max-iterations", "2"],
                cwd=d,
                capture_output=True,
                timeout=300,
            )
            _log_bytes.data = (Path(d) / "m.mcap").read_bytes()
    return _log_bytes.data


def mcap_records(data: bytes) -> list[tuple[int, int, int]]:
    """(opcode, start, end) of every whole record after the leading magic: the MCAP layout read
    here by hand (opcode byte, little-endian uint64 length, content), sharing nothing with the reader."""
    out, at = [], 8
    while at + 9 <= len(data):
        n = int.from_bytes(data[at + 1 : at + 9], "little")
        if at + 9 + n > len(data):
            break
        out.append((data[at], at, at + 9 + n))
        at += 9 + n
    return out


def _without_a_middle_message(cut: bool):
    def make(folder: Path) -> None:
        data = _log_bytes()
        recs = mcap_records(data)
        if cut:
            data = data[: next(a for op, a, _ in recs if op == 0x0F)]  # no end: as after a kill
        messages = [(a, b) for op, a, b in recs if op == 0x05]
        a, b = messages[len(messages) // 2]
        write(folder, "gap.mcap", data[:a] + data[b:])

    return make


def foreign_log(path, messages, library="someone else", sequence=lambda i: 0) -> None:
    """An MCAP file as another producer writes it: JSON ``messages`` ((topic, object), ...)
    under header ``library``, message i numbered ``sequence(i)`` (0 throughout by default)."""
    from mcap.writer import Writer

    with open(path, "wb") as f:
        w = Writer(f)
        w.start(profile="", library=library)
        schema = w.register_schema("x", "jsonschema", b"{}")
        channels: dict = {}
        for i, (topic, message) in enumerate(messages):
            channels.setdefault(topic, w.register_channel(topic, "json", schema))
            w.add_message(channels[topic], i, json.dumps(message).encode(), i, sequence(i))
        w.finish()


def _foreign(folder: Path) -> None:
    foreign_log(folder / "foreign.mcap", [("/stage/plan/input", {"iteration": [1], "stage": 5})])


def _fifo(name):
    return lambda folder: os.mkfifo(folder / name)


def _many_rectangles(n):
    square = {"center": [50, 50], "width": 1, "length": 1, "angle_deg": 0}
    return lambda folder: write(
        folder, "big.json", {"rho": 1, "start": [0, 0], "goal": [99, 99], "rectangles": [square] * n}
    )


def _dangling(name, target):
    return lambda folder: (folder / name).symlink_to(folder / target)


def _hard_link_scenario(folder: Path) -> None:
    write(folder, "s.json", DEFAULT)
    os.link(folder / "s.json", folder / "s.mcap")


def _no_file(name):
    def check(folder: Path, proc) -> str | None:
        return f"{name} was created" if (folder / name).exists() else None

    return check


def _replay_names_the_last_stage(folder: Path, proc) -> str | None:
    out = subprocess.run(
        [sys.executable, "-m", "uavplan.pipeline.cli", "replay", "k.mcap"], cwd=folder, capture_output=True, text=True
    )
    if "Traceback" in out.stderr or "truncated" not in out.stdout or "it ends at iteration" not in out.stdout:
        return f"replay after the kill: {out.stdout[-200:]} {out.stderr[-200:]}"
    return None


def _star(corners: int):
    import math

    def make(folder: Path) -> None:
        ring = [
            [
                500 + 100 * (1 + 0.1 * (k % 2)) * math.cos(2 * math.pi * k / corners),
                500 + 100 * (1 + 0.1 * (k % 2)) * math.sin(2 * math.pi * k / corners),
            ]
            for k in range(corners)
        ]
        write(folder, "star.json", {"rho": 5, "start": [0, 0], "goal": [1000, 1000], "polygons": [ring]})

    return make


def _second_mission_told(folder: Path, proc) -> str | None:
    """A second mission on the log the first just wrote: refused by name (the first's log kept)."""
    before = (folder / "one.mcap").read_bytes()
    out = subprocess.run(
        [sys.executable, "-m", "uavplan.pipeline.cli", "mission", "--log", "one.mcap"],
        cwd=folder,
        capture_output=True,
        text=True,
    )
    if out.returncode != 2 or "exists" not in out.stderr or (folder / "one.mcap").read_bytes() != before:
        return f"second mission: exit {out.returncode} {out.stderr[-160:]}"
    return None


SLOW = {
    "300,000 rectangles",
    "dangling link at mission.mcap",
    "log cut by 8 bytes",
    "Ctrl-C in a mission",
    "SIGTERM in a mission",
    "SIGKILL, then replay",
    "Ctrl-C in a big plan",
    "two missions on one log",
    "target 1000 km off",
    "--force over a dangling link",
}


def cases() -> list[Case]:
    """Every case, those in ``SLOW`` marked so."""
    out = _cases()
    for c in out:
        c.slow = c.name in SLOW
    return out


def _cases() -> list[Case]:
    m = ["mission", "--max-iterations", "3"]
    return [
        # inputs that are not files, or too big
        Case("world /dev/zero", ["plan", "/dev/zero"], 2, "not a regular file"),
        Case("world FIFO", ["plan", "w.json"], 2, "not a regular file", setup=_fifo("w.json"), timeout=30),
        Case("log FIFO", ["log", "l.mcap"], 2, "not a regular file", setup=_fifo("l.mcap"), timeout=30),
        Case("scenario FIFO", ["mission", "--scenario", "s.json"], 2, "", setup=_fifo("s.json"), timeout=30),
        Case(
            "300,000 rectangles", ["plan", "big.json"], 2, "at most 250,000 obstacles", setup=_many_rectangles(300_000)
        ),
        Case(
            "camera 10^10 pixels",
            ["mission", "--scenario", "s.json"],
            2,
            "pixels",
            setup=lambda f: write(f, "s.json", scenario(camera={"width": 100000, "height": 100000})),
        ),
        Case(
            "10^6 photos",
            ["mission", "--scenario", "s.json"],
            2,
            "64 photos",
            setup=lambda f: write(f, "s.json", scenario(camera={"photos": 1000000})),
        ),
        Case(
            "target 1000 km off",
            ["mission", "--scenario", "s.json", "--log", "x.mcap"],
            0,
            "beyond the battery's reach",
            setup=lambda f: write(f, "s.json", scenario(target={"lat": 48.8566, "lon": 16.0})),
            timeout=90,
        ),
        Case(
            "heading noise 3000 deg",
            ["mission", "--scenario", "s.json"],
            2,
            "noise.heading_sigma_deg",
            setup=lambda f: write(f, "s.json", scenario(noise={"heading_sigma_deg": 3000})),
        ),
        Case(
            "seed 2^64",
            ["mission", "--scenario", "s.json"],
            2,
            "seed",
            setup=lambda f: write(f, "s.json", scenario(seed=2**64)),
        ),
        Case("--seed 10^100", ["mission", "--seed", str(10**100)], 2, "--seed"),
        Case(
            "wind 10^6 m/s",
            ["mission", "--scenario", "s.json"],
            2,
            "wind",
            setup=lambda f: write(f, "s.json", scenario(wind=[1e6, 0])),
        ),
        # output paths
        Case("--plot into /proc", ["plan", str(WORLD), "--plot", "/proc/x.png"], 2, "--plot"),
        Case("--plot 300-char name", ["plan", str(WORLD), "--plot", "p" * 300 + ".png"], 2, "--plot"),
        Case("--plot a folder", ["plan", str(WORLD), "--plot", "."], 2, "--plot"),
        Case("--plot .xyz", ["plan", str(WORLD), "--plot", "x.xyz"], 2, "unknown format"),
        Case("--log a folder", [*m, "--log", "d"], 2, "--log", setup=lambda f: (f / "d").mkdir()),
        Case("--log into /proc", [*m, "--log", "/proc/x.mcap"], 2, "--log"),
        Case(
            "export = input map",
            ["plan", "w.json", "--origin", "2.35,48.85", "--export-plan", "w.json"],
            2,
            "is the world file",
            setup=lambda f: write(f, "w.json", WORLD.read_text()),
            protect=("w.json",),
        ),
        Case(
            "export = input by hard link",
            ["plan", "w.json", "--origin", "2.35,48.85", "--export-geojson", "h.json"],
            2,
            "is the world file",
            setup=lambda f: (write(f, "w.json", WORLD.read_text()), os.link(f / "w.json", f / "h.json")),
            protect=("w.json",),
        ),
        Case(
            "two exports one file",
            ["plan", str(WORLD), "--origin", "2.35,48.85", "--export-plan", "o.json", "--export-geojson", "o.json"],
            2,
            "is also --export-plan's file",
            after=_no_file("o.json"),
        ),
        Case(
            "dangling link at --log",
            [*m, "--log", "l.mcap"],
            2,
            "exists",
            setup=_dangling("l.mcap", "elsewhere.mcap"),
            after=_no_file("elsewhere.mcap"),
        ),
        Case(
            "dangling link at mission.mcap",
            m,
            (0, 3),
            "mission-1.mcap",
            setup=_dangling("mission.mcap", "elsewhere.mcap"),
            after=_no_file("elsewhere.mcap"),
            timeout=240,
        ),
        Case(
            "dangling link at --export-plan",
            ["plan", str(WORLD), "--origin", "2.35,48.85", "--export-plan", "e.plan"],
            2,
            "symbolic link",
            setup=_dangling("e.plan", "elsewhere.plan"),
            after=_no_file("elsewhere.plan"),
        ),
        Case(
            "--force log = scenario's hard link",
            [*m, "--scenario", "s.json", "--log", "s.mcap", "--force"],
            2,
            "is the scenario file",
            setup=_hard_link_scenario,
            protect=("s.json",),
        ),
        Case("--log a FIFO", [*m, "--log", "f.mcap"], 2, "exists", setup=_fifo("f.mcap"), timeout=30),
        Case(
            "--plot a FIFO",
            ["plan", str(WORLD), "--plot", "f.png"],
            2,
            "not a writable file",
            setup=_fifo("f.png"),
            timeout=30,
        ),
        Case(
            "--force over a dangling link",
            [*m, "--log", "l.mcap", "--force"],
            (0, 3),
            "l.mcap",
            setup=_dangling("l.mcap", "elsewhere.mcap"),
            after=_no_file("elsewhere.mcap"),
            timeout=240,
        ),
        # damaged logs
        Case(
            "log cut by 1 byte",
            ["log", "c.mcap"],
            0,
            "truncated",
            setup=lambda f: write(f, "c.mcap", _log_bytes()[:-1]),
        ),
        Case(
            "log cut by 8 bytes",
            ["replay", "c.mcap"],
            (0, 1),
            "truncated",
            setup=lambda f: write(f, "c.mcap", _log_bytes()[:-8]),
            timeout=240,
        ),
        Case("record missing, finished log", ["log", "gap.mcap"], 2, "corrupt", setup=_without_a_middle_message(False)),
        Case(
            "record missing, cut log",
            ["log", "gap.mcap"],
            2,
            "missing before it",
            setup=_without_a_middle_message(True),
        ),
        Case("x.mcap a folder", ["log", "x.mcap"], 2, "x.mcap", setup=lambda f: (f / "x.mcap").mkdir()),
        Case("foreign /stage topics", ["replay", "foreign.mcap"], 2, "not a uavplan stage record", setup=_foreign),
        # signals and streams
        Case(
            "Ctrl-C in a mission",
            ["mission", "--log", "k.mcap"],
            130,
            "interrupted",
            signal_after=(signal.SIGINT, "k.mcap"),
            timeout=240,
        ),
        Case(
            "SIGTERM in a mission",
            ["mission", "--log", "k.mcap"],
            143,
            "SIGTERM",
            signal_after=(signal.SIGTERM, "k.mcap"),
            timeout=240,
        ),
        Case(
            "SIGKILL, then replay",
            ["mission", "--log", "k.mcap"],
            -9,
            "",
            signal_after=(signal.SIGKILL, "k.mcap"),
            after=_replay_names_the_last_stage,
            timeout=240,
        ),
        Case("stdout on /dev/full", ["plan", str(WORLD)], 1, "", stdout="/dev/full"),
        Case(
            "Ctrl-C in a big plan",
            ["plan", "star.json"],
            130,
            "interrupted",
            setup=_star(100_000),
            signal_after=(signal.SIGINT, None),
            timeout=120,
        ),
        Case("two missions on one log", [*m, "--log", "one.mcap"], (0, 3), "", after=_second_mission_told, timeout=240),
    ]


def run_case(case: Case, folder: Path) -> tuple[str, str]:
    """(verdict, detail) of one case run in ``folder``."""
    if case.setup:
        case.setup(folder)
    before = {p: (folder / p).read_bytes() for p in case.protect}
    out_file = open(case.stdout, "w") if isinstance(case.stdout, str) else None  # noqa: SIM115
    proc = subprocess.Popen(
        [sys.executable, "-m", "uavplan.pipeline.cli", *case.argv],
        cwd=folder,
        stdout=out_file or subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        if case.signal_after:
            sig, wait_for = case.signal_after
            deadline = time.time() + case.timeout
            if wait_for is None:
                time.sleep(3.0)  # well into the work
            while wait_for and time.time() < deadline and proc.poll() is None:
                p = folder / wait_for
                if p.exists() and b"/stage/extract/output" in p.read_bytes():
                    break
                time.sleep(0.1)
            proc.send_signal(sig)
        out, err = proc.communicate(timeout=case.timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        return "hang", f"no answer in {case.timeout:.0f} s"
    finally:
        if out_file:
            out_file.close()
    text = (out or "") + err
    if "Traceback" in err:
        return "traceback", err.strip().splitlines()[-1]
    changed = [p for p, b in before.items() if (folder / p).read_bytes() != b]
    if changed:
        return "clobbered", ", ".join(changed)
    codes = case.code if isinstance(case.code, tuple) else (case.code,)
    if proc.returncode not in codes or case.words not in text:
        return "wrong exit", f"exit {proc.returncode}: {text.strip()[-160:]}"
    problem = case.after(folder, proc) if case.after else None
    if problem:
        return "wrong exit", problem
    return "ok", (err.strip().splitlines() or [""])[-1][:110]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", help="comma-separated case names")
    args = parser.parse_args(argv)
    chosen = [c for c in cases() if not args.only or c.name in args.only.split(",")]
    bad = 0
    for case in chosen:
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            verdict, detail = run_case(case, Path(d))
        bad += verdict != "ok"
        print(f"{verdict:<10} {case.name:<38} {time.perf_counter() - t0:6.1f} s  {detail}", flush=True)
    print(f"{len(chosen) - bad} of {len(chosen)} cases ended well, {bad} badly")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
