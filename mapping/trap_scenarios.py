"""The textbook traps of sensor-based navigation, as scenario files (docs/ARCHITECTURE.md).

Each is a town in the scenario file form (``mapping.scenario``) where a UAV that always heads
for the reachable point closest to the target stops in a local minimum: the exact shapes
Bug1 (Lumelsky and Stepanov 1987) was made for. All walls are 30 m tall (the UAV flies at
15 m), 10-15 m thick; rho is 10 m and the horizon 150 m, as in the default town. The start is
the origin; the target is given in the local frame (m) and written as lat/lon.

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


def _lat_lon(x: float, y: float) -> dict:
    """Local metres -> lat/lon on the scenario's origin (the frame is scale 1 at the origin:
    the scenario parser projects it back with pyproj to within millimetres at these ranges)."""
    from mapping.geodesy import LocalFrame

    lon, lat = LocalFrame(ORIGIN["lon"], ORIGIN["lat"]).lonlat((x, y))
    return {"lat": lat, "lon": lon}


def _box(x0: float, y0: float, x1: float, y1: float, height: float = WALL_HEIGHT) -> dict:
    """An axis-aligned wall block [x0, x1] x [y0, y1] (m) in the scenario's rectangle form."""
    return {"center": [(x0 + x1) / 2, (y0 + y1) / 2], "width": abs(x1 - x0), "length": abs(y1 - y0),
            "angle_deg": 0.0, "height": height}


def _scenario(name: str, description: str, target_xy, buildings: list[dict], **extra) -> dict:
    return {"name": name, "description": description, "origin": dict(ORIGIN), "start": [0.0, 0.0],
            "target": _lat_lon(*target_xy), "rho": 10, "speed": 7, "altitude": 15, "horizon": 150,
            "battery_j": 600000, "energy_per_m": 80, "seed": 0, "buildings": buildings, **extra}


def u_open_away() -> dict:
    """Back wall 200 m across the way at x = 150, arms 200 m long going away, target inside."""
    t = 15.0
    walls = [_box(150, -100, 150 + t, 100), _box(150, 100 - t, 350, 100), _box(150, -100, 350, -100 + t)]
    return _scenario("u_open_away", "a U open away from the UAV, the target inside it", (230.0, 0.0), walls)


def long_wall() -> dict:
    """A 420 m wall across the line to the target; the target 200 m behind it."""
    return _scenario("long_wall", "one wall of 420 m across the way, a way round both ends", (420.0, 10.0),
                     [_box(200, -210, 215, 210)])


def spiral() -> dict:
    """A square spiral: walls 10 m thick, corridors 45 m; its mouth faces the UAV's west."""
    t, c = 10.0, 45.0
    x0 = 120.0  # the spiral's west edge
    walls = [
        _box(x0, -150, x0 + t, 150),  # outer west wall
        _box(x0, 150 - t, x0 + 300, 150),  # outer north
        _box(x0 + 300 - t, -150, x0 + 300, 150),  # outer east
        _box(x0 + t + c, -150, x0 + 300, -150 + t),  # outer south, open at its west end: the mouth
        _box(x0 + t + c, -150 + t, x0 + t + c + t, 150 - t - c),  # inner west
        _box(x0 + t + c, 150 - t - c - t, x0 + 300 - t - c, 150 - t - c),  # inner north
        _box(x0 + 300 - t - c - t, -150 + t + c, x0 + 300 - t - c, 150 - t - c),  # inner east
    ]
    centre = (x0 + t + c + t + 40.0, -10.0)
    return _scenario("spiral", "a square spiral of walls, the target near its centre", centre, walls)


def dead_end() -> dict:
    """Two long blocks making a street toward the target, closed by a block at its end."""
    walls = [_box(60, 22.5, 360, 90), _box(60, -90, 360, -22.5), _box(360, -90, 390, 90)]
    return _scenario("dead_end", "a dead-end street pointing at the target", (520.0, 0.0), walls)


def _courtyard(gap: float) -> list[dict]:
    """A 220 m square courtyard at x = 200 .. 420, walls 12 m thick; a gap in its east wall."""
    x0, x1, y0, y1, t = 200.0, 420.0, -110.0, 110.0, 12.0
    walls = [_box(x0, y0, x0 + t, y1), _box(x0, y1 - t, x1, y1), _box(x0, y0, x1, y0 + t)]
    if gap > 0:
        walls += [_box(x1 - t, y0, x1, -gap / 2), _box(x1 - t, gap / 2, x1, y1)]
    else:
        walls.append(_box(x1 - t, y0, x1, y1))
    return walls


def courtyard_gap() -> dict:
    return _scenario("courtyard_gap", "a walled courtyard with one 45 m gap on its far side, the target inside",
                     (300.0, 0.0), _courtyard(45.0))


def courtyard_closed() -> dict:
    return _scenario("courtyard_closed", "the same courtyard closed on every side: no safe way in",
                     (300.0, 0.0), _courtyard(0.0))


TRAPS = {f.__name__: f for f in (u_open_away, long_wall, spiral, dead_end, courtyard_gap, courtyard_closed)}
"""name -> scenario builder; ``data/scenarios/<name>.json`` holds each (a test checks they match)."""

REACHABLE = {name: name != "courtyard_closed" for name in TRAPS}
"""Whether a rho-safe way exists (judged independently in the tests with GEOS)."""


def random_town(seed: int, density: str) -> dict:
    """A seeded random town: ``sparse`` (1-2 buildings a block), ``medium`` (2-4, the default
    town's) or ``dense`` (4-7, blocks mostly built up)."""
    from mapping.synthetic_worlds import town_scenario

    per_block = DENSITIES[density]
    return town_scenario(seed, buildings_per_block=per_block, name=f"random town {seed} ({density})")


DENSITIES = {"sparse": (1, 3), "medium": (2, 5), "dense": (4, 8)}
"""density -> buildings per block drawn from [lo, hi) (``town_scenario``)."""
