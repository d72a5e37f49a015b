"""Scenario files: the bundled towns load; bad ones name the file and the field."""

import copy
import json
from pathlib import Path

import pytest

from tests.helpers import with_changes
from uavplan.mapping import InputError
from uavplan.mapping.scenario import parse_scenario
from uavplan.pipeline.bundled_worlds import scenario_files
from uavplan.pipeline.cli import main

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = json.loads((ROOT / "data" / "scenarios" / "default_town.json").read_text())


def test_bundled_scenarios_load_and_match_their_generator():
    for name, content in scenario_files().items():
        on_disk = json.loads((ROOT / "data" / "scenarios" / name).read_text())
        assert on_disk == json.loads(json.dumps(content)), name
        s = parse_scenario(on_disk, name)
        assert s.world.building_at(s.start) is None
        assert s.horizon == 150 and s.altitude == 15 and s.camera.photos == 8


def test_target_is_converted_with_pyproj():
    s = parse_scenario(DEFAULT)
    x, y = s.target
    assert 690 < x < 710 and abs(y) < 25  # about 700 m east, as generated


def changed(**kv):
    return with_changes(DEFAULT, **kv)


@pytest.mark.parametrize(
    "data, message",
    [
        (changed(altitude=KeyError), r"town\.json: altitude: missing"),
        (
            changed(origin={"lat": 95, "lon": 2}),
            r"origin: longitude must be in \[-180, 180\] and latitude in \(-90, 90\)",
        ),
        (changed(target={"lat": 48.0}), r"target\.lon: missing"),
        (changed(start=[50.0, 0.0]), r"start: \(50\.00, 0\.00\) m lies inside buildings\[26\]"),
        (changed(buildings=[{"center": [0, 0], "width": 5, "length": 5}]), r"buildings\[0\]\.height: missing"),
        (
            changed(buildings=[{"center": [0, 0], "width": 5, "length": 5, "height": -1}]),
            r"buildings\[0\]\.height: must be > 0",
        ),
        (changed(camera={"photos": 2}), r"camera: needs width and height >= 16 pixels and at least 3 photos"),
        (changed(camera={"width": 64.5}), r"camera\.width: must be a whole number"),
        (changed(camera={"lens": 3}), r"camera\.lens: unknown key"),
        (changed(horizon=15), r"horizon: must exceed 2 rho"),
        (changed(seed=-1), r"seed: must be a whole number in 0 \.\. 2\^63 - 1, got -1"),
        (changed(seed=2**64), r"seed: must be a whole number in 0 \.\. 2\^63 - 1, got 18446744073709551616"),
        (changed(battery=1), r"battery: unknown key"),
        (
            changed(noise={"model": "brownian"}),
            r"noise\.model: expected one of independent, gauss-markov, got 'brownian'",
        ),
        (changed(noise={"model": "gauss-markov", "gnss_tau_s": 0}), r"noise\.gnss_tau_s: must be > 0"),
    ],
)
def test_bad_scenarios_are_named(data, message):
    with pytest.raises(InputError, match=message):
        parse_scenario(data, "town.json")


def test_target_inside_a_building(tmp_path):
    d = copy.deepcopy(DEFAULT)
    b = d["buildings"][26]
    d["origin"] = {"lat": 48.8566, "lon": 2.3522}
    from uavplan.mapping.geodesy import LocalFrame

    lon, lat = LocalFrame(2.3522, 48.8566).lonlat(b["center"])
    d["target"] = {"lat": lat, "lon": lon}
    with pytest.raises(InputError, match=r"target: .* lies inside buildings\[26\]"):
        parse_scenario(d, "town.json")


def test_perceive_json_and_pose_inside(capsys, tmp_path):
    path = ROOT / "data" / "scenarios" / "town_1.json"
    assert (
        main(
            ["perceive", str(path), "--json", "--plot", str(tmp_path / "p.png"), "--save-images", str(tmp_path / "img")]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert set(out["rectangles"][0]) == {"center", "width", "length", "angle_deg"}
    assert out["horizon_m"] == 150 and out["evaluation"]["missed_obstacle_area_m2"] <= 1e-6
    ev = out["evaluation"]  # the pose-uncertainty ceiling lies inside the line-of-sight bound
    assert 0 < ev["pose_bound_over_visible"] < 1 and 0 < ev["certified_over_pose_bound"]
    assert ev["certified_over_visible"] == pytest.approx(
        ev["pose_bound_over_visible"] * ev["certified_over_pose_bound"], rel=1e-6
    )
    assert len(list((tmp_path / "img").glob("*.png"))) == 8 and (tmp_path / "p.png").exists()
    assert main(["perceive", str(ROOT / "data" / "scenarios" / "default_town.json"), "--at", "50,0"]) == 2
    assert "inside buildings[26]" in capsys.readouterr().err
    assert main(["perceive", str(path), "--at", "nan,0"]) == 2


def test_perceive_exits_1_when_obstacle_area_is_missed(tmp_path, capsys, monkeypatch):
    """A safety failure shows in the exit code, not only in the report (the judge is forced to
    report a miss: the extractor itself never misses on these scenes)."""
    import uavplan.pipeline.perceive as perceive_module

    real = perceive_module.evaluate

    def missing(*args):
        return {**real(*args), "missed_in_free_m2": 2.5}

    monkeypatch.setattr(perceive_module, "evaluate", missing)
    path = ROOT / "data" / "scenarios" / "town_1.json"
    assert main(["perceive", str(path)]) == 1
    assert "2.500 m2 of obstacle certified free" in capsys.readouterr().err
