"""Writes the bundled files under ``data/`` (run: ``python -m uavplan.pipeline.bundled_worlds``).

``data/worlds``: one file per Table III destination, all sharing the same 19 obstacles
(``mapping.scenes.synthetic_worlds.paper_like_world``). ``data/scenarios``: seeded synthetic towns
(``town_scenario``), the navigation traps and 20 seeded random towns
(``mapping.scenes.trap_scenarios``). A test checks the files still match their generators.
"""

from __future__ import annotations

import sys
from pathlib import Path

from uavplan.mapping.scenes.synthetic_worlds import PAPER_GOALS, paper_like_world, town_scenario
from uavplan.mapping.scenes.trap_scenarios import DENSITIES, TRAPS, random_town
from uavplan.mapping.world_file import world_to_dict
from uavplan.pipeline.files import write_json


def paper_world_name(goal) -> str:
    """The file name of the paper world to ``goal``.

    Parameters
    ----------
    goal : tuple of float
        B (m).

    Returns
    -------
    str
        ``paper19_to_X_Y.json``.
    """
    return f"paper19_to_{int(goal[0])}_{int(goal[1])}.json"


def paper_world_files() -> dict[str, dict]:
    """File name -> world file content, for every Table III goal.

    Returns
    -------
    dict
        File name -> content.
    """
    out = {}
    for goal in PAPER_GOALS:
        world = world_to_dict(paper_like_world(goal))
        world["name"] = f"paper-like: 19 obstacles, 20000 m x 20000 m, start (10, 50), goal {list(goal)} (Table III)"
        out[paper_world_name(goal)] = world
    return out


SCENARIO_SEEDS = {
    "default_town.json": (0, "default town: 6 x 5 blocks, target 700 m east"),
    "town_1.json": (1, "town 1"),
    "town_2.json": (2, "town 2"),
    "town_3.json": (3, "town 3"),
}


def default_scenario() -> dict:
    """The default town (``uavplan mission`` with no --scenario; data/scenarios/default_town.json).

    Returns
    -------
    dict
        The scenario.
    """
    seed, label = SCENARIO_SEEDS["default_town.json"]
    return town_scenario(seed, name=label)


RANDOM_TOWNS = 20  # data/scenarios/random_town_NN.json, densities in turn sparse, medium, dense


def random_town_files() -> dict[str, dict]:
    """``random_town_NN.json`` -> a seeded random town (``mapping.scenes.trap_scenarios.random_town``).

    Returns
    -------
    dict
        File name -> content.
    """
    densities = list(DENSITIES)
    return {
        f"random_town_{k:02d}.json": random_town(100 + k, densities[k % len(densities)]) for k in range(RANDOM_TOWNS)
    }


def scenario_files() -> dict[str, dict]:
    """File name -> scenario content (``data/scenarios``): the towns of ``town_scenario``, the
    navigation traps (``mapping.scenes.trap_scenarios``) and the seeded random towns.

    Returns
    -------
    dict
        File name -> content.
    """
    out = {name: town_scenario(seed, name=label) for name, (seed, label) in SCENARIO_SEEDS.items()}
    out.update({f"{name}.json": build() for name, build in TRAPS.items()})
    out.update(random_town_files())
    return out


def scenario_class(file_name: str) -> str:
    """The class a bundled scenario belongs to, for ``uavplan bench missions``.

    Parameters
    ----------
    file_name : str
        A bundled scenario's file name.

    Returns
    -------
    str
        The trap's name, ``random town`` or ``town``.
    """
    stem = file_name.removesuffix(".json")
    if stem in TRAPS:
        return stem
    return "random town" if stem.startswith("random_town") else "town"


def main(argv: list[str] | None = None) -> int:
    """Write every bundled world and scenario under the folder given (default ``data``).

    Parameters
    ----------
    argv : list of str, optional
        The folder (default: the command line's, else ``data``).

    Returns
    -------
    int
        0.
    """
    root = Path((argv or sys.argv[1:] or ["data"])[0])
    for folder, files in (("worlds", paper_world_files()), ("scenarios", scenario_files())):
        for name, content in files.items():
            write_json(root / folder / name, content)
            print(root / folder / name)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
