"""A mission over a real town: the scenario file's form made from GeoJSON footprints.

``uavplan mission --geojson FILE --start LON,LAT --target LON,LAT ...`` and a scenario file's
``"geojson"`` key both come here: the footprints are read (``mapping.town``: heights from the
tags, holes kept, repairs as ``plan --geojson``), and the scenario gets them as its ``buildings``
list, each named by its feature's id. The log then records the very town it flew (a replay
needs no other file) and every later stage sees a scenario like any other.
"""

from __future__ import annotations

from pathlib import Path

from uavplan.mapping.errors import InputError
from uavplan.mapping.geodesy import LocalFrame
from uavplan.mapping.town import DEFAULT_HEIGHT_M, STOREY_HEIGHT_M, Town, town_from_geojson
from uavplan.mapping.validate import check_lonlat

TOWN_KEYS = ("geojson", "default_height", "storey_height")  # a scenario file's keys for a real town
PLACE_KEYS = ("origin", "start", "target", "targets", "buildings")  # what --geojson's flags replace


def parse_lonlat(text: str, option: str) -> tuple[float, float]:
    """``LON,LAT`` in WGS84 degrees from the command line.

    Parameters
    ----------
    text : str
        The option's value.
    option : str
        The option, for the error (``--start``).

    Returns
    -------
    (float, float)
        (lon, lat), degrees.

    Raises
    ------
    InputError
        Not two numbers, or outside WGS84.
    """
    parts = text.split(",")
    try:
        lon, lat = (float(p) for p in parts) if len(parts) == 2 else (None, None)
    except ValueError:
        lon = lat = None
    if lon is None or lat is None:
        raise InputError(f"expected LON,LAT in degrees (e.g. 24.9410,60.1700), got {text!r}", "command line", option)
    check_lonlat(lon, lat, "command line", option)
    return lon, lat


def _town(data, frame: LocalFrame, default_height, storey_height, source: str, names) -> Town:
    """``mapping.town.town_from_geojson`` with its defaults where a height is not given."""
    return town_from_geojson(
        data,
        frame,
        default_height_m=DEFAULT_HEIGHT_M if default_height is None else default_height,
        storey_height_m=STOREY_HEIGHT_M if storey_height is None else storey_height,
        source=source,
        setting_names=names,
    )


def _check_places(town: Town, places: list[tuple[str, tuple[float, float]]], source: str) -> None:
    """A start or target inside a footprint is refused naming the feature, before anything runs."""
    for field, xy in places:
        inside = town.world.building_at(xy)
        if inside is not None:
            b = town.world.buildings[inside]
            raise InputError(
                f"({xy[0]:.1f}, {xy[1]:.1f}) m from the start lies inside building {town.feature_ids[inside]!r} "
                f"({b.height:g} m tall) of the GeoJSON",
                source,
                field,
            )


def _with_buildings(raw: dict, town: Town) -> dict:
    out = {k: v for k, v in raw.items() if k not in TOWN_KEYS}
    out["buildings"] = [{**b.to_dict(), "name": fid} for b, fid in zip(town.world.buildings, town.feature_ids)]
    return out


def geojson_scenario(
    path: str,
    start: tuple[float, float],
    targets: list[tuple[float, float]],
    settings: dict,
    *,
    default_height: float | None = None,
    storey_height: float | None = None,
) -> tuple[dict, Town]:
    """The scenario of ``uavplan mission --geojson``: the local frame's origin at the start.

    Parameters
    ----------
    path : str
        The GeoJSON file (``bundled:maps/...`` for a bundled one).
    start : (float, float)
        (lon, lat) of the start, degrees.
    targets : list of (float, float)
        (lon, lat) of each destination, in order (more than one: a tour).
    settings : dict
        The rest of the scenario (rho, speed, altitude, camera, ...): its places and buildings
        are replaced.
    default_height, storey_height : float, optional
        Metres of an untagged building and of a storey (``mapping.town``'s defaults).

    Returns
    -------
    (dict, Town)
        The scenario in the file's form, and the town read.

    Raises
    ------
    InputError
        A bad file, feature, height, or a start or target inside a building (named).
    """
    from uavplan.pipeline.files import read_json

    if not targets:
        raise InputError("--geojson needs at least one --target LON,LAT", "command line", "--target")
    return town_scenario(
        read_json(path), str(path), start, targets, settings, default_height=default_height, storey_height=storey_height
    )


