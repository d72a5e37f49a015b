"""Flight experiments: the paper's figures 11, 12 and 14, and the turn/speed grid beyond them.

Each writes PNG plots and ``DIR/NAME.json`` (the numbers behind every plot; keys in the README),
prints a summary table and returns whether its claim held.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uavplan.mapping.scenes.synthetic_worlds import turn_world  # noqa: E402
from uavplan.mission.flight import FlightInput, clearance, fly  # noqa: E402
from uavplan.mission.turn_speed import plan_turn_speeds, turning_angles  # noqa: E402
from uavplan.pipeline.exports.plots import draw_map, draw_path, save_figure  # noqa: E402
from uavplan.pipeline.files import write_json  # noqa: E402
from uavplan.pipeline.progress import progress  # noqa: E402
from uavplan.planning.exact.method import plan_exact  # noqa: E402
from uavplan.planning.interest_points.planner import plan  # noqa: E402

RHO = 10.0
TURN_WINDOW_S = 15.0  # s around the moment V passes the turning vertex


def _downsample(t, y, step: int = 10):
    return [round(float(v), 4) for v in t[::step]], [round(float(v), 4) for v in y[::step]]


def _turn_flight(turn_deg: float, speed: float) -> dict:
    """Plan the figure 10 world for one turning angle, fly it at ``speed``, measure."""
    world = turn_world(turn_deg, rho=RHO, speed=speed)
    result = plan(world)
    tr = fly(FlightInput(result.path, speed))
    gap = clearance(tr, world.obstacle_map)
    # the moment V is closest to the turning vertex P = (0, 0)
    t_turn = float(tr.t[np.argmin(np.hypot(*tr.virtual.T))])
    near = np.abs(tr.t - t_turn) <= TURN_WINDOW_S
    measured = turning_angles(result.path)
    # the exact method's path round the same corner: V along the arc itself, and (for
    # comparison) along its circumscribed polyline
    exact = plan_exact(world)
    tr_exact = fly(FlightInput(exact.path, speed, pieces=exact.pieces))
    gap_exact = clearance(tr_exact, world.obstacle_map)
    tr_polyline = fly(FlightInput(exact.path, speed))
    return {
        "world": world,
        "result": result,
        "trajectory": tr,
        "row": {
            "turn_deg": turn_deg,
            "speed_mps": speed,
            "measured_turn_deg": float(np.degrees(measured.max())) if len(measured) else 0.0,
            "max_error_m": tr.max_error,
            "max_error_near_turn_m": float(tr.error[near].max()),
            "uav_min_clearance_m": gap.min_distance_m,
            "collision": gap.collision,
            "path_min_clearance_m": result.min_clearance_m,
            "flight_time_s": tr.flight_time_s,
            "exact_max_error_m": tr_exact.max_error,
            "exact_uav_min_clearance_m": gap_exact.min_distance_m,
            "exact_collision": gap_exact.collision,
            "exact_flight_time_s": tr_exact.flight_time_s,
            "exact_path_min_clearance_m": exact.min_clearance_m,
            "exact_polyline_max_error_m": tr_polyline.max_error,
            "exact_polyline_uav_min_clearance_m": clearance(tr_polyline, world.obstacle_map).min_distance_m,
        },
    }


def _error_plot(runs: list[dict], label_key: str, unit: str, png: Path, title: str) -> None:
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=120)
    for run in runs:
        tr = run["trajectory"]
        ax.plot(tr.t, tr.error, linewidth=1.0, label=f"{run['row'][label_key]:g} {unit}")
    ax.axhline(RHO, color="red", linestyle="--", linewidth=1, label=f"rho = {RHO:g} m")
    save_figure(fig, ax, png, xlabel="time (s)", ylabel="tracking error d(V(t), D(t)) (m)", title=title, legend_size=7)


def _zoom_plot(runs: list[dict], png: Path) -> None:
    """Figure 11: the UAV's track around the turning vertex, with the rho contour."""
    fig, axes = plt.subplots(1, len(runs), figsize=(3.2 * len(runs), 3.4), dpi=120)
    for ax, run in zip(np.atleast_1d(axes), runs):
        draw_map(ax, run["world"].obstacle_map)
        draw_path(ax, run["result"].path, RHO, label="planned (V)")
        ax.plot(*run["trajectory"].uav.T, color="#e08a00", linewidth=1.2, label="UAV")
        ax.set_xlim(-45, 45)
        ax.set_ylim(-40, 50)
        ax.set_aspect("equal")
        ax.set_title(
            f"{run['row']['turn_deg']:g} deg: max error {run['row']['max_error_near_turn_m']:.2f} m", fontsize=8
        )
        ax.tick_params(labelsize=6)
    np.atleast_1d(axes)[0].legend(fontsize=6, loc="lower left")
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


