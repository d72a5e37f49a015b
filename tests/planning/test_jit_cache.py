"""Importing the packages makes no folder and changes no environment variable; the numba
cache folder appears when a kernel is first compiled and stored."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = """
import os, sys
import cv2, numba, numpy, shapely  # their own import-time settings (cv2 sets LD_LIBRARY_PATH) are not ours
before = dict(os.environ)
import uavplan.mapping, uavplan.planning, uavplan.perception, uavplan.mission, uavplan.pipeline.cli
import uavplan.planning.interest_points.planner, uavplan.perception.extract
import uavplan.mission.flight, uavplan.mission.stages
cache = os.path.join(os.environ["XDG_CACHE_HOME"], "uavplan")
print("imported", os.path.exists(cache), dict(os.environ) == before)
from uavplan.planning.search.visibility_bound import _bins_inside
_bins_inside(0.0, 1.0, 0.01)
print("compiled", os.path.isdir(cache) and len(os.listdir(cache)) == 1)
"""


def test_the_cache_folder_is_made_on_first_compile_not_at_import(tmp_path):
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    out = subprocess.run([sys.executable, "-c", SCRIPT], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["imported", "False", "True", "compiled", "True"]


def test_an_unwritable_cache_place_still_runs(tmp_path):
    """A cache folder that cannot be made: numba falls back to its own locators (or none)."""
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["XDG_CACHE_HOME"] = str(blocked)
    code = "from uavplan.planning.search.visibility_bound import _bins_inside; print(_bins_inside(0.0, 1.0, 0.01))"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(315, 413)"  # the kernel ran (compiled, cached or not)
