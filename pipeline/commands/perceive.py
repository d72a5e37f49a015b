"""``uavplan perceive``: photograph from a pose and extract what is certified free."""

from __future__ import annotations

import argparse
import json
import sys

from uavplan.pipeline.commands.common import pair, wrote

NAME = "perceive"
HELP = "photograph from a pose in a scenario and extract obstacle rectangles"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``uavplan perceive``'s options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser to add the options to.
    """
    parser.add_argument("scenario", help="scenario JSON file (see README, Scenario file)")
    parser.add_argument("--at", metavar="X,Y", help="the UAV's position in metres (default: the scenario's start)")
    parser.add_argument(
        "--json", action="store_true", help="print {rectangles, horizon_m, ..., evaluation} as one JSON object"
    )
    parser.add_argument("--plot", metavar="FILE.png", help="the rectangles over the ground truth")
    parser.add_argument("--save-images", metavar="DIR", help="write the photos as PNG files")


def run(args: argparse.Namespace) -> int:
    """Run ``uavplan perceive``: one capture and extraction, judged against the ground truth.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        0, or 1 when obstacle area was certified free or left uncovered by the rectangles.
    """
    from uavplan.pipeline.files import Outputs, input_path, load_scenario
    from uavplan.pipeline.perceive import MISSED_TOLERANCE_M2, perceive, plot_perception

    outputs = Outputs(
        {"--plot": args.plot, "--save-images": args.save_images},
        {"the scenario file": input_path(args.scenario)},
        folders=["--save-images"],
    )
    scenario = load_scenario(args.scenario)
    at = pair(args.at, "--at", "X,Y in metres") if args.at else None
    extraction, report, _ = perceive(scenario, at, args.save_images)
    if args.plot:
        title = (
            f"{args.scenario} at ({extraction.center[0]:.0f}, {extraction.center[1]:.0f}): "
            f"{len(extraction.rectangles)} rectangles, free share {report['free_share']:.2f}, "
            f"missed {report['missed_obstacle_area_m2']:.2f} m2"
        )
        outputs.write("--plot", lambda png: plot_perception(png, scenario, extraction, title))
    if args.json:
        print(json.dumps({**extraction.to_dict(), "evaluation": report}))
    else:
        print(
            f"capture: {scenario.camera.photos} photos {scenario.camera.width} x {scenario.camera.height} "
            f"in {report['render_s']:.2f} s; extraction {report['extract_s']:.3f} s"
        )
        print(
            f"rectangles: {len(extraction.rectangles)} within the {extraction.horizon_m:g} m horizon; "
            f"free share {report['free_share']:.2f}"
        )
        print(
            f"against the ground truth: missed obstacle area {report['missed_obstacle_area_m2']:.3f} m2; "
            f"covered / true area {report['covered_over_true'] or float('nan'):.2f}; "
            f"tall buildings seen {report['tall_buildings_seen']} of {report['tall_buildings_in_horizon']}"
        )
        wrote(args.plot, args.save_images)
    missed = max(report["missed_obstacle_area_m2"], report["missed_in_free_m2"])
    if missed > MISSED_TOLERANCE_M2:  # a safety failure: say so in the exit code too
        print(f"uavplan perceive: {missed:.3f} m2 of obstacle certified free or left uncovered", file=sys.stderr)
        return 1
    return 0
