"""A real town as the mission's true world: GeoJSON footprints with their heights.

Each Polygon / MultiPolygon feature becomes one building per polygon part, holes (courtyards)
kept, repaired as ``uavplan plan --geojson`` repairs it (``mapping.geojson.read_footprints``).
Its height comes from its properties, the first of:

- ``height``, then ``building:height``: a length, in metres unless a unit says otherwise
  (``12``, ``"12"``, ``"12 m"``, ``"12.5m"``, ``"40 ft"``, ``"40'"``);
- ``building:levels``, then ``levels``: storeys, times ``storey_height_m`` (3 m by default,
  OpenStreetMap's usual reading of a storey);
- else ``default_height_m``.

``DEFAULT_HEIGHT_M`` is 30 m, about ten storeys: above the usual flight altitudes (the bundled
scenarios fly at 15 m), so a building whose height nobody gave is an obstacle, never flown over.
Flying over an untagged building is what a user opts into with a lower default, knowing the
town. A value that is no length (``"tall"``, ``"12;15"``), not positive, or over
``MAX_HEIGHT_M`` (1000 m: above the tallest building standing) is refused, naming the feature
and the tag.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from dataclasses import dataclass

from uavplan.mapping.errors import InputError
from uavplan.mapping.geodesy import LocalFrame
from uavplan.mapping.geojson import polygon_obstacles, read_footprints
from uavplan.mapping.world import Building, World

DEFAULT_HEIGHT_M = 30.0
STOREY_HEIGHT_M = 3.0
MAX_HEIGHT_M = 1000.0
HEIGHT_TAGS = ("height", "building:height")
LEVEL_TAGS = ("building:levels", "levels")
FEET_M = 0.3048
_LENGTH = re.compile(r"^\s*([0-9]+(?:\.[0-9]*)?|\.[0-9]+)\s*(m|metres?|meters?|ft|feet|foot|')?\s*$", re.IGNORECASE)


@dataclass(frozen=True)
class Town:
    """The true world read from GeoJSON, and what happened to each feature."""

    world: World
    frame: LocalFrame
    features: int  # features that became buildings
    repaired: tuple[str, ...]  # ids of features whose geometry GEOS repaired
    skipped: tuple[tuple[str, str], ...]  # (id, reason)
    height_from: dict  # how many features took their height from each tag, or "default"
    feature_ids: tuple[str, ...]  # each building's feature (a MultiPolygon's parts share one)

    def summary(self) -> str:
        """One line for the user: features, buildings, heights' sources, repaired and skipped.

        Returns
        -------
        str
            The line.
        """
        sources = ", ".join(f"{n} from {tag}" for tag, n in sorted(self.height_from.items()))
        return (
            f"{self.features} features -> {len(self.world.buildings)} buildings (heights: {sources}); "
            f"{len(self.repaired)} repaired, {len(self.skipped)} skipped"
        )


def _number(value, unit_of_string: bool) -> float | None:
    """A JSON number, or a string holding one (with a length unit when ``unit_of_string``:
    metres or feet, converted to metres); None when it is neither."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int | float):
        return float(value)
    if not isinstance(value, str):
        return None
    match = _LENGTH.match(value)
    if match is None or (match.group(2) and not unit_of_string):
        return None
    number = float(match.group(1))
    unit = (match.group(2) or "m").lower()
    return number * FEET_M if unit in ("ft", "feet", "foot", "'") else number


