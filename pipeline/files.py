"""Reading and writing the project's JSON files; every failure names the file and the problem."""

from __future__ import annotations

import json
import os
from importlib import resources
from pathlib import Path
from typing import Any

from uavplan.mapping.errors import InputError
from uavplan.mapping.world_file import PlanningProblem, parse_world

try:
    import fcntl
except ImportError:  # Windows: names are still taken atomically (O_EXCL), without the writer's lock
    fcntl = None  # type: ignore[assignment]  # every use checks for None first

MAX_INPUT_BYTES = 1 << 30
"""The largest input file read (1 GiB): a GeoJSON of 10^5 footprints is about 100 MB; a larger
file is refused by name before it is read (README, Limits)."""

BUNDLED_PREFIX = "bundled:"
"""An input named ``bundled:worlds/NAME.json`` (or ``bundled:NAME``) is a file shipped in ``uavplan.data``."""


def bundled(relative: str) -> Path:
    """The path of a file shipped with the package (``uavplan.data``, the repository's ``data/``).

    Parameters
    ----------
    relative : str
        The path inside ``data/``, e.g. ``"worlds/paper19_to_19000_19000.json"``.

    Returns
    -------
    Path
        Where it lies (in the installed package, or in the work tree of an editable install).
    """
    return Path(str(resources.files("uavplan.data").joinpath(relative)))


def input_path(name: str | Path) -> Path:
    """An input file's path: as given, or a bundled file for ``bundled:REL`` (``REL`` a path
    inside ``data/``, or the bare stem of a bundled world or scenario).

    Parameters
    ----------
    name : str or Path
        The command line's value.

    Returns
    -------
    Path
        The file to read.

    Raises
    ------
    InputError
        ``bundled:`` naming no shipped file (the message lists what is shipped).
    """
    text = str(name)
    if not text.startswith(BUNDLED_PREFIX):
        return Path(name)
    rel = text[len(BUNDLED_PREFIX) :]
    candidates = [rel] if "/" in rel else [f"worlds/{rel}.json", f"scenarios/{rel}.json", rel]
    for c in candidates:
        if c and bundled(c).is_file():
            return bundled(c)
    shipped = sorted(p.stem for d in ("worlds", "scenarios") for p in bundled(d).glob("*.json"))
    raise InputError(f"no bundled file {rel!r}; shipped: {', '.join(shipped)}", text)


def check_input_file(path: str | Path, what: str) -> None:
    """Refuse, by name, an input that is not a regular file of at most ``MAX_INPUT_BYTES``: a
    FIFO, a device or a socket would block the command or never end (``/dev/zero``).

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What it should be ("a JSON file", "an MCAP log"), for the message.

    Raises
    ------
    InputError
        Missing, a directory, not a regular file, or too large (named).
    """
    import stat

    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputError("no such file", str(path)) from None
    except OSError as e:
        raise InputError(f"cannot be read: {e.strerror or e}", str(path)) from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"is a directory, expected {what}", str(path))
    if not stat.S_ISREG(st.st_mode):
        kind = "a FIFO" if stat.S_ISFIFO(st.st_mode) else "a device or socket"
        raise InputError(f"is {kind}, not a regular file: expected {what}", str(path))
    if st.st_size > MAX_INPUT_BYTES:
        raise InputError(
            f"is {st.st_size / 2**20:.0f} MiB, more than the {MAX_INPUT_BYTES >> 20} MiB an input may be "
            "(README, Limits)",
            str(path),
        )


