"""The ``uavplan`` command as a user runs it: outputs, plots, exit codes, messages."""

import json
import sys
from pathlib import Path

import pytest

from uavplan.mapping.world_file import parse_world
from uavplan.pipeline.bundled_worlds import paper_world_files
from uavplan.pipeline.cli import main

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "data" / "worlds" / "paper19_to_19000_19000.json"


def test_plan_json_has_the_documented_keys(capsys):
    assert main(["plan", str(PAPER), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("path", "length_m", "min_clearance_m", "flight_time_s", "plan_seconds", "vertices", "edges_tested"):
        assert key in out
    assert out["path"][0] == [10.0, 50.0] and out["path"][-1] == [19000.0, 19000.0]
    # the path judged by GEOS against the world as parsed, not by the planner's own number
    import shapely

    m = parse_world(json.loads(PAPER.read_text()), str(PAPER)).obstacle_map
    line = shapely.LineString(out["path"])
    geos = min(
        line.distance(g)
        for g in [shapely.LineString([s[:2], s[2:]]) for s in m.segments()] + list(m.obstacle_geometries())
    )
    assert geos >= 10.0 * (1 - 1e-9) and out["min_clearance_m"] == pytest.approx(geos, abs=1e-6)
    assert out["length_m"] == pytest.approx(line.length, rel=1e-12)
    assert out["flight_time_s"] == pytest.approx(out["length_m"] / 7.0)


def test_plan_overrides_and_plot(tmp_path, capsys):
    png = tmp_path / "plan.png"
    assert main(["plan", str(PAPER), "--rho", "8", "--speed", "9", "--algorithm", "astar", "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert "rho = 8 m" in text and "at 9 m/s" in text and "astar" in text
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_bad_input_exits_2_naming_the_field(tmp_path, capsys):
    world = json.loads(PAPER.read_text())
    world["rectangles"][2]["width"] = 0
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(world))
    assert main(["plan", str(f)]) == 2
    err = capsys.readouterr().err
    assert "bad.json: rectangles[2].width: must be > 0, got 0" in err


def test_start_too_close_exits_3(tmp_path, capsys):
    world = json.loads(PAPER.read_text())
    world["start"] = [5.0, 50.0]  # 5 m from the west edge of the area
    f = tmp_path / "close.json"
    f.write_text(json.dumps(world))
    assert main(["plan", str(f)]) == 3
    assert "start (5.000, 50.000) is 5.000 m from boundary" in capsys.readouterr().err


def test_no_path_exits_3(tmp_path, capsys):
    world = {
        "rho": 5,
        "start": [-200, 0],
        "goal": [0, 0],
        "rectangles": [{"center": [0, y], "width": 100, "length": 10} for y in (-45, 45)]
        + [{"center": [x, 0], "width": 10, "length": 100} for x in (-45, 45)],
    }
    f = tmp_path / "enclosed.json"
    f.write_text(json.dumps(world))
    assert main(["plan", str(f)]) == 3
    assert "the goal is enclosed" in capsys.readouterr().err


def test_bundled_worlds_match_their_generator():
    for name, world in paper_world_files().items():
        on_disk = json.loads((ROOT / "data" / "worlds" / name).read_text())
        assert parse_world(on_disk) == parse_world(json.loads(json.dumps(world))), name


@pytest.mark.parametrize(
    "args, message",
    [
        (["plan", str(PAPER), "--geojson", "x.geojson", "--start", "1,1", "--goal", "2,2"], "not both"),
        (["plan", str(PAPER), "--start", "1,1"], "--start and --goal go with --geojson"),
        (["plan"], "give a WORLD.json file or --geojson FILE"),
    ],
)
def test_plan_argument_mistakes_exit_2(args, message, capsys):
    assert main(args) == 2
    assert message in capsys.readouterr().err


def test_mission_outputs_are_checked_before_the_work(tmp_path, capsys):
    """Bad output paths are exit 2 at once, naming the flag; nothing is written half."""
    from uavplan.pipeline.cli import main

    scenario = tmp_path / "s.json"
    scenario.write_text("{}")
    as_file = tmp_path / "file"
    as_file.write_text("x")
    cases = [
        (["mission", "--plot", str(as_file / "m.png"), "--log", str(tmp_path / "a.mcap")], "--plot"),
        (["mission", "--plot", str(tmp_path), "--log", str(tmp_path / "b.mcap")], "--plot"),
        (["mission", "--scenario", str(scenario), "--log", str(scenario), "--force"], "is the scenario file"),
        (["mission", "--log", str(as_file)], "--force"),
    ]
    for argv, message in cases:
        assert main(argv) == 2
        assert message in capsys.readouterr().err
    assert as_file.read_text() == "x" and scenario.read_text() == "{}"
    assert not (tmp_path / "a.mcap").exists() and not (tmp_path / "b.mcap").exists()


def test_log_and_replay_refuse_what_is_not_mcap(tmp_path, capsys):
    from uavplan.pipeline.cli import main

    f = tmp_path / "x.mcap"
    f.write_text('{"not": "mcap"}')
    assert main(["log", str(f)]) == 2 and "not an MCAP file" in capsys.readouterr().err
    assert main(["replay", str(f)]) == 2 and "not an MCAP file" in capsys.readouterr().err


def test_plan_defaults_to_astar_with_dijkstras_length(capsys):
    """A* is the default of uavplan plan; the paper's Dijkstra stays one flag away, same length."""
    import json

    from uavplan.pipeline.cli import main

    world = str(ROOT / "data" / "worlds" / "paper19_to_19000_19000.json")
    assert main(["plan", world, "--json"]) == 0
    default = json.loads(capsys.readouterr().out)
    assert main(["plan", world, "--json", "--algorithm", "dijkstra"]) == 0
    paper = json.loads(capsys.readouterr().out)
    assert default["algorithm"] == "astar" and paper["algorithm"] == "dijkstra"
    assert abs(default["length_m"] - paper["length_m"]) <= 1e-6 * paper["length_m"]


def test_mission_and_bench_counts_must_be_positive(tmp_path, capsys):
    from uavplan.pipeline.cli import main

    assert main(["mission", "--max-iterations", "0", "--log", str(tmp_path / "m.mcap")]) == 2
    assert "--max-iterations: must be >= 1, got 0" in capsys.readouterr().err
    assert main(["bench", "missions", "--workers", "0"]) == 2
    assert "--workers: must be >= 1, got 0" in capsys.readouterr().err
    assert not (tmp_path / "m.mcap").exists()


def test_plan_method_exact_json_and_plot(tmp_path, capsys):
    import shapely

    png = tmp_path / "exact.png"
    assert main(["plan", str(PAPER), "--method", "exact", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("method", "path", "length_m", "polyline_length_m", "chord_error_m", "min_clearance_m", "arcs"):
        assert key in out
    assert out["method"] == "exact" and out["arcs"] and out["path"][0] == [10.0, 50.0]
    m = parse_world(json.loads(PAPER.read_text()), str(PAPER)).obstacle_map
    line = shapely.LineString(out["path"])
    assert min(line.distance(g) for g in m.obstacle_geometries()) >= 10.0 * (1 - 1e-9)
    assert out["polyline_length_m"] == pytest.approx(line.length, rel=1e-12) and out["length_m"] <= line.length
    assert main(["plan", str(PAPER), "--json"]) == 0
    paper = json.loads(capsys.readouterr().out)
    assert out["length_m"] <= paper["length_m"]  # never longer than the paper's method
    assert main(["plan", str(PAPER), "--method", "exact", "--plot", str(png)]) == 0
    assert "exact path:" in capsys.readouterr().out and png.read_bytes()[:4] == b"\x89PNG"


def test_bench_bracket_without_its_peer_exits_2_and_says_how_to_install_it(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "extremitypathfinder", None)  # as on a machine without it
    assert main(["bench", "plan", "--sizes", "10", "--bracket"]) == 2
    assert (
        "--peers and --bracket need extremitypathfinder: pip install --no-deps extremitypathfinder"
        in capsys.readouterr().out
    )


def test_bench_counts_are_checked(capsys):
    assert main(["bench", "plan", "--polygon-sides", "500,x"]) == 2
    assert "--polygon-sides: expected whole numbers" in capsys.readouterr().err
    assert main(["bench", "plan", "--tiny", "0"]) == 2
    assert "--tiny: each must be >= 1, got 0" in capsys.readouterr().err
    assert main(["bench", "plan", "--growth", "-3"]) == 2
    assert "--growth: each must be >= 1, got -3" in capsys.readouterr().err
    assert main(["bench", "plan", "--sizes", "10", "--plot", "/proc/growth.png"]) == 2  # before any work
    assert "--plot" in capsys.readouterr().err
    assert main(["bench", "mission", "--growth", "2,x"]) == 2
    assert "--growth: expected whole numbers" in capsys.readouterr().err
    assert main(["bench", "mission", "--growth", "2", "--seeds", "0"]) == 2
    assert "--seeds: must be >= 1, got 0" in capsys.readouterr().err
    assert main(["bench", "mission", "--plot", "m.png"]) == 2  # no --growth to draw
    assert "--plot: draws the --growth runs" in capsys.readouterr().err
    assert main(["bench", "mission", "--growth", "2", "--plot", "/proc/m.png"]) == 2  # before any work
    assert "--plot" in capsys.readouterr().err


def test_the_growth_plot_draws_each_family_with_its_exponent(tmp_path, monkeypatch):
    import matplotlib.axes

    from uavplan.pipeline.bench.families import growth_png

    rows = [
        {"family": f, "shape": s, "size": n, "astar_s": 1e-3 * n**k, "peak_mb": 400 + n / 100, "baseline_mb": 400.0}
        for f, s, k in (("random", "rectangles", 1.0), ("tiny", "squares", 1.5))
        for n in (100, 1000, 10000)
    ]
    drawn = []
    real = matplotlib.axes.Axes.loglog
    monkeypatch.setattr(matplotlib.axes.Axes, "loglog", lambda ax, *a, **kw: drawn.append(kw) or real(ax, *a, **kw))
    growth_png(rows, tmp_path / "g.png")
    assert (tmp_path / "g.png").read_bytes()[:4] == b"\x89PNG"
    labels = [d["label"] for d in drawn]
    assert "random rectangles (k = 1.00)" in labels and "tiny squares (k = 1.50)" in labels


def test_python_dash_m_uavplan_is_the_command():
    """``python -m uavplan`` runs the same command line (for a Python whose scripts folder is
    not on the PATH): its help names the subcommands, and bad input exits 2 as the command does."""
    import subprocess

    ok = subprocess.run([sys.executable, "-m", "uavplan", "--help"], capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0 and "mission" in ok.stdout and "replay" in ok.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "uavplan", "plan", "no-such-file.json"], capture_output=True, text=True, timeout=120
    )
    assert bad.returncode == 2 and "no-such-file.json" in bad.stderr
