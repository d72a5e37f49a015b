"""Output files: never an input, never two outputs in one file, written whole or not at all.

The judge is the file system: what each name holds afterwards (bytes compared with what was
there before), which names exist in the folder, and the exit code with the flag named."""

import json
import os
import shutil
from pathlib import Path

import pytest

from uavplan.mapping.errors import InputError
from uavplan.pipeline.cli import main
from uavplan.pipeline.files import Outputs

ROOT = Path(__file__).resolve().parents[2]
WORLD = ROOT / "data" / "worlds" / "paper19_to_5000_5000.json"
ORIGIN = ["--origin", "2.35,48.85"]


@pytest.fixture
def world(tmp_path) -> Path:
    copy = tmp_path / "world.json"
    shutil.copyfile(WORLD, copy)
    return copy


def names(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir()}


@pytest.mark.parametrize("flag", ["--export-plan", "--export-waypoints", "--export-geojson", "--plot"])
@pytest.mark.parametrize("how", ["itself", "symbolic link", "hard link"])
def test_an_output_naming_the_input_is_refused_and_the_input_kept(world, tmp_path, capsys, flag, how):
    before = world.read_bytes()
    name = {"--plot": "w.png", "--export-plan": "w.plan", "--export-waypoints": "w.waypoints"}.get(flag, "w.json")
    out = world if how == "itself" else tmp_path / name
    if how == "symbolic link":
        out.symlink_to(world)
    elif how == "hard link":
        os.link(world, out)
    if how == "itself" and flag == "--plot":
        out = world.with_suffix(".png")  # a plot must end in .png: the same file by a second name
        os.link(world, out)
    assert main(["plan", str(world), *ORIGIN, flag, str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{flag}: " + ("is a symbolic link" if how == "symbolic link" else "is the world file") in err, err
    assert world.read_bytes() == before


def test_a_geojson_map_is_no_output_of_its_own_plan(tmp_path, capsys):
    town = tmp_path / "town.geojson"
    shutil.copyfile(ROOT / "data" / "maps" / "kotka_karhula_buildings.geojson", town)
    before = town.read_bytes()
    start, goal = "26.9265,60.5195", "26.9300,60.5205"
    assert main(["plan", "--geojson", str(town), "--start", start, "--goal", goal, "--export-geojson", str(town)]) == 2
    assert "is the --geojson map" in capsys.readouterr().err and town.read_bytes() == before


def test_two_outputs_naming_one_file_are_refused_before_any_work(world, tmp_path, capsys):
    one = tmp_path / "out.json"
    alias = tmp_path / "alias.json"
    alias.symlink_to(one)  # dangling until one exists: the same file by its path
    for second, said in ((one, "is also --export-plan's file"), (alias, "is a symbolic link (to")):
        assert main(["plan", str(world), *ORIGIN, "--export-plan", str(one), "--export-geojson", str(second)]) == 2
        assert said in capsys.readouterr().err
    other = tmp_path / "sub" / ".." / "out.json"  # one file by two spellings of its path
    assert main(["plan", str(world), *ORIGIN, "--export-plan", str(one), "--export-geojson", str(other)]) == 2
    assert "is also --export-plan's file" in capsys.readouterr().err
    assert names(tmp_path) - {"sub"} == {"world.json", "alias.json"}


def test_a_scenarios_geojson_is_no_output_of_its_mission(tmp_path, capsys):
    town = tmp_path / "town.geojson"
    shutil.copyfile(ROOT / "data" / "maps" / "kotka_karhula_buildings.geojson", town)
    scenario = tmp_path / "s.json"
    scenario.write_text(json.dumps({"geojson": "town.geojson", "origin": {"lon": 26.93, "lat": 60.52}}))
    before = town.read_bytes()
    for flag in ("--export-geojson", "--log"):
        argv = ["mission", "--scenario", str(scenario), flag, str(town), "--force"]
        assert main(argv if flag == "--log" else [*argv, "--log", str(tmp_path / "m.mcap")]) == 2
        assert "is the scenario's geojson map" in capsys.readouterr().err
    assert town.read_bytes() == before and not (tmp_path / "m.mcap").exists()


def test_exports_replace_an_old_file_whole_and_leave_nothing_beside_it(world, tmp_path):
    plan = tmp_path / "route.plan"
    plan.write_text("old")
    assert main(["plan", str(world), *ORIGIN, "--export-plan", str(plan), "--plot", str(tmp_path / "p.png")]) == 0
    assert json.loads(plan.read_text())["fileType"] == "Plan"
    assert (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert names(tmp_path) == {"world.json", "route.plan", "p.png"}  # no partial file left


def test_a_failed_write_keeps_the_old_file_and_leaves_no_partial(tmp_path):
    out = tmp_path / "x.json"
    out.write_text("old")
    outputs = Outputs({"--export-geojson": out})

    def half(p: Path) -> None:
        p.write_text('{"half": ')
        raise OSError(28, "No space left on device")

    with pytest.raises(InputError, match="No space left on device"):
        outputs.write("--export-geojson", half)
    assert out.read_text() == "old" and names(tmp_path) == {"x.json"}


def test_a_file_that_appeared_meanwhile_is_kept_and_the_output_left_beside_it(tmp_path):
    out = tmp_path / "x.json"
    outputs = Outputs({"--export-geojson": out})
    out.write_text("another process's")  # after the check, before the write
    with pytest.raises(InputError, match="appeared while this command ran") as e:
        outputs.write_json("--export-geojson", {"mine": 1})
    assert out.read_text() == "another process's"
    partial = [p for p in tmp_path.iterdir() if p.name != "x.json"]
    assert len(partial) == 1 and str(partial[0]) in str(e.value)
    assert json.loads(partial[0].read_text()) == {"mine": 1}


def test_a_symbolic_link_at_an_output_is_never_followed(world, tmp_path, capsys):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    victim = elsewhere / "keep.plan"
    victim.write_text("keep")
    for target in (victim, elsewhere / "missing.plan"):
        link = tmp_path / "out.plan"
        link.unlink(missing_ok=True)
        link.symlink_to(target)
        assert main(["plan", str(world), *ORIGIN, "--export-plan", str(link)]) == 2
        assert "--export-plan: is a symbolic link" in capsys.readouterr().err
    assert victim.read_text() == "keep" and names(elsewhere) == {"keep.plan"}
