"""Small validators for file input: each names the field and the bad value."""

from __future__ import annotations

import math
from typing import Any

from uavplan.mapping.errors import InputError


class Fields:
    """Validates the values of one JSON object, naming ``source`` and the field path."""

    def __init__(self, data: Any, source: str | None, path: str = ""):
        self.source = source
        self.path = path
        if not isinstance(data, dict):
            raise InputError(f"expected a JSON object, got {_kind(data)}", source, path or None)
        self.data = data

    def where(self, key: str | int) -> str:
        """Where ``key`` is in the file (``buildings[3].height``), for error messages.

        Parameters
        ----------
        key : str or int
            A key, or a list index.

        Returns
        -------
        str
            The path.
        """
        if isinstance(key, int):
            return f"{self.path}[{key}]"
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str, message: str) -> InputError:
        """The InputError for a bad ``key`` (to raise).

        Parameters
        ----------
        key : str
            The key.
        message : str
            What is wrong.

        Returns
        -------
        InputError
            The error, naming file and path.
        """
        return InputError(message, self.source, self.where(key))

    def reject_unknown(self, allowed: set[str]) -> None:
        """Raise when the object holds a key not in ``allowed`` (a typo would otherwise be ignored).

        Parameters
        ----------
        allowed : set of str
            The keys allowed.

        Raises
        ------
        InputError
            An unknown key (named, with the allowed ones).
        """
        for key in self.data:
            if key not in allowed:
                raise self.fail(key, f"unknown key (allowed: {', '.join(sorted(allowed))})")

    def has(self, key: str) -> bool:
        """Whether ``key`` is present and not null.

        Parameters
        ----------
        key : str
            The key.

        Returns
        -------
        bool
            Whether it is there.
        """
        return key in self.data and self.data[key] is not None

    def number(self, key: str, default: float | None = None, *, positive: bool = False) -> float:
        """The finite number at ``key`` (``default`` when absent).

        Parameters
        ----------
        key : str
            The key.
        default : float, optional
            The value when absent (None: required).
        positive : bool
            Require > 0.

        Returns
        -------
        float
            The number.

        Raises
        ------
        InputError
            Missing, not a number, not finite, or not positive when required.
        """
        if key not in self.data:
            if default is None:
                raise self.fail(key, "missing (a number is required)")
            return float(default)
        return check_number(self.data[key], self.source, self.where(key), positive=positive)

    def point(self, key: str) -> tuple[float, float]:
        """The [x, y] pair (m) at ``key``.

        Parameters
        ----------
        key : str
            The key.

        Returns
        -------
        tuple of float
            (x, y).

        Raises
        ------
        InputError
            Missing or not a pair of finite numbers.
        """
        if key not in self.data:
            raise self.fail(key, "missing (expected [x, y] in metres)")
        return check_point(self.data[key], self.source, self.where(key))

    def list(self, key: str) -> list:
        """The list at ``key`` (an empty list when absent).

        Parameters
        ----------
        key : str
            The key.

        Returns
        -------
        list
            The list.

        Raises
        ------
        InputError
            Not a list.
        """
        value = self.data.get(key, [])
        if not isinstance(value, list):
            raise self.fail(key, f"expected a list, got {_kind(value)}")
        return value


def check_number(value: Any, source: str | None, field: str, *, positive: bool = False) -> float:
    """A finite number (and > 0 when ``positive``), else an InputError naming ``field``.

    Parameters
    ----------
    value : object
        The value read.
    source : str or None
        The input's file name, for error messages (None: not from a file).
    field : str
        Where it is in the file, for the message.
    positive : bool
        Require > 0.

    Returns
    -------
    float
        The number.

    Raises
    ------
    InputError
        Not a number, beyond float range, not finite, or not positive when required.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"expected a number, got {_kind(value)} {value!r}", source, field)
    try:
        v = float(value)
    except OverflowError:
        raise InputError(
            f"beyond the range of a float (about 10^{int(int(value).bit_length() * math.log10(2))})", source, field
        ) from None
    if not math.isfinite(v):
        raise InputError(f"must be finite, got {value!r}", source, field)
    if positive and v <= 0:
        raise InputError(f"must be > 0, got {value!r}", source, field)
    return v


def check_point(value: Any, source: str | None, field: str) -> tuple[float, float]:
    """An [x, y] pair of finite numbers.

    Parameters
    ----------
    value : object
        The value read.
    source : str or None
        The input's file name, for error messages (None: not from a file).
    field : str
        Where it is in the file, for the message.

    Returns
    -------
    tuple of float
        (x, y).

    Raises
    ------
    InputError
        Not a pair of finite numbers.
    """
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise InputError(f"expected [x, y], got {value!r}", source, field)
    return (
        check_number(value[0], source, f"{field}[0]"),
        check_number(value[1], source, f"{field}[1]"),
    )


def check_lonlat(lon: float, lat: float, source: str | None, field: str | None) -> None:
    """WGS84 degrees: longitude in [-180, 180], latitude in (-90, 90) (the poles have no local
    east), else an InputError naming ``field``.

    Parameters
    ----------
    lon, lat : float
        WGS84 degrees.
    source : str or None
        The input's file name, for error messages (None: not from a file).
    field : str or None
        Where they are in the file, for the message.

    Raises
    ------
    InputError
        Out of range.
    """
    if not (math.isfinite(lon) and math.isfinite(lat) and -180 <= lon <= 180 and -90 < lat < 90):
        raise InputError(
            f"longitude must be in [-180, 180] and latitude in (-90, 90), got lon {lon}, lat {lat}", source, field
        )


def _kind(value: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean"}.get(
        type(value), "null" if value is None else type(value).__name__
    )
