"""Writes the bundled files under ``data/`` (run: ``python -m pipeline.bundled_worlds``).

``data/worlds``: one file per Table III destination, all sharing the same 19 obstacles
(``mapping.synthetic_worlds.paper_like_world``). ``data/scenarios``: seeded synthetic towns
(``town_scenario``). A test checks the files still match their generators.
"""

from __future__ import annotations

import sys
from pathlib import Path

from mapping.synthetic_worlds import PAPER_GOALS, paper_like_world, town_scenario
from mapping.world_file import world_to_dict
from pipeline.files import write_json


def paper_world_name(goal) -> str:
    return f"paper19_to_{int(goal[0])}_{int(goal[1])}.json"


def paper_world_files() -> dict[str, dict]:
    """File name -> world file content, for every Table III goal."""
    out = {}
    for goal in PAPER_GOALS:
        world = world_to_dict(paper_like_world(goal))
        world["name"] = f"paper-like: 19 obstacles, 20000 m x 20000 m, start (10, 50), goal {list(goal)} (Table III)"
        out[paper_world_name(goal)] = world
    return out


SCENARIO_SEEDS = {"default_town.json": (0, "default town: 6 x 5 blocks, target 700 m east"),
                  "town_1.json": (1, "town 1"), "town_2.json": (2, "town 2"), "town_3.json": (3, "town 3")}


def default_scenario() -> dict:
    """The default town (``uavplan mission`` with no --scenario; data/scenarios/default_town.json)."""
    seed, label = SCENARIO_SEEDS["default_town.json"]
    return town_scenario(seed, name=label)


def scenario_files() -> dict[str, dict]:
    """File name -> scenario content (``data/scenarios``), from ``town_scenario``."""
    return {name: town_scenario(seed, name=label) for name, (seed, label) in SCENARIO_SEEDS.items()}


def main(argv: list[str] | None = None) -> int:
    root = Path((argv or sys.argv[1:] or ["data"])[0])
    for folder, files in (("worlds", paper_world_files()), ("scenarios", scenario_files())):
        for name, content in files.items():
            write_json(root / folder / name, content)
            print(root / folder / name)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