def town_scenario(
    data: dict,
    source: str,
    start: tuple[float, float],
    targets: list[tuple[float, float]],
    settings: dict,
    *,
    default_height: float | None = None,
    storey_height: float | None = None,
) -> tuple[dict, Town]:
    """``geojson_scenario`` on GeoJSON already read (``source`` names it in errors).

    Parameters
    ----------
    data : dict
        The decoded GeoJSON.
    source : str
        Its name, for messages.
    start, targets, settings, default_height, storey_height
        As for ``geojson_scenario``.

    Returns
    -------
    (dict, Town)
        The scenario in the file's form, and the town read.
    """
    frame = LocalFrame(*start)
    town = _town(data, frame, default_height, storey_height, source, ("--default-height", "--storey-height"))
    named = [("target" if len(targets) == 1 else f"target {k}", t) for k, t in enumerate(targets)]
    _check_places(town, [("--start", (0.0, 0.0))] + [("--target", frame.xy(t)) for _, t in named], source)
    raw = {k: v for k, v in settings.items() if k not in PLACE_KEYS + TOWN_KEYS}
    raw.update(origin={"lon": start[0], "lat": start[1]}, start=[0.0, 0.0])
    if len(targets) == 1:
        raw["target"] = {"lon": targets[0][0], "lat": targets[0][1]}
    else:
        raw["targets"] = [{"lon": t[0], "lat": t[1], "name": name} for name, t in named]
    raw.setdefault("name", f"{Path(source).name}: {town.summary()}")
    return _with_buildings(raw, town), town


def town_file(raw, source: str | None) -> str | None:
    """The GeoJSON file a scenario names in ``"geojson"`` (relative to the scenario's folder, or
    ``bundled:``), or None when it names none (or not as a string: ``resolve_town`` says so).

    Parameters
    ----------
    raw : object
        The decoded scenario.
    source : str or None
        The scenario's file name.

    Returns
    -------
    str or None
        The file's name.
    """
    name = raw.get("geojson") if isinstance(raw, dict) else None
    if not isinstance(name, str) or not name:
        return None
    return name if name.startswith("bundled:") or source is None else str(Path(source).parent / name)


def resolve_town(raw: dict, source: str | None) -> tuple[dict, Town | None]:
    """A scenario file naming a ``"geojson"`` file (relative to the scenario's folder) instead
    of listing its buildings: the same scenario with the footprints as its buildings.

    Parameters
    ----------
    raw : dict
        The decoded scenario.
    source : str or None
        The scenario's file name (its folder is where a relative ``geojson`` path starts).

    Returns
    -------
    (dict, Town or None)
        The scenario with ``buildings`` (unchanged without ``geojson``), and the town read.

    Raises
    ------
    InputError
        ``geojson`` beside ``buildings``, a bad path, file, feature or height (named).
    """
    if not isinstance(raw, dict) or "geojson" not in raw:
        extra = [k for k in TOWN_KEYS[1:] if isinstance(raw, dict) and k in raw]
        if extra:
            raise InputError(
                f'only with "geojson" (the buildings\' heights are listed), got {extra[0]!r}', source, extra[0]
            )
        return raw, None
    if "buildings" in raw:
        raise InputError('give "buildings" or "geojson", not both', source, "geojson")
    name = raw["geojson"]
    if not isinstance(name, str) or not name:
        raise InputError(f"expected a GeoJSON file name, got {name!r}", source, "geojson")
    path = town_file(raw, source)
    origin = raw.get("origin")
    if not isinstance(origin, dict) or not {"lat", "lon"} <= set(origin):
        raise InputError('missing (expected {"lat": .., "lon": ..} in degrees)', source, "origin")
    lon, lat = origin["lon"], origin["lat"]
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in (lon, lat)):
        raise InputError(f"expected numbers, got lon {lon!r}, lat {lat!r}", source, "origin")
    check_lonlat(float(lon), float(lat), source, "origin")
    frame = LocalFrame(float(lon), float(lat))
    from uavplan.pipeline.files import read_json

    assert path is not None  # the scenario names a map ("geojson" is in it)
    town = _town(read_json(path), frame, raw.get("default_height"), raw.get("storey_height"), path, TOWN_KEYS[1:])
    return _with_buildings(raw, town), town
