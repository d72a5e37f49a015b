"""The textbook traps of sensor-based navigation, as scenario files (docs/ARCHITECTURE.md).

Each is a town in the scenario file form (``mapping.scenario``) where a UAV that always heads
for the reachable point closest to the target stops in a local minimum: the exact shapes
Bug1 (Lumelsky and Stepanov 1987) was made for. All walls are 30 m tall (the UAV flies at
15 m), 10-14 m thick, each a polygon building; rho is 10 m and the horizon 150 m, as in the
default town. The start is the origin; the target is given in the local frame (m) and
written as lat/lon.

- ``u_open_away``: a U whose open side faces away from the UAV, the target inside it;
- ``long_wall``: one straight wall of 420 m across the line to the target (almost three
  horizons), with a way round both ends;
- ``spiral``: a square spiral of walls, the target at its centre, corridors 45 m wide;
- ``dead_end``: a street 45 m wide pointing at the target, closed at the far end;
- ``courtyard_gap``: a walled courtyard with one 45 m gap on its far side, the target inside;
- ``courtyard_closed``: the same courtyard closed: no rho-safe way exists (``no_path``).
"""

from __future__ import annotations

ORIGIN = {"lat": 48.8566, "lon": 2.3522}
WALL_HEIGHT = 30.0


def lat_lon(x: float, y: float) -> dict:
    """Local metres -> the file's lat/lon on ``ORIGIN`` (the frame is scale 1 at the origin: the
    scenario parser projects it back with pyproj to within millimetres at these ranges).

    Parameters
    ----------
    x, y : float
        East and north of ``ORIGIN`` (m).

    Returns
    -------
    dict
        ``{"lat", "lon"}`` in degrees.
    """
    from uavplan.mapping.geodesy import LocalFrame

    lon, lat = LocalFrame(ORIGIN["lon"], ORIGIN["lat"]).lonlat((x, y))
    return {"lat": lat, "lon": lon}


def _wall(points, thickness: float, height: float = WALL_HEIGHT) -> dict:
    """A wall along the polyline ``points`` (m), ``thickness`` wide, as one polygon building
    (flat ends, mitred corners: one colour, no faces shared between buildings)."""
    import shapely

    poly = shapely.LineString(points).buffer(thickness / 2, cap_style="flat", join_style="mitre")
    ring = [[round(x, 3), round(y, 3)] for x, y in list(poly.exterior.coords)[:-1]]
    return {"polygon": ring, "height": height}


def _scenario(name: str, description: str, target_xy, buildings: list[dict], **extra) -> dict:
    return {
        "name": name,
        "description": description,
        "origin": dict(ORIGIN),
        "start": [0.0, 0.0],
        "target": lat_lon(*target_xy),
        "rho": 10,
        "speed": 7,
        "altitude": 15,
        "horizon": 150,
        "battery_j": 600000,
        "energy_per_m": 80,
        "seed": 0,
        "buildings": buildings,
        **extra,
    }


def u_open_away() -> dict:
    """Back wall 200 m across the way at x = 150, arms 200 m long going away, target inside.

    Returns
    -------
    dict
        The scenario in its file form.
    """
    walls = [_wall([(350, 95), (155, 95), (155, -95), (350, -95)], 10.0)]
    return _scenario("u_open_away", "a U open away from the UAV, the target inside it", (230.0, 0.0), walls)


def long_wall() -> dict:
    """A 420 m wall across the line to the target; the target 200 m behind it.

    Returns
    -------
    dict
        The scenario in its file form.
    """
    return _scenario(
        "long_wall",
        "one wall of 420 m across the way, a way round both ends",
        (420.0, 10.0),
        [_wall([(207, -210), (207, 210)], 14.0)],
    )


def spiral() -> dict:
    """A square spiral of walls 10 m thick, corridors 45 m wide: its mouth at the south-west
    corner opens south; the way goes north, east, south, then west under the inner wall's end
    into the centre, where the target is.

    Returns
    -------
    dict
        The scenario in its file form.
    """
    t, c = 10.0, 45.0
    x0, y0, x1, y1 = 125.0, -145.0, 415.0, 145.0  # the outer walls' centre lines
    d = t + c  # from one wall's centre line to the next
    outer = [(x0, y0 - t / 2), (x0, y1), (x1, y1), (x1, y0), (x0 + d, y0)]
    inner = [(x0 + d, y0), (x0 + d, y1 - d), (x1 - d, y1 - d), (x1 - d, y0 + d)]
    return _scenario(
        "spiral",
        "a square spiral of walls, the target at its centre",
        (x0 + d + 60.0, 0.0),
        [_wall(outer, t), _wall(inner, t)],
    )


def dead_end() -> dict:
    """A street 45 m wide toward the target, closed at its far end: one U-shaped block.

    Returns
    -------
    dict
        The scenario in its file form.
    """
    block = _wall([(60, 56), (375, 56), (375, -56), (60, -56)], 67.0)
    return _scenario("dead_end", "a dead-end street pointing at the target", (540.0, 0.0), [block])


def _courtyard(gap: float) -> list[dict]:
    """A 220 m square courtyard (wall centre lines x 206 .. 414, y -104 .. 104), walls 12 m
    thick, as two U-shaped halves; with ``gap`` (m), an opening in the middle of its east wall."""
    x0, x1, y0, y1, t = 206.0, 414.0, -104.0, 104.0, 12.0
    north = [(x1, gap / 2), (x1, y1), (x0, y1), (x0, 0.0)]
    south = [(x0, 0.0), (x0, y0), (x1, y0), (x1, -gap / 2)]
    return [_wall(north, t), _wall(south, t)]


def courtyard_gap() -> dict:
    """A closed courtyard with one gate wider than 2 rho, the target inside: a way exists.

    Returns
    -------
    dict
        The scenario in its file form.
    """
    return _scenario(
        "courtyard_gap",
        "a walled courtyard with one 45 m gap on its far side, the target inside",
        (300.0, 0.0),
        _courtyard(45.0),
    )


def courtyard_closed() -> dict:
    """The same courtyard without a gate: no way exists, and the mission must prove it.

    Returns
    -------
    dict
        The scenario in its file form.
    """
    return _scenario(
        "courtyard_closed", "the same courtyard closed on every side: no safe way in", (300.0, 0.0), _courtyard(0.0)
    )


TRAPS = {f.__name__: f for f in (u_open_away, long_wall, spiral, dead_end, courtyard_gap, courtyard_closed)}
"""name -> scenario builder; ``data/scenarios/<name>.json`` holds each (a test checks they match)."""

REACHABLE = {name: name != "courtyard_closed" for name in TRAPS}
"""Whether a rho-safe way exists (judged independently in the tests with GEOS)."""


def random_town(seed: int, density: str) -> dict:
    """A seeded random town: ``sparse`` (1-2 buildings a block), ``medium`` (2-4, the default
    town's) or ``dense`` (4-7, blocks mostly built up).

    Parameters
    ----------
    seed : int
        The random seed (nothing else random is read).
    density : {"sparse", "medium", "dense"}
        Buildings per block.

    Returns
    -------
    dict
        The scenario in its file form.
    """
    from uavplan.mapping.scenes.synthetic_worlds import town_scenario

    per_block = DENSITIES[density]
    return town_scenario(seed, buildings_per_block=per_block, name=f"random town {seed} ({density})")


DENSITIES = {"sparse": (1, 3), "medium": (2, 5), "dense": (4, 8)}
"""density -> buildings per block drawn from [lo, hi) (``town_scenario``)."""
