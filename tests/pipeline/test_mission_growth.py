"""``uavplan bench mission --growth``: mission wall time against the buildings in view."""

import json

from uavplan.mapping.scenes.synthetic_worlds import town_scenario
from uavplan.pipeline.cli import main


def test_mission_growth_counts_more_buildings_in_view_in_denser_towns(tmp_path, capsys):
    out, png = tmp_path / "g.json", tmp_path / "g.png"
    argv = ["bench", "mission", "--growth", "1,4", "--seeds", "1", "--json", str(out), "--plot", str(png)]
    assert main(argv) == 0
    data = json.loads(out.read_text())
    sparse, dense = sorted(data["rows"], key=lambda r: r["per_block"])
    for row in (sparse, dense):  # the town the row names, counted here
        raw = town_scenario(row["seed"], buildings_per_block=(row["per_block"], row["per_block"] + 1))
        assert row["buildings"] == len(raw["buildings"])
        assert row["iterations"] >= 1 and row["per_iteration_s"] > 0
    assert dense["in_view"] > sparse["in_view"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "growth: time per iteration" in capsys.readouterr().out