def building_height(
    properties: dict, fid: str, *, default_height_m: float, storey_height_m: float, source: str | None = None
) -> tuple[float, str]:
    """A feature's height (m) from its tags (module docstring), and the tag it came from.

    Parameters
    ----------
    properties : dict
        The feature's GeoJSON properties.
    fid : str
        The feature's id, for error messages.
    default_height_m : float
        The height of a feature with no height tag (m).
    storey_height_m : float
        Metres per storey (``building:levels``).
    source : str, optional
        The file name, for error messages.

    Returns
    -------
    (float, str)
        The height (m) and its tag (``"default"`` when none was given).

    Raises
    ------
    InputError
        A height tag that is no length, not positive, or over ``MAX_HEIGHT_M`` (feature and tag
        named).
    """
    for tags, per_unit in ((HEIGHT_TAGS, 1.0), (LEVEL_TAGS, storey_height_m)):
        for tag in tags:
            if tag not in properties or properties[tag] is None:
                continue
            raw = properties[tag]
            value = _number(raw, unit_of_string=per_unit == 1.0)
            where = f"{fid}.properties.{tag}"
            if value is None or not math.isfinite(value):
                kind = "a length (12, '12 m', '40 ft')" if per_unit == 1.0 else "a number of storeys"
                raise InputError(f"expected {kind}, got {raw!r}", source, where)
            height = value * per_unit
            if not 0 < height <= MAX_HEIGHT_M:
                raise InputError(
                    f"a height must be in (0, {MAX_HEIGHT_M:g}] m, got {raw!r} ({height:g} m)", source, where
                )
            return height, tag
    return default_height_m, "default"


def check_height_setting(value: float, name: str, source: str | None = None) -> float:
    """A height setting (``--default-height``, a storey) in (0, ``MAX_HEIGHT_M``] m, or an error.

    Parameters
    ----------
    value : float
        The setting (m).
    name : str
        Its option or key, for the error.
    source : str, optional
        Where it was given.

    Returns
    -------
    float
        The value.

    Raises
    ------
    InputError
        Not a finite number in range.
    """
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0 < value <= MAX_HEIGHT_M:
        raise InputError(f"must be a number in (0, {MAX_HEIGHT_M:g}] m, got {value!r}", source, name)
    return float(value)


def town_from_geojson(
    data,
    frame: LocalFrame,
    *,
    default_height_m: float = DEFAULT_HEIGHT_M,
    storey_height_m: float = STOREY_HEIGHT_M,
    source: str | None = None,
    setting_names: tuple[str, str] = ("--default-height", "--storey-height"),
) -> Town:
    """The true world of a GeoJSON FeatureCollection of building footprints.

    Parameters
    ----------
    data : dict
        The decoded GeoJSON (WGS84 lon/lat).
    frame : LocalFrame
        The local metric frame (origin: the mission's start).
    default_height_m : float
        The height of an untagged building (m).
    storey_height_m : float
        Metres per storey.
    source : str, optional
        The file name, for error messages.
    setting_names : (str, str)
        What the two heights are called where they were given, for their errors.

    Returns
    -------
    Town
        The world (one building per polygon part, holes kept) and the reading's account.

    Raises
    ------
    InputError
        Not a FeatureCollection, malformed or non-WGS84 coordinates, a bad height tag, or no
        usable footprint (each named).
    """
    default_height_m = check_height_setting(default_height_m, setting_names[0], source)
    storey_height_m = check_height_setting(storey_height_m, setting_names[1], source)
    footprints, skipped = read_footprints(data, frame, source)
    if not footprints:
        raise InputError(f"no usable building footprint among {len(data['features'])} features", source, "features")
    heights: list[float] = []
    owners: list[str] = []
    height_from: Counter = Counter()
    for fp in footprints:
        height, tag = building_height(
            fp.properties, fp.fid, default_height_m=default_height_m, storey_height_m=storey_height_m, source=source
        )
        height_from[tag] += 1
        heights.extend(height for _ in fp.parts)
        owners.extend(fp.fid for _ in fp.parts)
    shapes = polygon_obstacles([part for fp in footprints for part in fp.parts])  # all rings in one call
    buildings = [Building(shape, height) for shape, height in zip(shapes, heights)]
    return Town(
        World(tuple(buildings)),
        frame,
        len(footprints),
        tuple(fp.fid for fp in footprints if fp.repaired),
        tuple(skipped),
        dict(height_from),
        tuple(owners),
    )
