"""Files no project writes, read as a user might hand them over: exit 2 naming the problem,
never a RecursionError, OverflowError or GEOSException traceback."""

import json
from pathlib import Path

import pytest

from uavplan.pipeline.cli import main

ROOT = Path(__file__).resolve().parents[2]
PAPER = json.loads((ROOT / "data" / "worlds" / "paper19_to_5000_5000.json").read_text())


def world_with(tmp_path, text: str) -> Path:
    f = tmp_path / "w.json"
    f.write_text(text)
    return f


DEEP = "[" * 100_000 + "]" * 100_000
DIGITS = '{"rho": 1' + "0" * 5000 + "}"
WIDE = json.dumps({**PAPER, "rectangles": [{**PAPER["rectangles"][0], "width": int("9" * 400)}]})
HUGE_FLOAT = json.dumps(PAPER).replace('"rho": 10.0', '"rho": 1' + "0" * 400 + ".0", 1)


@pytest.mark.parametrize(
    "command, text, message",
    [
        ("plan", DEEP, "w.json: nested deeper than any project file"),
        ("mission", DEEP, "w.json: nested deeper than any project file"),
        ("plan", DIGITS, "w.json: not readable as JSON: Exceeds the limit"),
        ("mission", DIGITS, "w.json: not readable as JSON: Exceeds the limit"),
        ("plan", WIDE, "w.json: rectangles[0].width: beyond the range of a float (about 10^400)"),
        ("plan", HUGE_FLOAT, "w.json: rho: must be finite"),
    ],
    ids=["deep-plan", "deep-mission", "digits-plan", "digits-mission", "wide-int", "huge-float"],
)
def test_unreadable_numbers_and_depth_exit_2(tmp_path, capsys, command, text, message):
    f = world_with(tmp_path, text)
    argv = (
        ["plan", str(f)] if command == "plan" else ["mission", "--scenario", str(f), "--log", str(tmp_path / "m.mcap")]
    )
    assert main(argv) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "m.mcap").exists()


def test_a_geojson_latitude_of_200_exits_2_naming_the_feature(tmp_path, capsys):
    ring = [[24.94, 60.17], [24.941, 200.0], [24.942, 60.17], [24.94, 60.17]]
    fc = {
        "type": "FeatureCollection",
        "features": [
            {"type": "Feature", "id": "way/7", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [ring]}}
        ],
    }
    f = tmp_path / "lat.geojson"
    f.write_text(json.dumps(fc))
    assert main(["plan", "--geojson", str(f), "--start", "24.94,60.17", "--goal", "24.945,60.171"]) == 2
    err = capsys.readouterr().err
    assert "features[0] (way/7).geometry: coordinate [24.941, 200] is not WGS84 lon/lat" in err
