"""``uavplan bench registration``: what aligning a capture's wall points to walls already seen
would bound (``mission.registration``), against today's absolute pose margin, at the judging
poses of every bundled scenario (issue 32; docs/navigation.md, "The band: what no sensor with
these margins can decide").

Each capture is rendered at the true pose, so its evidence sits where the walls are up to the
points' own errors (range and pixel: ``perception.evidence.own_error_m``). A pose error of up to
3 sigma (GNSS shift, heading turn, drawn from ``--seed``) is then applied to the points, and the
alignment to the true walls (an exact map: the best case for registration) must take it back.
Reported per capture: the bound on any point within the evidence's reach, the absolute margin
today's capture keeps there (3 sigma of GNSS plus the heading's at that reach), and the error the
alignment actually left (must stay within the bound). Exit 1 if it ever does not.
"""

from __future__ import annotations

import math
import statistics
import zlib

import numpy as np

from uavplan.mission.registration import align_to_walls
from uavplan.perception.camera import Camera
from uavplan.perception.evidence import capture_evidence, own_error_m, pose_margins
from uavplan.perception.extract import ExtractionSettings
from uavplan.perception.judge import judge_poses
from uavplan.perception.synthetic import capture
from uavplan.pipeline.files import bundled, load_scenario, write_json
from uavplan.pipeline.progress import progress

OWN_ERROR_MAX_M = 1.0  # evidence less certain than this (m, without the pose) is left out
MIN_POINTS = 10
DISTANCES_M = (15.0, 30.0, 60.0)  # where the bound is compared with today's margin (m from the pose)


def _tall_walls(scenario) -> np.ndarray:
    """The sides (S, 4) of the buildings taller than the flight altitude (m): what evidence marks."""
    tall = [
        np.asarray(b.to_shapely().exterior.coords)[:-1]
        for b in scenario.world.buildings
        if b.height > scenario.altitude
    ]
    return np.vstack([np.column_stack([r, np.roll(r, -1, axis=0)]) for r in tall]) if tall else np.zeros((0, 4))


def _turned(points: np.ndarray, centre, shift, turn: float) -> np.ndarray:
    """The pose error applied: ``points`` turned by ``turn`` (rad) about ``centre``, then shifted
    (m). Written apart from ``mission.registration``'s own transform on purpose: the bench is that
    module's oracle, and a sign wrong in one would otherwise cancel in the other."""
    c, s = math.cos(turn), math.sin(turn)
    rel = points - centre
    return np.asarray(centre) + np.column_stack([c * rel[:, 0] - s * rel[:, 1], s * rel[:, 0] + c * rel[:, 1]]) + shift