def read_json(path: str | Path) -> Any:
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
        Missing, unreadable, not a regular file, too large, not JSON, or nested or numbered
        beyond what it can hold (named).
    """
    path = input_path(path)
    check_input_file(path, "a JSON file")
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
        raise InputError(
            "nested deeper than any project file is (the JSON decoder's recursion limit)", str(path)
        ) from None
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
    path.write_text(json_text(data), encoding="utf-8")


def json_text(data: object) -> str:
    """The project's JSON file text: indented by 2, one newline at the end.

    Parameters
    ----------
    data : object
        JSON-ready data.

    Returns
    -------
    str
        The text.
    """
    return json.dumps(data, indent=2) + "\n"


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
    from uavplan.mapping.scenario import parse_scenario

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
    try:
        _check_output(Path(path), flag, folder)
    except OSError as e:  # a name too long, a loop of links ...
        raise InputError(f"cannot be written: {e.strerror or e}", str(path), flag) from None


def _check_output(p: Path, flag: str, folder: bool) -> None:
    """``check_output``'s work (may raise OSError from the file system's own checks)."""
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
    if folder:
        return
    wanted = SUFFIXES.get(flag)
    if wanted and p.suffix.lower() not in wanted:
        raise InputError(
            f"unknown format {p.suffix or '(none)'!r}: give a name ending in {', '.join(wanted)}", str(p), flag
        )
    _probe(p, flag)


_EXCLUSIVE = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0)
"""How every output is made: a new file only, a link at the name never followed."""

SUFFIXES = {"--plot": (".png", ".svg", ".pdf")}
"""The file endings an output flag accepts (the plots are written by matplotlib in these)."""


def _probe(p: Path, flag: str) -> None:
    """Whether a file can really be made at ``p`` (a place like /proc passes every permission
    test and still refuses; a name can be too long): made and removed again when it did not
    exist; an existing one must be a writable regular file."""
    try:
        fd = os.open(p, _EXCLUSIVE, 0o644)
    except FileExistsError:
        if flag == "--log":  # a log is created exclusively, or replaced with --force (create_output)
            return
        if p.is_symlink():
            raise InputError(
                f"is a symbolic link (to {os.readlink(p)}); an output is never written through a link: "
                "give the file's own name",
                str(p),
                flag,
            ) from None
        if not p.is_file() or not os.access(p, os.W_OK):
            raise InputError("exists and is not a writable file", str(p), flag) from None
        return
    except OSError as e:
        raise InputError(f"cannot be written: {e.strerror or e}", str(p), flag) from None
    os.close(fd)
    p.unlink()


class _DirectoryLock:
    """An exclusive ``flock`` on a folder while outputs in it are created (Linux, macOS): two
    uavplan processes naming one file take turns, so a check and the creation it guards are one
    step for them."""

    def __init__(self, folder: Path):
        self._fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))

    def __enter__(self):
        _lock(self._fd)
        return self

    def __exit__(self, *exc):
        os.close(self._fd)  # closing the descriptor releases the lock


def _lock(fd: int) -> None:
    """An exclusive ``flock`` on ``fd``, held until it is closed (none where there is no fcntl)."""
    if fcntl is not None:
        fcntl.flock(fd, fcntl.LOCK_EX)


def _busy(path: Path) -> bool:
    """Whether a running uavplan process holds ``path`` (its writer's lock)."""
    if fcntl is None:
        return False
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError:  # missing, a symbolic link (never followed), a FIFO, unreadable: not a log being written
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        return False
    except BlockingIOError:
        return True
    finally:
        os.close(fd)


def create_output(path: str | Path, flag: str, *, numbered: bool = False, replace: bool = False):
    """Create an output file for writing, atomically and exclusively, and hold its lock.

    - ``numbered`` (a default name): the first of ``path``, ``stem-1.ext``, ``stem-2.ext`` ...
      that does not exist is created (``O_EXCL``): two processes never take the same name.
    - otherwise ``path`` itself: an existing file (or symbolic link, dangling or not) is refused,
      unless ``replace``: then a new file made beside it is renamed over it (a link at the path
      is replaced, never followed; a hard link's other names keep the old content), but not
      while another uavplan process is writing it.

    The returned file holds an exclusive ``flock`` until it is closed, which is how a later
    ``replace`` sees that it is still being written.

    Parameters
    ----------
    path : str or Path
        The file wanted.
    flag : str
        The flag it came from, for messages.
    numbered : bool
        Take the first free numbered name.
    replace : bool
        Replace an existing file (``--force``).

    Returns
    -------
    (BinaryIO, Path)
        The open file (binary, write) and the path it was created at.

    Raises
    ------
    InputError
        The file exists (without ``replace``), is being written by another process, or cannot
        be created (named, with the reason).
    """
    wanted = Path(path)
    folder = wanted.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with _DirectoryLock(folder):
            fd, made = _create_locked(wanted, flag, numbered, replace)
    except OSError as e:
        raise InputError(f"cannot be created: {e.strerror or e}", str(wanted), flag) from None
    return os.fdopen(fd, "wb"), made


def _create_locked(wanted: Path, flag: str, numbered: bool, replace: bool) -> tuple[int, Path]:
    """``create_output``'s work, inside the folder's lock: (file descriptor, path)."""
    if numbered:
        k = 0
        while True:
            candidate = _numbered(wanted, k)
            fd = _new_locked(candidate)
            if fd is not None:
                return fd, candidate
            k += 1
    if not replace:
        fd = _new_locked(wanted)
        if fd is None:
            raise InputError("exists; give another name, or --force to replace it", str(wanted), flag)
        return fd, wanted
    if wanted.is_dir() and not wanted.is_symlink():
        raise InputError("is a folder, expected a file name", str(wanted), flag)
    if _busy(wanted):
        raise InputError("is being written by another running uavplan process; give another name", str(wanted), flag)
    partial = wanted.with_name(f".{wanted.name}.{os.getpid()}.partial")
    fd = os.open(partial, _EXCLUSIVE, 0o644)  # taken (a crash of this pid's before): an OSError, named
    _lock(fd)
    os.replace(partial, wanted)
    return fd, wanted


def _numbered(path: Path, k: int) -> Path:
    """``path`` itself for k = 0, else ``stem-k.ext`` beside it."""
    return path if k == 0 else path.with_name(f"{path.stem}-{k}{path.suffix}")


def _new_locked(path: Path) -> int | None:
    """A new file at ``path`` (``_EXCLUSIVE``), locked for this process; None when the name is taken."""
    try:
        fd = os.open(path, _EXCLUSIVE, 0o644)
    except FileExistsError:
        return None
    _lock(fd)
    return fd


class Outputs:
    """A command's output files, checked together before any work and each written atomically
    after it: content goes to a hidden ``.STEM.PID.partial.EXT`` beside the file, then moves
    into place in one step, so a reader never sees half a file and a failed write leaves the
    old file whole.

    Refused by name before any work (an :class:`InputError`): what ``check_output`` refuses,
    two outputs naming one file (through any link, symbolic or hard), and an output that is one
    of the command's inputs; a symbolic link at an output's name is refused then (``check_output``),
    and one that appears later is replaced when written, never followed. A file that appeared at
    a name free when checked (another process) is kept: this output is left at its partial name
    and the error says where.

    Parameters
    ----------
    named : mapping of str to path or None
        Flag -> path (None: that output is not wanted).
    inputs : mapping of str to path or None
        What each input file is (``"the scenario file"``) -> its path (None: not given).
    folders : iterable of str
        The flags whose output is a folder.

    Raises
    ------
    InputError
        An output that cannot be written, names another's file or an input.
    """

    def __init__(self, named, inputs=None, *, folders=()):
        folders = set(folders)
        self.paths: dict[str, Path] = {}
        self._existed: dict[str, bool] = {}
        for flag, path in named.items():
            if path is None:
                continue
            p = Path(path)
            check_output(p, flag, folder=flag in folders)
            for other, q in self.paths.items():
                if _one_file(p, q):
                    raise InputError(f"is also {other}'s file; give each output its own name", str(p), flag)
            for role, source in (inputs or {}).items():
                if source is not None and _one_file(p, Path(source)):
                    raise InputError(
                        f"is {role} ({source}), an input of this command; give the output another name", str(p), flag
                    )
            self.paths[flag] = p
            self._existed[flag] = os.path.lexists(p)

    def write(self, flag: str, write) -> Path:
        """Write one output: ``write(partial)`` makes the content at a temporary path ending in
        the output's own suffix (so a plot's format is still told by it), then it moves into place.

        Parameters
        ----------
        flag : str
            The output's flag (a key of ``named``).
        write : callable
            Called with the temporary path; writes the whole content there.

        Returns
        -------
        Path
            The output's path.

        Raises
        ------
        InputError
            The file cannot be written (named, with the reason), or appeared meanwhile.
        """
        target = self.paths[flag]
        partial = target.with_name(f".{target.stem}.{os.getpid()}.partial{target.suffix}")
        try:
            os.close(os.open(partial, _EXCLUSIVE, 0o644))
        except OSError as e:
            raise InputError(f"cannot be written: {e.strerror or e}", str(partial), flag) from None
        try:
            write(partial)
            _move_into_place(partial, target, replace=self._existed[flag])
        except FileExistsError:
            raise InputError(
                f"appeared while this command ran and is kept; this output is at {partial}", str(target), flag
            ) from None
        except OSError as e:
            partial.unlink(missing_ok=True)
            raise InputError(f"cannot be written: {e.strerror or e}", str(target), flag) from None
        except BaseException:
            partial.unlink(missing_ok=True)
            raise
        return target

    def write_json(self, flag: str, data: object) -> Path:
        """Write ``data`` as indented JSON (``write``).

        Parameters
        ----------
        flag : str
            The output's flag.
        data : object
            JSON-ready data.

        Returns
        -------
        Path
            The output's path.
        """
        return self.write_text(flag, json_text(data))

    def write_text(self, flag: str, text: str) -> Path:
        """Write ``text`` as UTF-8 (``write``).

        Parameters
        ----------
        flag : str
            The output's flag.
        text : str
            The content.

        Returns
        -------
        Path
            The output's path.
        """
        return self.write(flag, lambda p: p.write_text(text, encoding="utf-8"))


def _one_file(a: Path, b: Path) -> bool:
    """Whether two names are one file: the same file through any link once either exists, else
    the same absolute path (symbolic links in the folders resolved)."""
    try:
        if os.path.exists(a) and os.path.exists(b):
            return os.path.samefile(a, b)
    except OSError:
        pass
    return a.resolve(strict=False) == b.resolve(strict=False)


def _move_into_place(partial: Path, target: Path, *, replace: bool) -> None:
    """Rename ``partial`` to ``target``: over it when it existed at the check (a symbolic link is
    replaced, not followed), else only if the name is still free (``FileExistsError`` if not)."""
    if replace:
        os.replace(partial, target)
        return
    try:
        os.link(partial, target, follow_symlinks=False)  # atomic and exclusive: fails if taken
    except FileExistsError:
        raise
    except OSError:  # a file system without hard links: take the name exclusively, then rename over it
        os.close(os.open(target, _EXCLUSIVE, 0o644))
        os.replace(partial, target)
        return
    partial.unlink()
