"""The mission sweep's safety columns: the planned paths' clearance to the true buildings, and
the groups that count a path planned within rho (``pipeline.bench.missions``)."""

import numpy as np

from uavplan.mapping.scenario import parse_scenario
from uavplan.mapping.scenes import families as fam
from uavplan.pipeline.bench.missions import planned_clearance_m, summarise


def _least_distance(path: np.ndarray, outlines: list[np.ndarray]) -> float:
    """Plain numpy: the path sampled every centimetre against every outline side."""
    pts = np.concatenate(
        [np.linspace(a, b, int(np.ceil(np.linalg.norm(b - a) / 0.01)) + 1) for a, b in zip(path[:-1], path[1:])]
    )
    best = np.inf
    for ring in outlines:
        a, b = ring, np.roll(ring, -1, axis=0)
        ab = b - a
        t = np.clip(np.einsum("pkd,kd->pk", pts[:, None, :] - a[None], ab) / np.einsum("kd,kd->k", ab, ab), 0, 1)
        near = a[None] + t[..., None] * ab[None]
        best = min(best, float(np.hypot(*(pts[:, None, :] - near).transpose(2, 0, 1)).min()))
    return best


def test_the_planned_clearance_is_the_least_distance_of_any_planned_path_to_a_tall_wall():
    raw = fam.long_wall(3)
    s = parse_scenario(raw, raw["name"])
    outlines = [b.outline() for b in s.world.buildings if b.height >= s.altitude]
    centre = np.mean(np.concatenate(outlines), axis=0)
    rng = np.random.default_rng(5)
    paths: list[np.ndarray] = []
    while len(paths) < 3:  # paths that pass the wall by (one that crosses it is 0 both ways)
        p = centre + rng.uniform(-80, 80, (3, 2))
        if _least_distance(p, outlines) > 1.0:
            paths.append(p)
    far = [np.array([[1e4, 1e4], [1e4 + 5, 1e4]])]  # a path far off does not hide the near ones
    got = planned_clearance_m(s, [p.tolist() for p in paths + far])
    want = min(_least_distance(p, outlines) for p in paths)
    assert abs(got - want) < 0.02, (got, want)
    assert planned_clearance_m(s, []) is None
    # a leg that begins with an escape is measured from the escape's end: with the nearest
    # path's first stretch taken as the way out, the clearance is that of the rest
    k = min(range(len(paths)), key=lambda j: _least_distance(paths[j], outlines))
    rest = [p[1:] if j == k else p for j, p in enumerate(paths)]
    got = planned_clearance_m(s, [p.tolist() for p in paths + far], escaped=[k])
    assert abs(got - min(_least_distance(p, outlines) for p in rest)) < 0.02


def test_a_path_planned_within_rho_is_counted_and_fails_the_sweep_figures():
    row = {
        "variant": "free-space",
        "ratio": None,
        "label": "way",
        "expected": ["reached"],
        "outcome": "reached",
        "min_clearance_m": 9.6,
        "path_min_clearance_m": 9.9,
        "rho": 10.0,
        "iterations": 1,
        "distance_m": 1.0,
        "plan_s": 0.0,
        "wall_s": 0.0,
        "energy_used_j": 80.0,
        "battery_j": 400000.0,
    }
    ok = {**row, "path_min_clearance_m": 10.0}
    s = summarise([row, ok], "variant")["free-space"]
    assert s["paths_within_rho"] == 1 and s["contacts"] == 0 and s["overdrawn"] == 0
    assert s["least_path_clearance_m"] == 9.9 and s["least_clearance_m"] == 9.6


def test_a_mission_that_flew_more_energy_than_its_battery_is_counted():
    row = {
        "variant": "bug1",
        "ratio": None,
        "label": "way",
        "expected": ["reached", "energy"],
        "outcome": "energy",
        "min_clearance_m": 10.5,
        "path_min_clearance_m": 10.5,
        "rho": 10.0,
        "iterations": 3,
        "distance_m": 5001.0,
        "plan_s": 0.0,
        "wall_s": 0.0,
        "energy_used_j": 400080.0,
        "battery_j": 400000.0,
    }
    full = {**row, "energy_used_j": 400000.0}
    error = {**row, "outcome": "error", "battery_j": None, "energy_used_j": 0.0}
    assert summarise([row, full, error], "variant")["bug1"]["overdrawn"] == 1


def test_the_noise_model_flag_sets_every_scenes_model_and_the_summary_says_the_least_flown(tmp_path, capsys):
    """``bench missions --noise-model gauss-markov``: every row was flown under that model (the
    families' own is independent), and the summary gives the least flown clearance beyond rho,
    the same as the rows' own least."""
    import json

    from uavplan.pipeline.cli import main

    argv = ["bench", "missions", "--families", "gap", "--count", "2", "--quick", "--strategy", "free-space"]
    main([*argv, "--noise-model", "gauss-markov", "--out", str(tmp_path / "gm")])
    rows = json.loads((tmp_path / "gm" / "missions.json").read_text())["rows"]
    assert [r["noise_model"] for r in rows] == ["gauss-markov", "gauss-markov"]
    least = min(r["min_clearance_m"] - r["rho"] for r in rows if r["min_clearance_m"] is not None)
    assert f"free-space: least flown clearance {least:+.2f} m beyond rho" in capsys.readouterr().out
    main([*argv, "--out", str(tmp_path / "own")])
    rows = json.loads((tmp_path / "own" / "missions.json").read_text())["rows"]
    assert [r["noise_model"] for r in rows] == ["independent", "independent"]