def registration_rows(files, seed: int = 1) -> list[dict]:
    """One row per bundled scenario and judging pose (``module docstring``).

    Parameters
    ----------
    files : sequence of Path
        The scenario files.
    seed : int
        Draws the pose error applied to each capture (with the scenario's name and the pose's
        index: a capture's row does not depend on which other files are given).

    Returns
    -------
    list of dict
        ``scenario``, ``at``, ``points``, ``matched``, ``reach_m``, ``bound_m``, ``shift_bound_m``,
        ``turn_bound_at_reach_m``, ``absolute_margin_m``, ``error_m`` (None where no alignment is
        bounded: too few points, walls of one direction, a turn too loosely held).
    """
    rows = []
    for path in progress(files, desc="registration", unit="scenario"):
        sc = load_scenario(str(path))
        cam, settings = Camera.of_settings(sc.camera), ExtractionSettings.for_noise(sc.noise)
        gnss, heading = pose_margins(settings)
        walls = _tall_walls(sc)
        poses = judge_poses([b.to_shapely() for b in sc.world.buildings], sc.start, sc.target)
        for k, xy in enumerate(poses):
            rng = np.random.default_rng([seed, zlib.crc32(path.name.encode()), k])  # a capture's own draw
            photos = capture(sc.world, xy, sc.altitude, cam, sc.camera.photos, seed=sc.seed, max_range=sc.horizon + 50)
            ev = capture_evidence(photos, cam, settings, sc.horizon)
            eps = own_error_m(ev, xy, settings) if len(ev) else np.zeros(0)
            keep = eps < OWN_ERROR_MAX_M
            row = {"scenario": path.name, "at": [round(xy[0], 1), round(xy[1], 1)], "points": int(keep.sum())}
            shift = rng.uniform(-1.0, 1.0, 2) * gnss / math.sqrt(2)  # within 3 sigma, both axes together
            turn = float(rng.uniform(-1.0, 1.0)) * heading
            if keep.sum() < MIN_POINTS or len(walls) == 0:
                rows.append({**row, "matched": 0, "bound_m": None, "error_m": None})
                continue
            truth = ev[keep, :2]
            reach = float(np.hypot(*(truth - xy).T).max())
            seen = _turned(truth, xy, shift, turn)
            found = align_to_walls(seen, eps[keep], walls, (float(xy[0]), float(xy[1])), reach, gnss, heading)
            row.update(reach_m=reach, absolute_margin_m=gnss + reach * heading)
            if found is None:
                rows.append({**row, "matched": 0, "bound_m": None, "error_m": None})
                continue
            error = float(np.hypot(*(found.apply(seen) - truth).T).max())
            rows.append(
                {
                    **row,
                    "matched": found.matched,
                    "bound_m": found.bound_m,
                    "shift_bound_m": found.shift_bound_m,
                    "turn_bound_at_reach_m": found.turn_bound_rad * reach,
                    # at a distance d: the shift's worst error plus the turn's at d (a chord of
                    # at most Theta d), beside today's 3 sigma of GNSS plus the heading's at d
                    "bound_at_m": [
                        [d, found.shift_bound_m + found.turn_bound_rad * d, gnss + d * heading] for d in DISTANCES_M
                    ],
                    "own_error_median_m": float(np.median(eps[keep])),
                    "error_m": error,
                }
            )
    return rows


def run_registration_bench(seed: int = 1, json_out: str | None = None) -> int:
    """``uavplan bench registration``: the table, and exit 1 if an alignment left more error than
    its bound.

    Parameters
    ----------
    seed : int
        Draws the pose errors.
    json_out : str or Path, optional
        Where to write the rows as JSON.

    Returns
    -------
    int
        0 when every bound held.
    """
    rows = registration_rows(sorted(bundled("scenarios").glob("*.json")), seed)
    bounded = [r for r in rows if r["bound_m"] is not None]
    print(
        f"{'scenario':22s} {'at':>16s} {'points':>6s} {'matched':>7s} "
        f"{'reach':>6s} {'bound':>6s} {'today':>6s} {'error':>6s}"
    )
    for r in rows:
        cells = [
            f"{r[k]:6.2f}" if r.get(k) is not None else "     -"
            for k in ("reach_m", "bound_m", "absolute_margin_m", "error_m")
        ]
        print(f"{r['scenario']:22s} {str(tuple(r['at'])):>16s} {r['points']:6d} {r['matched']:7d} " + " ".join(cells))
    broken = [r for r in bounded if r["error_m"] > r["bound_m"] + 1e-9]
    if bounded:
        ratio = statistics.median(r["bound_m"] / r["absolute_margin_m"] for r in bounded)
        print(
            f"{len(bounded)} of {len(rows)} captures aligned with a bound: bound median "
            f"{statistics.median(r['bound_m'] for r in bounded):.2f} m against today's absolute margin "
            f"{statistics.median(r['absolute_margin_m'] for r in bounded):.2f} m at the same reach "
            f"(median ratio {ratio:.2f}); error left at most {max(r['error_m'] / r['bound_m'] for r in bounded):.2f} "
            f"of the bound; {len(broken)} bounds broken"
        )
        at = "; ".join(
            f"{d:.0f} m: {statistics.median(r['bound_at_m'][k][1] for r in bounded):.2f} against "
            f"{statistics.median(r['bound_at_m'][k][2] for r in bounded):.2f} m"
            for k, d in enumerate(DISTANCES_M)
        )
        print(f"bound median at {at}")
    else:
        print(f"no capture of {len(rows)} aligned with a bound")
    if json_out:
        write_json(json_out, {"seed": seed, "rows": rows})
    return 1 if broken else 0
