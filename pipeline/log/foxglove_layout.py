"""The Foxglove layout for a mission log: 3D, Image, Map, Plot and Raw Messages panels.

Built with the ``foxglove-sdk`` layout API (``foxglove.layouts``), so the JSON is the shape
Foxglove reads; ``data/foxglove/mission_layout.json`` is its output (run
``python -m uavplan.pipeline.log.foxglove_layout data/foxglove/mission_layout.json``; a test checks the
file still matches). Topics are the ones ``pipeline.mission_run`` writes.
"""

from __future__ import annotations

import sys

from foxglove import layouts as fl

from uavplan.pipeline.log import topics

PLOTTED = (
    ("speed_mps", "speed (m/s)"),
    ("nearest_building_m", "distance to the nearest building (m)"),
    ("tracking_error_m", "tracking error |V - D| (m)"),
    ("energy_left_j", "energy left (J)"),
)


def mission_layout() -> fl.Layout:
    """3D scene following the UAV (left), the photos and the map (middle), the plots and the
    summary (right).

    Returns
    -------
    foxglove.layouts.Layout
        The layout.
    """
    three_d = fl.ThreeDeePanel(
        title="3D: town, known map, plans, flight",
        config=fl.ThreeDeeConfig(follow_tf="uav", fixed_frame="map", follow_mode="follow-position"),
    )
    image = fl.ImagePanel(
        title="photos", config=fl.ImageConfig(image_mode=fl.ImageModeConfig(image_topic=topics.PHOTO))
    )
    geo = fl.MapPanel(title="map: GNSS fix and certified free space", config=fl.MapConfig(follow_topic=topics.FIX))
    plots = fl.PlotPanel(
        title="UAV state over mission time",
        config=fl.PlotConfig(
            paths=[fl.PlotSeries(value=f"{topics.STATE}.{field}", label=label) for field, label in PLOTTED],
            show_legend=True,
        ),
    )
    raw = fl.RawMessagesPanel(title="summary", config=fl.RawMessagesConfig(topic_path=topics.SUMMARY))
    column = lambda *items: fl.SplitContainer(direction="column", items=[fl.SplitItem(content=i) for i in items])  # noqa: E731
    return fl.Layout(
        content=fl.SplitContainer(
            direction="row",
            items=[
                fl.SplitItem(proportion=2, content=three_d),
                fl.SplitItem(proportion=1, content=column(image, geo)),
                fl.SplitItem(proportion=1, content=column(plots, raw)),
            ],
        )
    )


def layout_json() -> str:
    """The layout as the JSON file Foxglove imports.

    Returns
    -------
    str
        The JSON text.
    """
    return mission_layout().to_json()


def main(argv: list[str] | None = None) -> int:
    """Write the layout (default ``data/foxglove/mission_layout.json``).

    Parameters
    ----------
    argv : list of str, optional
        The file (default: the command line's).

    Returns
    -------
    int
        0.
    """
    from pathlib import Path

    out = Path((argv or sys.argv[1:] or ["data/foxglove/mission_layout.json"])[0])
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(layout_json() + "\n", encoding="utf-8")
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
