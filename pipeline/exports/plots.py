"""PNG plots: the map, the path and its rho contour (the paper's red contour, figure 7)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import shapely  # noqa: E402

from uavplan.mapping.obstacle_map import ObstacleMap  # noqa: E402


def draw_map(ax, obstacle_map: ObstacleMap) -> None:
    """Obstacles filled, boundary dashed.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw on.
    obstacle_map : ObstacleMap
        The obstacles and the optional boundary (m).
    """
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
    """The path (black) and the set of points closer than rho to it (red contour).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw on.
    path : sequence of (x, y)
        The path (m).
    rho : float
        The safety distance rho (m).
    label : str
        The legend's label.
    """
    p = np.asarray(path, dtype=float)
    if len(p) > 1:
        contour = shapely.LineString(p).buffer(rho)
        for poly in getattr(contour, "geoms", [contour]):
            x, y = poly.exterior.xy
            ax.plot(x, y, color="red", linewidth=0.8, zorder=3)
    ax.plot(p[:, 0], p[:, 1], "-", color="black", linewidth=1.2, zorder=4, label=label)


def _save_map(fig, ax, path_png, title: str) -> None:
    """Equal axes in metres, the title and legend; write the PNG (parents created) and close."""
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    Path(path_png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path_png)
    plt.close(fig)


def plot_plan(
    path_png: str | Path,
    obstacle_map: ObstacleMap,
    start,
    goal,
    rho: float,
    path=None,
    interest_points=None,
    title: str = "",
) -> None:
    """Write a PNG of the map, interest points, start (red), goal (green), path and contour.

    Parameters
    ----------
    path_png : str or Path
        The PNG to write.
    obstacle_map : ObstacleMap
        The obstacles and the optional boundary (m).
    start, goal : tuple of float
        A and B (m).
    rho : float
        The safety distance rho (m).
    path : sequence of (x, y), optional
        The path (m).
    interest_points : ndarray, optional
        Points to mark (m).
    title : str
        The plot's title.
    """
    fig, ax = plt.subplots(figsize=(8, 8), dpi=120)
    draw_map(ax, obstacle_map)
    if interest_points is not None and len(interest_points):
        ip = np.asarray(interest_points)
        ax.plot(ip[:, 0], ip[:, 1], ".", color="#1f4fd1", markersize=2.5, zorder=2, label="interest points")
    if path is not None:
        draw_path(ax, path, rho)
    ax.plot(*start, "o", color="red", markersize=7, zorder=5, label="start")
    ax.plot(*goal, "o", color="green", markersize=7, zorder=5, label="goal")
    _save_map(fig, ax, path_png, title)


def plot_tour(path_png: str | Path, obstacle_map: ObstacleMap, start, tour, rho: float, title: str = "") -> None:
    """Write a PNG of a tour: the map, the whole path with its rho contour, the start (red) and
    each destination (green if visited, with its place in the order; grey if left out).

    Parameters
    ----------
    path_png : str or Path
        The PNG to write.
    obstacle_map : ObstacleMap
        The obstacles and the optional boundary (m).
    start : tuple of float
        The start (m).
    tour : TourPlan
        The tour.
    rho : float
        The safety distance rho (m).
    title : str
        The plot's title.
    """
    fig, ax = plt.subplots(figsize=(8, 8), dpi=120)
    draw_map(ax, obstacle_map)
    if len(tour.path) > 1:
        draw_path(ax, tour.path, rho, label="tour")
    ax.plot(*start, "o", color="red", markersize=7, zorder=5, label="start / home")
    visit = {k: i for i, k in enumerate(tour.order.order)}
    for k, d in enumerate(tour.destinations):
        seen = k in visit
        ax.plot(*d.point, "o", color="green" if seen else "0.55", markersize=7, zorder=5)
        ax.annotate(
            f"{visit[k] + 1}. {d.name}" if seen else f"{d.name} (left out)",
            d.point,
            fontsize=7,
            xytext=(4, 4),
            textcoords="offset points",
            zorder=6,
        )
    _save_map(fig, ax, path_png, title)


def save_figure(fig, ax, png, *, xlabel: str, ylabel: str, title: str, legend_size: int = 8) -> None:
    """Label, title and legend ``ax``, then write ``fig`` to ``png`` and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    ax : matplotlib.axes.Axes
        The axes to draw on.
    png : str or Path
        The PNG to write.
    xlabel, ylabel : str
        Axis labels.
    title : str
        The plot's title.
    legend_size : int
        The legend's font size.
    """
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=legend_size)
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


def fill_shape(ax, geom, **style) -> None:
    """Fill a shapely (multi)polygon, holes left open (matplotlib style keywords).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    geom : shapely.Geometry
        Its polygons are filled; anything else is left out.
    **style
        The patches' style (``facecolor``, ``zorder``, a ``label`` on the first only).
    """
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    for poly in getattr(geom, "geoms", [geom]):
        if not isinstance(poly, shapely.Polygon) or poly.is_empty:
            continue
        rings = [np.asarray(poly.exterior.coords)] + [np.asarray(h.coords) for h in poly.interiors]
        codes = np.concatenate(
            [[MplPath.MOVETO] + [MplPath.LINETO] * (len(r) - 2) + [MplPath.CLOSEPOLY] for r in rings]
        )
        ax.add_patch(PathPatch(MplPath(np.vstack(rings), codes), **style))
        style.pop("label", None)


KIND_MARKERS = {
    "leave point": ("D", "#7b2cbf"),
    "boundary": ("^", "#c1121f"),
    "bug1 closest point": ("*", "#e85d04"),
    "reachable vertex": ("s", "#555555"),
    "look point": ("o", "#0077b6"),
}


def plot_mission(path_png, scenario, summary, title: str) -> None:
    """What the UAV knew and did: the certified free region (green) and the blocked part of the
    known area (grey) as it knew them at the end, the walls seen (evidence, black dots), the
    real town (tall buildings dark, low ones light), temporary targets by kind (Bug1's hit and
    closest points marked), planned and flown paths, and the places an ``unresolved`` ending
    could not certify (dashed red circles, with the width seen and the width needed).

    Parameters
    ----------
    path_png : str or Path
        The PNG to write.
    scenario : Scenario
        The parsed scenario (world, start, targets, camera, noise, battery).
    summary : MissionSummary
        The mission's summary (with its known map).
    title : str
        The plot's title.
    """
    fig, ax = plt.subplots(figsize=(11, 7), dpi=120)
    known = summary.known
    if known is not None:
        fill_shape(
            ax,
            known.area.difference(known.free),
            facecolor="#d9d9d9",
            edgecolor="none",
            zorder=0,
            label="known, not certified free",
        )
        fill_shape(
            ax, known.free, facecolor="#d8f3dc", edgecolor="#95d5b2", linewidth=0.4, zorder=0, label="certified free"
        )
    for b in scenario.world.buildings:
        colour = "#3d5a80" if b.height >= scenario.altitude else "#c9d6e3"
        fill_shape(ax, b.to_shapely(), facecolor=colour, edgecolor="none", zorder=1, alpha=0.85)
    if known is not None and len(known.evidence):
        ax.plot(
            known.evidence[:, 0],
            known.evidence[:, 1],
            ".",
            color="black",
            markersize=1.0,
            zorder=2,
            label="walls seen (evidence)",
        )
    for i, path in enumerate(summary.planned_paths):
        p = np.asarray(path)
        ax.plot(p[:, 0], p[:, 1], "-", color="black", linewidth=1.0, zorder=3, label="planned" if i == 0 else None)
    for i, track in enumerate(summary.flown_tracks):
        t = np.asarray(track)
        ax.plot(t[:, 0], t[:, 1], "-", color="orange", linewidth=0.8, zorder=4, label="flown" if i == 0 else None)
    kinds = list(getattr(summary, "target_kinds", [])) or ["temporary"] * len(summary.temporary_targets)
    seen = set()
    for point, kind in zip(summary.temporary_targets, kinds):
        marker, colour = KIND_MARKERS.get(kind, ("x", "red"))
        ax.plot(*point, marker, color=colour, markersize=5, zorder=5, label=kind if kind not in seen else None)
        seen.add(kind)
    for k, place in enumerate(summary.uncertain_places):  # an unresolved ending's places, named
        ax.add_patch(
            plt.Circle(
                place["centre"],
                1.5 * scenario.rho,
                fill=False,
                color="#d00000",
                linewidth=1.2,
                zorder=6,
                linestyle="--",
                label="could not certify" if k == 0 else None,
            )
        )
        if place.get("clearance_m") is not None:  # a destination as close as was safe
            text = f"destination {place['clearance_m']:.1f} m clear, needs {place['needed_m']:.1f} m"
        else:
            width = "one side unseen" if place["width_m"] is None else f"{place['width_m']:.1f} m seen"
            text = f"{width}, needs {place['needed_m']:.1f} m seen"
        ax.annotate(
            text,
            place["centre"],
            fontsize=6,
            color="#d00000",
            xytext=(6, -10),
            textcoords="offset points",
            zorder=7,
        )
    ax.plot(*scenario.start, "o", color="red", zorder=6, label="start")
    status_colour = {"reached": "green", "skipped": "purple", "not attempted": "0.5", "pending": "0.5"}
    entries = getattr(summary, "destinations", None) or [
        {"name": "target", "point": scenario.target, "status": "pending"}
    ]
    for e in entries:
        colour = status_colour.get(str(e["status"]), "green")
        ax.plot(*e["point"], "o", color=colour, zorder=6, label=f"target {e['status']}" if len(entries) == 1 else None)
        if len(entries) > 1:
            ax.annotate(
                f"{e['name']}: {e['status']}",
                e["point"],
                fontsize=7,
                xytext=(4, 4),
                textcoords="offset points",
                zorder=7,
            )
    ax.set_aspect("equal")
    ax.autoscale_view()
    save_figure(fig, ax, path_png, xlabel="east (m)", ylabel="north (m)", title=title, legend_size=7)
