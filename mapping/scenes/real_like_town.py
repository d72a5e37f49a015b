"""A seeded town shaped like real footprint data, as GeoJSON: what OpenStreetMap gives, at scale.

Blocks of drawn sizes on a grid of streets of drawn widths; each block is built one of four ways:

- **perimeter**: the ring round a courtyard cut into 4 to 12 buildings that share their walls
  exactly (adjacent features, one coordinate pair on both sides of a party wall);
- **courtyard**: the same ring as one polygon with a hole;
- **detached**: 2 to 5 separate buildings, one of them with a rounded many-sided end;
- **open**: a square, nothing built.

Beside them, what real files hold: **slivers** (a strip 0.3-1 m deep along a facade, a feature
of its own), a few **self-touching or bow-tie rings** that GEOS must repair, a few features with
**no area** (skipped and counted), and heights given every way OpenStreetMap gives them
(``height`` as a number or ``"21 m"``, ``building:levels``, none at all, and low buildings
under the flight altitude). Nothing here says what can be flown: the labels come from GEOS on
the true buildings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavplan.mapping.geodesy import LocalFrame

ORIGIN_LONLAT = (24.9384, 60.1699)  # a real place's latitude: the projection is not flat-earth here
STREETS_M = (36.0, 60.0)  # street widths drawn in this range: wider than 2 rho + the sensor's band at rho 10
BLOCK_M = (70.0, 130.0)
DEPTH_M = (12.0, 20.0)  # a perimeter building's depth from the street


@dataclass(frozen=True)
class RealLikeTown:
    """The GeoJSON town and the street crossings (lon, lat) a mission can start or end at."""

    geojson: dict
    crossings: tuple[tuple[float, float], ...]
    crossings_xy: tuple[tuple[float, float], ...]  # the same, in the frame at ORIGIN_LONLAT (m)
    buildings: int  # features with area


def _box(x0, y0, x1, y1) -> list:
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def _perimeter(x0, y0, x1, y1, d, rng) -> list:
    """The ring round a courtyard as pieces that share walls: the north and south sides run the
    block's width, the west and east sides between them; each side cut across its length."""
    sides = [
        (x0, y1 - d, x1, y1, "x"),
        (x0, y0, x1, y0 + d, "x"),
        (x0, y0 + d, x0 + d, y1 - d, "y"),
        (x1 - d, y0 + d, x1, y1 - d, "y"),
    ]
    pieces = []
    for a0, b0, a1, b1, along in sides:
        lo, hi = (a0, a1) if along == "x" else (b0, b1)
        cuts = int(rng.integers(1, 4))
        edges = np.sort(rng.uniform(lo + 0.2 * (hi - lo), lo + 0.8 * (hi - lo), cuts - 1))  # none if 1 cut
        stops = [lo, *[float(e) for e in edges], hi]
        for s0, s1 in zip(stops[:-1], stops[1:]):
            pieces.append(_box(s0, b0, s1, b1) if along == "x" else _box(a0, s0, a1, s1))
    return pieces


def _rounded(x0, y0, x1, y1, rng) -> list:
    """A building with a rounded east end: many sides, as a tower or an apse is digitised."""
    r = (y1 - y0) / 2
    steps = int(rng.integers(12, 40))
    arc = [[x1 - r + r * math.cos(t), y0 + r + r * math.sin(t)] for t in np.linspace(-math.pi / 2, math.pi / 2, steps)]
    return [[x0, y0], *arc, [x0, y1]]


def _detached(x0, y0, x1, y1, rng) -> list:
    count = int(rng.integers(2, 6))
    w = (x1 - x0) / count
    out = []
    for k in range(count):
        a = x0 + k * w + rng.uniform(1.0, 4.0)
        b = x0 + (k + 1) * w - rng.uniform(1.0, 4.0)
        c = y0 + rng.uniform(2.0, 0.3 * (y1 - y0))
        e = y1 - rng.uniform(2.0, 0.3 * (y1 - y0))
        if b - a > 4 and e - c > 4:
            out.append(_rounded(a, c, b, e, rng) if k == 0 and b - a > e - c else _box(a, c, b, e))
    return out


def _height_tags(rng) -> dict:
    """A feature's height as OpenStreetMap gives it: a number, a string with a unit, storeys,
    nothing (the default applies), or low enough to be flown over."""
    kind = rng.choice(["number", "unit", "levels", "none", "low"], p=[0.35, 0.1, 0.25, 0.2, 0.1])
    if kind == "number":
        return {"height": round(float(rng.uniform(16.0, 40.0)), 1)}
    if kind == "unit":
        return {"height": f"{rng.uniform(16.0, 40.0):.1f} m"}
    if kind == "levels":
        return {"building:levels": str(int(rng.integers(6, 12)))}
    if kind == "low":
        return {"height": round(float(rng.uniform(4.0, 9.0)), 1)}
    return {}


