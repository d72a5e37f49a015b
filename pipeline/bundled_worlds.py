"""Writes the bundled paper-like worlds under ``data/worlds/`` (run: ``python -m pipeline.bundled_worlds``).

One file per Table III destination, all sharing the same 19 obstacles
(``mapping.synthetic_worlds.paper_like_world``); a test checks the files still match.
"""

from __future__ import annotations

import sys
from pathlib import Path

from mapping.synthetic_worlds import PAPER_GOALS, paper_like_world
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


def main(argv: list[str] | None = None) -> int:
    folder = Path((argv or sys.argv[1:] or ["data/worlds"])[0])
    for name, world in paper_world_files().items():
        write_json(folder / name, world)
        print(folder / name)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