def _table(rows: list[dict], keys: list[str]) -> None:
    print("  ".join(f"{k:>22}" for k in keys))
    for r in rows:
        print("  ".join(f"{r[k]:>22.3f}" if isinstance(r[k], float) else f"{str(r[k]):>22}" for k in keys))


def fig12(out: Path, quick: bool = False) -> bool:
    """Tracking error vs turning angle (0, 30, 45, 60, 75 degrees) at 7 m/s; figures 11 and 12.

    Parameters
    ----------
    out : Path
        The folder the figures and JSON go to.
    quick : bool
        Fewer and smaller runs (for CI and a first look).

    Returns
    -------
    bool
        Whether the paper's claims held.
    """
    runs = [_turn_flight(a, 7.0) for a in progress((0, 30, 45, 60, 75), desc="fig12", unit="angle")]
    rows = [r["row"] for r in runs]
    _error_plot(
        runs,
        "turn_deg",
        "deg",
        out / "fig12_error_vs_time.png",
        "Tracking error for different turning angles at 7 m/s (paper figure 12)",
    )
    _zoom_plot(runs, out / "fig11_turn_zoom.png")
    grows = all(a["max_error_near_turn_m"] <= b["max_error_near_turn_m"] + 1e-9 for a, b in zip(rows, rows[1:]))
    safe = all(r["max_error_m"] < RHO and not r["collision"] for r in rows)
    write_json(
        out / "fig12.json",
        {
            "speed_mps": 7.0,
            "rho_m": RHO,
            "rows": rows,
            "error_grows_with_angle": grows,
            "all_within_rho": safe,
            "series": {
                str(r["row"]["turn_deg"]): dict(
                    zip(("t", "error"), _downsample(r["trajectory"].t, r["trajectory"].error))
                )
                for r in runs
            },
        },
    )
    _table(
        rows,
        [
            "turn_deg",
            "measured_turn_deg",
            "max_error_near_turn_m",
            "max_error_m",
            "uav_min_clearance_m",
            "exact_max_error_m",
            "exact_uav_min_clearance_m",
            "exact_polyline_max_error_m",
        ],
    )
    print(f"error grows with angle: {grows}; every flight within rho and collision-free: {safe}")
    return grows and safe


def fig14(out: Path, quick: bool = False) -> bool:
    """Tracking error vs speed (5-9 m/s) on the 60-degree world (figures 13 and 14).

    Parameters
    ----------
    out : Path
        The folder the figures and JSON go to.
    quick : bool
        Fewer and smaller runs (for CI and a first look).

    Returns
    -------
    bool
        Whether the paper's claims held.
    """
    runs = [_turn_flight(60.0, v) for v in progress((5.0, 6.0, 7.0, 8.0, 9.0), desc="fig14", unit="speed")]
    rows = [r["row"] for r in runs]
    _error_plot(
        runs,
        "speed_mps",
        "m/s",
        out / "fig14_error_vs_time.png",
        "Tracking error for different speeds, 60 degree turn (paper figure 14)",
    )
    grows = all(a["max_error_near_turn_m"] <= b["max_error_near_turn_m"] + 1e-9 for a, b in zip(rows, rows[1:]))
    safe = all(r["max_error_m"] < RHO and not r["collision"] for r in rows)
    write_json(
        out / "fig14.json",
        {
            "turn_deg": 60.0,
            "rho_m": RHO,
            "rows": rows,
            "error_grows_with_speed": grows,
            "all_within_rho": safe,
            "series": {
                str(r["row"]["speed_mps"]): dict(
                    zip(("t", "error"), _downsample(r["trajectory"].t, r["trajectory"].error))
                )
                for r in runs
            },
        },
    )
    _table(rows, ["speed_mps", "max_error_near_turn_m", "max_error_m", "uav_min_clearance_m"])
    print(f"error grows with speed: {grows}; every flight within rho and collision-free: {safe}")
    return grows and safe