def real_like_town(n_buildings: int = 2000, seed: int = 0, *, origin_lonlat=ORIGIN_LONLAT) -> RealLikeTown:
    """A town of about ``n_buildings`` footprints (module docstring), as GeoJSON in lon/lat.

    Parameters
    ----------
    n_buildings : int
        Buildings with area to make (slivers included; the features with no area are extra).
    seed : int
        The random seed (nothing else random is read).
    origin_lonlat : (float, float)
        Where the town's south-west corner is (degrees).

    Returns
    -------
    RealLikeTown
        The FeatureCollection and the street crossings.
    """
    rng = np.random.default_rng(seed)
    frame = LocalFrame(*origin_lonlat)
    per_side = max(2, math.ceil(math.sqrt(n_buildings / 5.0)))  # blocks enough: building stops at n
    widths = rng.uniform(*BLOCK_M, per_side)
    heights_ = rng.uniform(*BLOCK_M, per_side)
    streets_x = rng.uniform(*STREETS_M, per_side + 1)
    streets_y = rng.uniform(*STREETS_M, per_side + 1)
    xs = np.concatenate([[0.0], np.cumsum(np.ravel(np.column_stack([streets_x[:-1], widths])))])
    ys = np.concatenate([[0.0], np.cumsum(np.ravel(np.column_stack([streets_y[:-1], heights_])))])
    rings: list[list] = []  # (exterior, holes)

    def add(exterior, holes=()):
        rings.append([exterior, list(holes)])

    built = 0
    for i in range(per_side):
        for j in range(per_side):
            if built >= n_buildings:
                break
            x0, x1 = xs[2 * i + 1], xs[2 * i + 2]
            y0, y1 = ys[2 * j + 1], ys[2 * j + 2]
            d = float(rng.uniform(*DEPTH_M))
            kind = rng.choice(["perimeter", "courtyard", "detached", "open"], p=[0.55, 0.15, 0.25, 0.05])
            if kind == "perimeter":
                for piece in _perimeter(x0, y0, x1, y1, d, rng):
                    add(piece)
            elif kind == "courtyard":
                add(_box(x0, y0, x1, y1), [_box(x0 + d, y0 + d, x1 - d, y1 - d)[::-1]])
            elif kind == "detached":
                for piece in _detached(x0, y0, x1, y1, rng):
                    add(piece)
            if kind != "open" and rng.random() < 0.15:  # a sliver along the south facade
                depth = float(rng.uniform(0.3, 1.0))
                add(_box(x0 + 2.0, y0 - depth, x1 - 2.0, y0))
            built = len(rings)
    features = []
    for k, (exterior, holes) in enumerate(rings[:n_buildings]):
        if k % 97 == 13 and len(exterior) == 4:  # a bow tie: the same box with two corners swapped (GEOS repairs it)
            exterior = [exterior[0], exterior[1], exterior[3], exterior[2]]
        features.append(_feature(f"way/{k}", exterior, holes, frame, _height_tags(rng)))
    for k in range(max(1, n_buildings // 500)):  # no area: a line drawn as a polygon
        x, y = xs[1] + 5.0 * k, ys[1]
        features.append(_feature(f"way/flat{k}", [[x, y], [x + 10.0, y], [x, y]], [], frame, {}))
    crossings_xy = [
        (float((xs[2 * i] + xs[2 * i + 1]) / 2), float((ys[2 * j] + ys[2 * j + 1]) / 2))
        for i in range(per_side + 1)
        if 2 * i + 1 < len(xs)
        for j in range(per_side + 1)
        if 2 * j + 1 < len(ys)
    ]
    crossings = tuple(frame.lonlat(p) for p in crossings_xy)
    geojson = {"type": "FeatureCollection", "features": features}
    return RealLikeTown(geojson, crossings, tuple(crossings_xy), min(len(rings), n_buildings))


def _feature(fid: str, exterior, holes, frame: LocalFrame, tags: dict) -> dict:
    def lonlat(ring):
        lon, lat = frame.to_lonlat(np.array([p[0] for p in ring]), np.array([p[1] for p in ring]))
        pts = [[round(float(a), 8), round(float(b), 8)] for a, b in zip(lon, lat)]
        return pts + pts[:1]

    return {
        "type": "Feature",
        "id": fid,
        "properties": {"building": "yes", **tags},
        "geometry": {"type": "Polygon", "coordinates": [lonlat(exterior), *(lonlat(h) for h in holes)]},
    }
