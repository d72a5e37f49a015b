"""PNG plots: the map, the path and its rho contour (the paper's red contour, figure 7)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import shapely  # noqa: E402

from mapping.obstacle_map import ObstacleMap  # noqa: E402


def draw_map(ax, obstacle_map: ObstacleMap) -> None:
    """Obstacles filled, boundary dashed."""
    for geom in obstacle_map.obstacle_geometries():
        for poly in getattr(geom, "geoms", [geom]):
            x, y = poly.exterior.xy
            ax.fill(x, y, color="#8fa8c8", edgecolor="#3d5a80", linewidth=0.6, zorder=1)
            for hole in poly.interiors:
                hx, hy = hole.xy
                ax.fill(hx, hy, color="white", edgecolor="#3d5a80", linewidth=0.6, zorder=1)
    if obstacle_map.boundary is not None:
        b = np.asarray(obstacle_map.boundary + (obstacle_map.boundary[0],))
        ax.plot(b[:, 0], b[:, 1], "--", color="0.4", linewidth=0.8, zorder=1)


def draw_path(ax, path, rho: float, label: str = "path") -> None:
    """The path (black) and the set of points closer than rho to it (red contour)."""
    p = np.asarray(path, dtype=float)
    if len(p) > 1:
        contour = shapely.LineString(p).buffer(rho)
        for poly in getattr(contour, "geoms", [contour]):
            x, y = poly.exterior.xy
            ax.plot(x, y, color="red", linewidth=0.8, zorder=3)
    ax.plot(p[:, 0], p[:, 1], "-", color="black", linewidth=1.2, zorder=4, label=label)


def plot_plan(path_png: str | Path, obstacle_map: ObstacleMap, start, goal, rho: float,
              path=None, interest_points=None, title: str = "") -> None:
    """Write a PNG of the map, interest points, start (red), goal (green), path and contour."""
    fig, ax = plt.subplots(figsize=(8, 8), dpi=120)
    draw_map(ax, obstacle_map)
    if interest_points is not None and len(interest_points):
        ip = np.asarray(interest_points)
        ax.plot(ip[:, 0], ip[:, 1], ".", color="#1f4fd1", markersize=2.5, zorder=2, label="interest points")
    if path is not None:
        draw_path(ax, path, rho)
    ax.plot(*start, "o", color="red", markersize=7, zorder=5, label="start")
    ax.plot(*goal, "o", color="green", markersize=7, zorder=5, label="goal")
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    Path(path_png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path_png)
    plt.close(fig)


def save_figure(fig, ax, png, *, xlabel: str, ylabel: str, title: str, legend_size: int = 8) -> None:
    """Label, title and legend ``ax``, then write ``fig`` to ``png`` and close it."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=legend_size)
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


def plot_mission(path_png, scenario, summary, title: str) -> None:
    """The town (obstacles dark, low buildings light), temporary targets, planned and flown paths."""
    fig, ax = plt.subplots(figsize=(11, 6), dpi=120)
    for b in scenario.world.buildings:
        o = b.outline()
        ax.fill(o[:, 0], o[:, 1], color="#3d5a80" if b.height >= scenario.altitude else "#c9d6e3", zorder=1)
    for i, path in enumerate(summary.planned_paths):
        p = np.asarray(path)
        ax.plot(p[:, 0], p[:, 1], "-", color="black", linewidth=1.0, zorder=3, label="planned" if i == 0 else None)
    for i, track in enumerate(summary.flown_tracks):
        t = np.asarray(track)
        ax.plot(t[:, 0], t[:, 1], "-", color="orange", linewidth=0.8, zorder=4, label="flown" if i == 0 else None)
    if summary.temporary_targets:
        tt = np.asarray(summary.temporary_targets)
        ax.plot(tt[:, 0], tt[:, 1], "x", color="red", zorder=5, label="temporary targets")
    ax.plot(*scenario.start, "o", color="red", zorder=6, label="start")
    ax.plot(*scenario.target, "o", color="green", zorder=6, label="target")
    ax.set_aspect("equal")
    save_figure(fig, ax, path_png, xlabel="east (m)", ylabel="north (m)", title=title, legend_size=7)
