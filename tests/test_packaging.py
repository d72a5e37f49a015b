"""The distribution installs one import name, ``uavplan``, with every module and every bundled
data file of the work tree (a wheel built here, read as a zip: no install, no network)."""

import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PARTS = ("pipeline", "perception", "mapping", "planning", "mission")


def _tracked(folder: str) -> list[Path]:
    """Files git tracks under ``folder`` (what a clean clone has), caches aside."""
    out = subprocess.run(["git", "ls-files", folder], cwd=ROOT, capture_output=True, text=True, check=True)
    return [ROOT / line for line in out.stdout.splitlines() if line]


def test_every_folder_with_an_init_is_a_listed_package():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    on_disk = (
        {"uavplan", "uavplan.data"}
        | {f"uavplan.data.{d.name}" for d in (ROOT / "data").iterdir() if d.is_dir() and d.name != "__pycache__"}
        | {
            "uavplan." + ".".join(p.parent.relative_to(ROOT).parts)
            for part in PARTS
            for p in (ROOT / part).rglob("__init__.py")
        }
    )
    assert listed == on_disk
    assert config["package-dir"] == {"uavplan": "uavplan", "uavplan.data": "data", **{f"uavplan.{p}": p for p in PARTS}}


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> zipfile.ZipFile:
    out = tmp_path_factory.mktemp("wheel")
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(out), str(ROOT)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert build.returncode == 0, build.stderr
    (path,) = out.glob("uavplan-*.whl")
    return zipfile.ZipFile(path)


def test_the_wheel_has_one_top_level_name(wheel):
    tops = {n.split("/")[0] for n in wheel.namelist()}
    assert {t for t in tops if not t.endswith(".dist-info")} == {"uavplan"}


def test_the_wheel_carries_every_module_and_data_file(wheel):
    names = set(wheel.namelist())
    expected = {f"uavplan/{p.relative_to(ROOT)}" for part in PARTS for p in _tracked(part) if p.suffix == ".py"}
    expected |= {f"uavplan/data/{p.relative_to(ROOT / 'data')}" for p in _tracked("data")}
    expected |= {f"uavplan/{p.relative_to(ROOT / 'uavplan')}" for p in _tracked("uavplan")}
    assert len(expected) > 150
    assert not sorted(expected - names)


def test_the_entry_point_names_the_installed_cli(wheel):
    (entry,) = [n for n in wheel.namelist() if n.endswith("entry_points.txt")]
    assert "uavplan = uavplan.pipeline.cli:main" in wheel.read(entry).decode()
