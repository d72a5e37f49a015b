"""One generic JSON codec for frozen dataclasses, driven by their type hints (docs/ARCHITECTURE.md).

``to_json(obj)`` and ``from_json(cls, data)`` handle what the mission's records hold: numbers,
strings, booleans, ``None``, enums (by value), tuples (fixed or ``tuple[X, ...]``), lists,
dicts with string keys, ``X | None``, nested dataclasses, numpy arrays (nested lists) and
shapely geometries (GeoJSON-style geometry objects; WKT read from older logs). Floats that are not finite become ``None`` only
where the field is typed ``float | None``; elsewhere they are refused, since JSON has no
infinity. A class with its own ``to_dict`` / ``from_dict`` is encoded by them, so the codec
and the older hand-written pairs work together.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import types
import typing
from functools import lru_cache

import numpy as np
import shapely
import shapely.geometry


class TextEnum(str, enum.Enum):
    """An enum whose members are their text: ``str(x)``, f-strings and JSON all give the value
    (``reached``, not ``Outcome.REACHED``), and ``x == "reached"`` holds."""

    def __str__(self) -> str:
        return str(self.value)

    __format__ = str.__format__


@lru_cache(maxsize=None)
def _hints(cls) -> dict:
    return typing.get_type_hints(cls)


def geometry_to_json(geometry: shapely.Geometry) -> dict:
    """A GeoJSON-style geometry object (``type``, ``coordinates``) with every coordinate exact:
    JSON writes a float's shortest round-trip form, where WKT keeps 16 digits and a replayed
    union of reloaded polygons could then differ from the recorded one."""
    return shapely.geometry.mapping(geometry)


def geometry_from_json(data) -> shapely.Geometry:
    """The geometry ``geometry_to_json`` wrote (or WKT text, as logs before it hold)."""
    if isinstance(data, str):
        return shapely.from_wkt(data)
    return shapely.geometry.shape(data)


def to_json(obj):
    """A JSON-ready value (dicts, lists, numbers, strings, booleans, None) for ``obj``."""
    if obj is None or isinstance(obj, (bool, int, str)):
        return obj
    if isinstance(obj, enum.Enum):
        return obj.value
    if isinstance(obj, float):
        if not math.isfinite(obj):
            raise ValueError(f"JSON has no {obj}: type the field float | None and store None")
        return obj
    if isinstance(obj, np.generic):
        return to_json(obj.item())
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, shapely.Geometry):
        return geometry_to_json(obj)
    if dataclasses.is_dataclass(obj):
        if hasattr(obj, "to_dict") and not getattr(type(obj), "_codec", False):
            return obj.to_dict()
        return {f.name: to_json(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): to_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_json(v) for v in obj]
    raise TypeError(f"cannot encode {type(obj).__name__}")


def from_json(tp, data):
    """The value of type ``tp`` that ``to_json`` encoded as ``data``."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if tp is typing.Any:
        return data
    if origin in (typing.Union, types.UnionType):
        if data is None and type(None) in args:
            return None
        rest = [a for a in args if a is not type(None)]
        return from_json(rest[0], data) if len(rest) == 1 else data
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(from_json(args[0], v) for v in data)
        return tuple(from_json(a, v) for a, v in zip(args, data))
    if origin is list:
        return [from_json(args[0], v) for v in data] if args else list(data)
    if origin is dict:
        return {k: from_json(args[1], v) for k, v in data.items()} if args else dict(data)
    if isinstance(tp, type):
        if issubclass(tp, enum.Enum):
            return tp(data)
        if tp is float:
            return float(data)
        if tp in (int, str, bool):
            return data
        if tp is np.ndarray:
            return np.asarray(data, dtype=float)
        if issubclass(tp, shapely.Geometry):
            return geometry_from_json(data)
        if dataclasses.is_dataclass(tp):
            if hasattr(tp, "from_dict") and not getattr(tp, "_codec", False):
                return tp.from_dict(data)
            hints = _hints(tp)
            return tp(**{f.name: from_json(hints[f.name], data[f.name]) for f in dataclasses.fields(tp)
                         if f.name in data})
    return data


class Codec:
    """Mixin: ``to_dict`` / ``from_dict`` through the generic codec (no hand-written pairs)."""

    _codec = True

    def to_dict(self) -> dict:
        return {f.name: to_json(getattr(self, f.name)) for f in dataclasses.fields(self)}

    @classmethod
    def from_dict(cls, data: dict):
        return from_json(cls, data)
