"""Reading and writing the project's JSON files; every failure names the file and the problem."""

from __future__ import annotations

import json
from pathlib import Path

from mapping.errors import InputError
from mapping.world_file import PlanningProblem, parse_world


def read_json(path: str | Path) -> object:
    """Decode a JSON file, or raise :class:`InputError` naming the file, line and column.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    object
        The decoded JSON.

    Raises
    ------
    InputError
        Missing, unreadable, not JSON, or nested or numbered beyond what it can hold
        (named).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("no such file", str(path)) from None
    except IsADirectoryError:
        raise InputError("is a directory, expected a JSON file", str(path)) from None
    except UnicodeDecodeError as e:
        raise InputError(f"not UTF-8 text ({e.reason} at byte {e.start})", str(path)) from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(f"malformed JSON at line {e.lineno}, column {e.colno}: {e.msg}", str(path)) from None
    except RecursionError:
        raise InputError("nested deeper than any project file is (the JSON decoder's recursion limit)",
                         str(path)) from None
    except ValueError as e:  # e.g. an integer of more digits than Python converts (4300)
        raise InputError(f"not readable as JSON: {e}", str(path)) from None


def load_world(path: str | Path, *, rho: float | None = None, speed: float | None = None) -> PlanningProblem:
    """Read and validate a world file (README, World file / Scenario file).

    Parameters
    ----------
    path : str or Path
        The world file.
    rho : float, optional
        Overrides the file's rho (m).
    speed : float, optional
        Overrides the file's speed (m/s).

    Returns
    -------
    PlanningProblem
        The problem.

    Raises
    ------
    InputError
        A bad file or field (named).
    """
    return parse_world(read_json(path), str(path), rho=rho, speed=speed)


def write_json(path: str | Path, data: object) -> None:
    """Write ``data`` as indented JSON (parent folders are created).

    Parameters
    ----------
    path : str or Path
        The file.
    data : object
        JSON-ready data.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")


def load_scenario(path: str | Path):
    """Read and validate a scenario file (README, World file / Scenario file).

    Parameters
    ----------
    path : str or Path
        The scenario file.

    Returns
    -------
    Scenario
        The scenario.

    Raises
    ------
    InputError
        A bad file or field (named).
    """
    from mapping.scenario import parse_scenario

    return parse_scenario(read_json(path), str(path))


def check_output(path: str | Path | None, flag: str, *, folder: bool = False) -> None:
    """Before any work: can ``path`` be written? Missing parent folders are created (always,
    for every output); a parent that is a file, a file where a folder is wanted (or the
    reverse), or an unwritable place is an :class:`InputError` naming the flag.

    Parameters
    ----------
    path : str or Path or None
        The output (None: nothing to check).
    flag : str
        The flag it came from, for the message.
    folder : bool
        Whether it must be a folder.

    Raises
    ------
    InputError
        It cannot be written (named by the flag).
    """
    if path is None:
        return
    import os

    p = Path(path)
    if folder:
        if p.exists() and not p.is_dir():
            raise InputError("is a file, expected a folder", str(p), flag)
    elif p.is_dir():
        raise InputError("is a folder, expected a file name", str(p), flag)
    parent = p if folder else p.parent
    for up in [parent, *parent.parents]:
        if up.exists():
            if not up.is_dir():
                raise InputError(f"{up} is a file, so no folder can be made in it", str(p), flag)
            if not os.access(up, os.W_OK):
                raise InputError(f"{up} is not writable", str(p), flag)
            break
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(f"cannot create its folder: {e.strerror}", str(p), flag) from None


def free_log_name(path: str | Path) -> Path:
    """``path`` if it does not exist, else the first ``stem-K.mcap`` that does not.

    Parameters
    ----------
    path : str or Path
        The wanted name.

    Returns
    -------
    Path
        A name not taken.
    """
    p = Path(path)
    k = 1
    while p.exists():
        p = Path(path).with_name(f"{Path(path).stem}-{k}{Path(path).suffix}")
        k += 1
    return p
