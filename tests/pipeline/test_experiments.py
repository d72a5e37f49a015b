"""The flight experiments in their quick size: files written, numbers sane, claims checked."""

import json

from pipeline.cli import main


def test_flight_experiments_quick(tmp_path, capsys):
    assert main(["experiments", "all", "--quick", "--out", str(tmp_path)]) == 0
    for name in ("fig12_error_vs_time.png", "fig11_turn_zoom.png", "fig14_error_vs_time.png", "turns_grid.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
    fig12 = json.loads((tmp_path / "fig12.json").read_text())
    assert [r["turn_deg"] for r in fig12["rows"]] == [0, 30, 45, 60, 75]
    for r in fig12["rows"]:
        assert abs(r["measured_turn_deg"] - r["turn_deg"]) < 1e-6  # the world turns where it should
        assert r["path_min_clearance_m"] >= 10.0 * (1 - 1e-9) and not r["collision"]
    assert fig12["error_grows_with_angle"] and fig12["all_within_rho"]
    fig14 = json.loads((tmp_path / "fig14.json").read_text())
    assert fig14["error_grows_with_speed"] and fig14["all_within_rho"]
    turns = json.loads((tmp_path / "turns.json").read_text())
    assert turns["cells_breaking_rho"] > 0 and turns["profile_within_e_max"]
    assert turns["worst_profile_error_m"] <= turns["e_max_m"]
    assert "profile worst" in capsys.readouterr().out
