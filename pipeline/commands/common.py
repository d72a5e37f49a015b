"""What the commands share: exit codes, "A,B" pairs on the command line, telling what was written."""

from __future__ import annotations

from uavplan.mapping.errors import InputError

EXIT_OK, EXIT_FAULT, EXIT_INPUT, EXIT_PLANNING = 0, 1, 2, 3
"""0 success; 1 a claim that did not hold, or a fault outside the input (disk, memory, a closed
standard output); 2 bad input (the message names file, field and value); 3 no safe plan (or a
mission that ended without reaching the target)."""


def wrote(*files) -> None:
    """Tell the user which files were written (None entries skipped).

    Parameters
    ----------
    *files : str or Path or None
        The files.
    """
    for f in files:
        if f:
            print(f"wrote: {f}")


def pair(text: str | None, flag: str, what: str) -> tuple[float, float]:
    """``"A,B"`` -> two finite numbers, or an InputError naming the flag and what was expected.

    Parameters
    ----------
    text : str or None
        The flag's value.
    flag : str
        The flag, for the message.
    what : str
        What was expected, for the message.

    Returns
    -------
    tuple of float
        The two numbers.

    Raises
    ------
    InputError
        Missing, not two numbers, or not finite.
    """
    from uavplan.mapping.validate import check_number

    parts = (text or "").split(",")
    if len(parts) != 2:
        raise InputError(f"expected {what}, got {text!r}", "command line", flag)
    try:
        a, b = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"expected {what}, got {text!r}", "command line", flag) from None
    return check_number(a, "command line", flag), check_number(b, "command line", flag)


def lonlat(text: str | None, flag: str) -> tuple[float, float]:
    """``"LON,LAT"`` in degrees -> (lon, lat), or an InputError naming the flag.

    Parameters
    ----------
    text : str or None
        The flag's value.
    flag : str
        The flag, for the message.

    Returns
    -------
    tuple of float
        (lon, lat).

    Raises
    ------
    InputError
        Not two numbers, or out of range.
    """
    from uavplan.mapping.validate import check_lonlat

    lon, lat = pair(text, flag, "LON,LAT in degrees")
    check_lonlat(lon, lat, "command line", flag)
    return lon, lat