def turns(out: Path, quick: bool = False, e_max: float = 0.8 * RHO) -> bool:
    """Turning angle 0-180 degrees x speed 5-15 m/s: max error with and without the profile.

    Parameters
    ----------
    out : Path
        The folder the figures and JSON go to.
    quick : bool
        Fewer and smaller runs (for CI and a first look).
    e_max : float
        The profile's error budget (m).

    Returns
    -------
    bool
        Whether the profile kept every error within ``e_max``.
    """
    angles = np.arange(0, 181, 45 if quick else 15, dtype=float)
    speeds = np.array([5.0, 10.0, 15.0]) if quick else np.arange(5.0, 15.01, 1.0)
    plain = np.zeros((len(angles), len(speeds)))
    profiled = np.zeros_like(plain)
    cost = np.zeros_like(plain)
    cells = [(i, j) for i in range(len(angles)) for j in range(len(speeds))]
    for i, j in progress(cells, desc="turns", unit="cell"):
        a, v = math.radians(angles[i]), float(speeds[j])
        path = ((-200.0, 0.0), (0.0, 0.0), (200.0 * math.cos(a), 200.0 * math.sin(a)))
        turn = plan_turn_speeds(path, v, e_max)
        plain[i, j] = fly(FlightInput(path, v)).max_error
        profiled[i, j] = fly(FlightInput(path, v, profile=turn.profile)).max_error
        cost[i, j] = turn.time_cost_s
    breaks = plain >= RHO
    kept = bool(np.all(profiled <= e_max))
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), dpi=120)
    for ax, data, title in zip(
        axes,
        (plain, profiled, cost),
        (
            "max error, constant speed (m)",
            f"max error, speed profile (m), e_max = {e_max:g}",
            "flight time the profile costs (s)",
        ),
    ):
        im = ax.imshow(
            data,
            origin="lower",
            aspect="auto",
            cmap="viridis",
            extent=(speeds[0] - 0.5, speeds[-1] + 0.5, angles[0] - 7.5, angles[-1] + 7.5),
        )
        fig.colorbar(im, ax=ax)
        ax.set_xlabel("speed (m/s)")
        ax.set_ylabel("turning angle (deg)")
        ax.set_title(title, fontsize=9)
    for i, j in zip(*np.nonzero(breaks)):
        axes[0].plot(speeds[j], angles[i], "rx", markersize=5)
    axes[0].plot([], [], "rx", label="breaks rho")
    axes[0].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(out / "turns_grid.png")
    plt.close(fig)
    write_json(
        out / "turns.json",
        {
            "rho_m": RHO,
            "e_max_m": e_max,
            "angles_deg": angles.tolist(),
            "speeds_mps": speeds.tolist(),
            "max_error_constant_m": plain.tolist(),
            "max_error_profile_m": profiled.tolist(),
            "time_cost_s": cost.tolist(),
            "constant_breaks_rho": breaks.tolist(),
            "cells_breaking_rho": int(breaks.sum()),
            "profile_within_e_max": kept,
            "worst_profile_error_m": float(profiled.max()),
        },
    )
    print(
        f"cells: {breaks.size}; constant speed breaks rho = {RHO:g} m in {int(breaks.sum())} "
        f"(worst {plain.max():.2f} m); profile worst {profiled.max():.2f} m <= e_max {e_max:g}: {kept}; "
        f"largest time cost {cost.max():.1f} s"
    )
    return kept


EXPERIMENTS = {"fig12": fig12, "fig14": fig14, "turns": turns}
