"""One generic JSON codec for frozen dataclasses, driven by their type hints (docs/ARCHITECTURE.md).

``to_json(obj)`` and ``from_json(cls, data)`` handle what the mission's records hold: numbers,
strings, booleans, ``None``, enums (by value), tuples (fixed or ``tuple[X, ...]``), lists,
dicts with string keys, ``X | None``, nested dataclasses, numpy arrays (nested lists) and
shapely geometries (GeoJSON-style geometry objects; WKT read from older logs). Floats that
are not finite are refused (JSON has no infinity) unless the field says how to store them
(``json_field(infinite_as_null=True)``).

A field's JSON form can be adjusted where a file format or an older log needs it, with
``json_field``: another key (``angle`` written as ``angle_deg``), an encode/decode pair (degrees
on file, radians in memory), a rule to leave a value out (empty holes), keys older logs used,
or a nested dataclass whose keys sit beside the others (``flatten``). A class may add derived,
read-only values to its JSON with a ``json_extras()`` method (ignored when read). A class with
its own ``to_dict`` / ``from_dict`` (a file format with a validating parser: ``mapping.world``)
is encoded by them.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import types
import typing
from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np
import shapely
import shapely.geometry
from shapely.geometry.base import BaseGeometry


class TextEnum(enum.StrEnum):
    """An enum whose members are their text: ``str(x)``, f-strings and JSON all give the value
    (``reached``, not ``Outcome.REACHED``), and ``x == "reached"`` holds (``enum.StrEnum``'s
    ``__str__`` and ``__format__`` are ``str``'s)."""


@cache
def _hints(cls) -> dict:
    return typing.get_type_hints(cls)


@dataclasses.dataclass(frozen=True)
class JsonSpec:
    """How one dataclass field is written (see ``json_field``)."""

    key: str | None = None
    encode: Callable | None = None
    decode: Callable | None = None
    omit: Callable | None = None
    old_keys: tuple[str, ...] = ()
    flatten: bool = False


PLAIN = JsonSpec()


def _finite_or_none(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _none_as_inf(value) -> float:
    return math.inf if value is None else float(value)


def json_field(
    *,
    key: str | None = None,
    encode: Callable | None = None,
    decode: Callable | None = None,
    omit: Callable | None = None,
    old_keys: tuple[str, ...] = (),
    flatten: bool = False,
    infinite_as_null: bool = False,
    default: Any = dataclasses.MISSING,
    default_factory: Any = dataclasses.MISSING,
    **field_args: Any,
) -> Any:
    """A ``dataclasses.field`` with its JSON form adjusted (in a class made by ``json_dataclass``).

    Parameters
    ----------
    key : str, optional
        The JSON key (default: the field's name).
    encode : callable, optional
        Field value -> the value to write (then encoded as usual).
    decode : callable, optional
        The JSON value -> the field value (instead of decoding by the type hint).
    omit : callable, optional
        Value -> True when it is not written (reading then gives the field's default).
    old_keys : tuple of str
        Keys older logs used for this field; read when ``key`` is absent.
    flatten : bool
        A nested dataclass written as keys beside the others, read back from them.
    infinite_as_null : bool
        A float written as null when it is not finite (no obstacle at all: an infinite
        clearance), read back as infinity; sets ``encode`` and ``decode``.
    default, default_factory
        As ``dataclasses.field``'s (named here so that type checkers see which fields have one).
    **field_args
        Passed to ``dataclasses.field`` (``repr``, ``compare``, ...).

    Returns
    -------
    dataclasses.Field
        The field, carrying a ``JsonSpec`` in its metadata.
    """
    if infinite_as_null:
        encode, decode = _finite_or_none, _none_as_inf
    spec = JsonSpec(key, encode, decode, omit, tuple(old_keys), flatten)
    return dataclasses.field(metadata={"json": spec}, default=default, default_factory=default_factory, **field_args)


@typing.dataclass_transform(field_specifiers=(dataclasses.field, json_field))
def json_dataclass(klass: Any = None, /, **options: Any) -> Any:
    """``dataclasses.dataclass`` for a class with ``json_field`` fields: the same class at run
    time; it also tells type checkers (``typing.dataclass_transform``) that a ``json_field``
    without ``default`` is a required field, as a plain ``dataclasses.field`` is.

    Used as ``@json_dataclass`` or ``@json_dataclass(frozen=True, ...)``.

    Parameters
    ----------
    klass : type, optional
        The class (given when used without parentheses).
    **options
        ``dataclasses.dataclass``'s options (``frozen``, ``eq``, ...).

    Returns
    -------
    type or callable
        The dataclass, or (with options only) the decorator that makes it.
    """
    if klass is None:
        return lambda c: dataclasses.dataclass(c, **options)
    return dataclasses.dataclass(klass, **options)


def always(_value) -> bool:
    """For ``json_field(omit=always)``: a field kept in memory only, never written.

    Parameters
    ----------
    _value : object
        The field's value (not looked at).

    Returns
    -------
    bool
        True.
    """
    return True


def is_empty(value) -> bool:
    """For ``json_field(omit=is_empty)``: an empty tuple or list (or None) is not written.

    Parameters
    ----------
    value : sequence or None
        The field's value.

    Returns
    -------
    bool
        Whether it is None or empty.
    """
    return value is None or len(value) == 0


def _spec(f: dataclasses.Field) -> JsonSpec:
    return f.metadata.get("json", PLAIN)


def encode_dataclass(obj, skip: frozenset = frozenset()) -> dict:
    """The JSON object of a dataclass instance, field by field (``json_field`` adjustments and
    ``json_extras`` applied), leaving out the fields named in ``skip``.

    Parameters
    ----------
    obj : dataclass instance
        The object to encode.
    skip : frozenset of str
        Field names to leave out (the recorder refers to them instead).

    Returns
    -------
    dict
        The JSON object.
    """
    out: dict = {}
    for f in dataclasses.fields(obj):
        if f.name in skip:
            continue
        spec, value = _spec(f), getattr(obj, f.name)
        if spec.omit is not None and spec.omit(value):
            continue
        encoded = to_json(spec.encode(value) if spec.encode is not None else value)
        if spec.flatten:
            out.update(encoded)
        else:
            out[spec.key or f.name] = encoded
    extras = getattr(obj, "json_extras", None)
    if extras is not None:
        out.update(to_json(extras()))
    return out


def decode_dataclass(tp, data: dict):
    """The instance of dataclass ``tp`` that ``encode_dataclass`` wrote as ``data`` (a missing
    key gives the field's default; derived extras are ignored).

    Parameters
    ----------
    tp : type
        The dataclass.
    data : dict
        The JSON object (``encode_dataclass``'s form).

    Returns
    -------
    object
        The instance of ``tp``.
    """
    hints, kwargs = _hints(tp), {}
    for f in dataclasses.fields(tp):
        if not f.init:
            continue
        spec = _spec(f)
        if spec.flatten:
            raw = data
        else:
            key = next((k for k in (spec.key or f.name, *spec.old_keys) if k in data), None)
            if key is None:
                continue
            raw = data[key]
        kwargs[f.name] = spec.decode(raw) if spec.decode is not None else from_json(hints[f.name], raw)
    return tp(**kwargs)


def geometry_to_json(geometry: BaseGeometry) -> dict:
    """A GeoJSON-style geometry object (``type``, ``coordinates``) with every coordinate exact:
    JSON writes a float's shortest round-trip form, where WKT keeps 16 digits and a replayed
    union of reloaded polygons could then differ from the recorded one.

    Parameters
    ----------
    geometry : shapely.Geometry
        Any geometry (m).

    Returns
    -------
    dict
        ``{"type": ..., "coordinates": ...}``.
    """
    return shapely.geometry.mapping(geometry)


def geometry_from_json(data) -> BaseGeometry:
    """The geometry ``geometry_to_json`` wrote (or WKT text, as logs before it hold).

    Parameters
    ----------
    data : dict or str
        A GeoJSON-style geometry object, or WKT text.

    Returns
    -------
    shapely.Geometry
        The geometry.
    """
    if isinstance(data, str):
        return shapely.from_wkt(data)
    return shapely.geometry.shape(data)


def to_json(obj):
    """A JSON-ready value (dicts, lists, numbers, strings, booleans, None) for ``obj``.

    Parameters
    ----------
    obj : object
        A value of the types the module docstring lists.

    Returns
    -------
    object
        The JSON-ready value.

    Raises
    ------
    TypeError
        ``obj`` is of a type the codec does not know.
    ValueError
        A float that is not finite, in a field that does not say how to store it.
    """
    if isinstance(obj, enum.Enum):  # first: a TextEnum is also a str
        return obj.value
    if obj is None or isinstance(obj, (bool, int, str)):
        return obj
    if isinstance(obj, float):
        if not math.isfinite(obj):
            raise ValueError(f"JSON has no {obj}: give the field json_field(infinite_as_null=True), or store None")
        return obj
    if isinstance(obj, np.generic):
        return to_json(obj.item())
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, BaseGeometry):
        return geometry_to_json(obj)
    if dataclasses.is_dataclass(obj):
        if hasattr(obj, "to_dict") and not getattr(type(obj), "_codec", False):
            return obj.to_dict()
        return encode_dataclass(obj)
    if isinstance(obj, dict):
        return {str(k): to_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_item_to_json(v) for v in obj]
    raise TypeError(f"cannot encode {type(obj).__name__}")


def _item_to_json(v):
    """``to_json`` of a sequence's item, with plain numbers and points (a path's or a ring's
    vertices: most of what the log holds) handled without a call per coordinate."""
    t = type(v)
    if t is float and math.isfinite(v) or t is int:
        return v
    if (
        t is tuple
        and len(v) == 2
        and type(v[0]) is float
        and type(v[1]) is float
        and math.isfinite(v[0])
        and math.isfinite(v[1])
    ):
        return [v[0], v[1]]
    return to_json(v)


def from_json(tp, data):
    """The value of type ``tp`` that ``to_json`` encoded as ``data``.

    Parameters
    ----------
    tp : type
        The type hint to decode to (``X | None``, ``tuple[X, ...]``, a dataclass, ...).
    data : object
        The JSON value (or an object of type ``tp`` already, handed through).

    Returns
    -------
    object
        The decoded value.
    """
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
            if isinstance(data, tp):  # already decoded (replay hands over re-run outputs)
                return data
            if hasattr(tp, "from_dict") and not getattr(tp, "_codec", False):
                return tp.from_dict(data)
            return decode_dataclass(tp, data)
    return data


class Codec:
    """Mixin: ``to_dict`` / ``from_dict`` through the generic codec (no hand-written pairs)."""

    _codec = True

    def to_dict(self) -> dict:
        """The JSON object (``encode_dataclass``).

        Returns
        -------
        dict
            The JSON object.
        """
        return encode_dataclass(self)

    @classmethod
    def from_dict(cls, data: dict):
        """The instance ``to_dict`` wrote (``decode_dataclass``).

        Parameters
        ----------
        data : dict
            The JSON object.

        Returns
        -------
        object
            The instance of this class.
        """
        return decode_dataclass(cls, data)
