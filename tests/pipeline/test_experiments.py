"""The experiments in their quick size: files written, numbers sane, claims checked; the same
runs serially, in local processes and on a Dask LocalCluster give the same rows."""

import json

import pytest

from uavplan.pipeline.cli import main
from uavplan.pipeline.experiments.paper import _obstructed_runs


def test_all_experiments_quick(tmp_path, capsys):
    assert main(["experiments", "all", "--quick", "--out", str(tmp_path)]) == 0
    pngs = (
        "fig8_success.png",
        "fig9_lengths.png",
        "fig15_time_vs_area.png",
        "fig16_time_vs_distance.png",
        "fig12_error_vs_time.png",
        "fig11_turn_zoom.png",
        "fig14_error_vs_time.png",
        "turns_grid.png",
    )
    for name in pngs:
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG", name
    fig8 = json.loads((tmp_path / "fig8.json").read_text())
    assert fig8["runs"] == 32 and fig8["solvable_runs"] > 0
    assert fig8["ours_success_on_solvable"] == 1.0  # every solvable world, path verified by GEOS
    assert 0.0 <= fig8["apf_success_on_solvable"] <= 1.0
    fig9 = json.loads((tmp_path / "fig9.json").read_text())
    never_longer = all(o <= a + 1e-6 for o, a in zip(fig9["ours_m"], fig9["apf_m"]))  # recomputed from the rows
    assert never_longer and fig9["ours_never_longer"] == never_longer
    assert len(fig9["ours_m"]) == len(fig9["apf_m"]) == len(fig9["sdd_m"]) > 0
    assert fig9["mean_ours_m"] == pytest.approx(sum(fig9["ours_m"]) / len(fig9["ours_m"]))
    assert all(s <= o + 1e-6 for s, o in zip(fig9["sdd_m"], fig9["ours_m"]))
    assert fig9["energy_ours_j"] == pytest.approx(80 * fig9["mean_ours_m"])
    fig15 = json.loads((tmp_path / "fig15.json").read_text())
    assert all(r["ours_dijkstra"]["ok"] is True for r in fig15["rows"])
    assert fig15["grid_max_over_min"] > fig15["ours_max_over_min"]  # the grid pays for area, we do not
    fig16 = json.loads((tmp_path / "fig16.json").read_text())
    assert all(r["ours_astar"]["ok"] is True for r in fig16["rows"])
    fig12 = json.loads((tmp_path / "fig12.json").read_text())
    for r in fig12["rows"]:
        assert abs(r["measured_turn_deg"] - r["turn_deg"]) < 1e-6  # the world turns where it should
        assert r["path_min_clearance_m"] >= 10.0 * (1 - 1e-9) and not r["collision"]
    fig14 = json.loads((tmp_path / "fig14.json").read_text())
    for fig, key, claim in (
        (fig12, "turn_deg", "error_grows_with_angle"),
        (fig14, "speed_mps", "error_grows_with_speed"),
    ):
        rows = sorted(fig["rows"], key=lambda r: r[key])
        near = [r["max_error_near_turn_m"] for r in rows]
        grows = all(a <= b + 1e-9 for a, b in zip(near, near[1:]))  # the claims, recomputed from the rows
        within = all(r["max_error_m"] < 10.0 and not r["collision"] and r["uav_min_clearance_m"] > 0 for r in rows)
        assert grows and within and fig[claim] == grows and fig["all_within_rho"] == within
        assert near[-1] > near[0]  # it does grow: a sharper turn, a faster flight, a larger error
        for r in rows:  # the exact method's arc, flown as its polyline: safe, and no worse at the turn
            assert not r["exact_collision"] and r["exact_path_min_clearance_m"] >= 10.0 * (1 - 1e-9)
            assert r["exact_max_error_m"] <= r["max_error_m"] + 1e-6
    turns = json.loads((tmp_path / "turns.json").read_text())
    constant = [e for row in turns["max_error_constant_m"] for e in row]
    profiled = [e for row in turns["max_error_profile_m"] for e in row]
    assert turns["cells_breaking_rho"] == sum(e >= turns["rho_m"] for e in constant) > 0
    assert turns["worst_profile_error_m"] == pytest.approx(max(profiled)) and max(profiled) <= turns["e_max_m"]
    assert turns["profile_within_e_max"] == (max(profiled) <= turns["e_max_m"])
    index = (tmp_path / "index.md").read_text()
    assert "| 8 |" in index and "| 16 |" in index
    assert "profile worst" in capsys.readouterr().out


def _strip_times(rows):
    return [{k: v for k, v in r.items() if not k.endswith("_s")} for r in rows]


def test_parallel_runs_match_serial_runs():
    serial = _obstructed_runs(16, 5, 1, None)
    local = _obstructed_runs(16, 5, 2, None)
    assert _strip_times(serial) == _strip_times(local)


def test_dask_local_cluster_runs_match():
    import distributed  # in the [test] extra

    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        on_dask = _obstructed_runs(16, 5, 1, cluster.scheduler_address)
    assert _strip_times(on_dask) == _strip_times(_obstructed_runs(16, 5, 1, None))


def test_bad_runs_argument(capsys):
    assert main(["experiments", "fig8", "--runs", "0"]) == 2
    assert "--runs: must be >= 1" in capsys.readouterr().err


def test_scheduler_without_dask_says_what_to_install(monkeypatch, capsys, tmp_path):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # as if it were not installed
    assert (
        main(["experiments", "fig8", "--runs", "16", "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path)]) == 2
    )
    assert "--scheduler: needs dask distributed: pip install 'uavplan[cluster]'" in capsys.readouterr().err
