"""The ground truth of a town: buildings (footprint + height) on flat ground.

Only ``perception.synthetic`` (the camera's view) and the evaluation see it; the planner sees
what perception made of it. Buildings lower than the flight altitude are not obstacles. A
footprint may have holes (courtyards: open to the sky, walled in). A town of thousands of
buildings is indexed once (a GEOS STRtree), so a capture pays only for what is in its range
(``World.around``), not for the whole town.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import shapely

from uavplan.mapping.obstacle_map import ObstacleMap, PolygonObstacle
from uavplan.mapping.rectangle import Rectangle
from uavplan.mapping.validate import Fields
from uavplan.mapping.world_file import RECTANGLE_KEYS, parse_rectangle, parse_ring


@dataclass(frozen=True)
class Building:
    """A footprint (rectangle or polygon, m) extruded from the ground to ``height`` (m)."""

    footprint: Rectangle | PolygonObstacle
    height: float

    def outline(self) -> np.ndarray:
        """The footprint's exterior corners (K, 2), counter-clockwise (read-only: made once,
        a building never changes, and every capture and judge asks for it).

        Returns
        -------
        ndarray, shape (K, 2)
            The corners (m).
        """
        return self._outline

    @functools.cached_property
    def _outline(self) -> np.ndarray:
        if isinstance(self.footprint, Rectangle):
            ring = self.footprint.corners()
        else:
            ring = np.array(self.footprint.exterior, dtype=float)  # a copy: made read-only below
            ring = ring if shapely.LinearRing(ring).is_ccw else ring[::-1].copy()
        ring.setflags(write=False)
        return ring

    def holes(self) -> tuple[np.ndarray, ...]:
        """The footprint's holes (courtyards), each (K, 2) clockwise: the building lies left of
        every wall, as it does of the exterior's (read-only).

        Returns
        -------
        tuple of ndarray
            The holes' corners (m); empty for a rectangle or a polygon without holes.
        """
        return self._holes

    @functools.cached_property
    def _holes(self) -> tuple[np.ndarray, ...]:
        if isinstance(self.footprint, Rectangle):
            return ()
        out = []
        for hole in self.footprint.holes:
            ring = np.array(hole, dtype=float)
            ring = ring[::-1].copy() if shapely.LinearRing(ring).is_ccw else ring
            ring.setflags(write=False)
            out.append(ring)
        return tuple(out)

    def to_shapely(self) -> shapely.Polygon:
        """The footprint as a shapely polygon, holes included (made once).

        Returns
        -------
        shapely.Polygon
            The footprint (m).
        """
        return self._polygon

    @functools.cached_property
    def _polygon(self) -> shapely.Polygon:
        return shapely.Polygon(self.outline(), self.holes())

    def to_dict(self) -> dict:
        """The scenario file's form: the rectangle's keys, or ``polygon``, with ``height``.

        Returns
        -------
        dict
            The building's JSON object (read back by ``parse_building``).
        """
        if isinstance(self.footprint, Rectangle):
            return {**self.footprint.to_dict(), "height": self.height}
        out: dict = {"polygon": [list(p) for p in self.footprint.exterior], "height": self.height}
        if self.footprint.holes:
            out["holes"] = [[list(p) for p in hole] for hole in self.footprint.holes]
        return out


def _obstacle_map(buildings) -> ObstacleMap:
    """The footprints of ``buildings`` as an obstacle map: rectangles, then polygons."""
    rects = tuple(b.footprint for b in buildings if isinstance(b.footprint, Rectangle))
    polys = tuple(b.footprint for b in buildings if isinstance(b.footprint, PolygonObstacle))
    return ObstacleMap(rects, polys)


@dataclass(frozen=True)
class World:
    """Buildings on a flat ground plane (z = 0), local ENU metres.

    ``ids`` names each building by its index in the whole town when this world is a part of one
    (``around``): the renderer colours and labels a building by it, so a part renders exactly
    as the whole does in its range. Empty: the buildings are the whole town, in order.
    """

    buildings: tuple[Building, ...]
    ids: tuple[int, ...] = ()

    def __post_init__(self):
        if self.ids and len(self.ids) != len(self.buildings):
            raise ValueError(f"{len(self.ids)} ids for {len(self.buildings)} buildings")

    def town_ids(self) -> np.ndarray:
        """Each building's index in the whole town (``ids``, or 0 .. n - 1).

        Returns
        -------
        ndarray of int
            The indices.
        """
        return np.asarray(self.ids, dtype=np.int64) if self.ids else np.arange(len(self.buildings), dtype=np.int64)

    @functools.cached_property
    def _index(self) -> shapely.STRtree:
        return shapely.STRtree([b.to_shapely() for b in self.buildings])

    def near(self, xy, distance: float) -> np.ndarray:
        """Indices of the buildings within ``distance`` (m) of the point (x, y), ascending.

        Parameters
        ----------
        xy : tuple of float
            (x, y), m.
        distance : float
            The range (m); a footprint at exactly this distance is in it.

        Returns
        -------
        ndarray of int
            The buildings' indices in ``buildings``.
        """
        if not self.buildings:
            return np.zeros(0, dtype=np.int64)
        hits = self._index.query(shapely.Point(xy), predicate="dwithin", distance=float(distance))
        return np.sort(hits).astype(np.int64)

    def around(self, xy, distance: float) -> World:
        """The part of the town within ``distance`` (m) of (x, y), each building keeping its
        index in the whole town (``ids``): what a camera there with that range can see.

        Parameters
        ----------
        xy : tuple of float
            (x, y), m.
        distance : float
            The range (m).

        Returns
        -------
        World
            The nearby buildings.
        """
        keep = self.near(xy, distance)
        ids = self.town_ids()[keep]
        return World(tuple(self.buildings[k] for k in keep), tuple(int(i) for i in ids))

    def obstacles(self, altitude: float) -> ObstacleMap:
        """The buildings at least as tall as ``altitude`` (m), as an obstacle map.

        Parameters
        ----------
        altitude : float
            Flight altitude (m above the ground).

        Returns
        -------
        ObstacleMap
            The tall buildings' footprints.
        """
        return _obstacle_map([b for b in self.buildings if b.height >= altitude])

    @functools.cached_property
    def _tall_indices(self) -> dict:
        return {}  # altitude (m) -> (the tall buildings' indices, their STRtree or None)

    def _tall_index(self, altitude: float) -> tuple[np.ndarray, shapely.STRtree | None]:
        if altitude not in self._tall_indices:
            tall = np.array([k for k, b in enumerate(self.buildings) if b.height >= altitude], dtype=np.int64)
            tree = shapely.STRtree([self.buildings[k].to_shapely() for k in tall]) if len(tall) else None
            self._tall_indices[altitude] = (tall, tree)
        return self._tall_indices[altitude]

    def obstacles_near(self, altitude: float, points, margin: float) -> ObstacleMap:
        """The obstacles at ``altitude`` (m) that can be nearest to a flight along ``points``
        (a polyline, m) that strays at most ``margin / 2`` (m) from it: those within the
        nearest one's distance plus ``margin``. Any farther one is more than ``margin / 2``
        farther from the flight than the nearest, so the flight's clearance against this part
        is its clearance against the whole town.

        Parameters
        ----------
        altitude : float
            Flight altitude (m): lower buildings are not obstacles.
        points : sequence of (x, y)
            The planned flight (m).
        margin : float
            Twice the most the flight strays from ``points`` (m).

        Returns
        -------
        ObstacleMap
            The obstacles that matter, in the order ``obstacles`` gives them.
        """
        tall, tree = self._tall_index(float(altitude))
        if tree is None:
            return ObstacleMap((), ())
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        pts = pts[np.concatenate([[True], np.any(np.diff(pts, axis=0) != 0.0, axis=1)])]  # GEOS: no zero-length line
        line = shapely.LineString(pts) if len(pts) > 1 else shapely.Point(pts[0])
        _, nearest = tree.query_nearest(line, return_distance=True)
        hits = np.sort(tree.query(line, predicate="dwithin", distance=float(nearest[0]) + float(margin)))
        return _obstacle_map([self.buildings[k] for k in tall[hits]])

    def distances(self, altitude: float, xy) -> np.ndarray:
        """Each point's distance (m) to the nearest building at least ``altitude`` (m) tall
        (0 inside one; infinite when there is none), through the STRtree: a town's size costs
        a logarithm, not a factor.

        Parameters
        ----------
        altitude : float
            Flight altitude (m).
        xy : array_like, shape (N, 2)
            The points (m).

        Returns
        -------
        ndarray, shape (N,)
            The distances (m).
        """
        pts = np.asarray(shapely.points(np.asarray(xy, dtype=float).reshape(-1, 2)))
        _, tree = self._tall_index(float(altitude))
        out = np.full(len(pts), np.inf)
        if tree is not None and len(pts):
            (which, _), gap = tree.query_nearest(pts, return_distance=True, all_matches=False)
            out[which] = gap
        return out

    def building_at(self, xy) -> int | None:
        """Index of a building whose footprint holds the point (x, y), or None.

        Parameters
        ----------
        xy : tuple of float
            (x, y), m.

        Returns
        -------
        int or None
            The building's index, or None.
        """
        if not self.buildings:
            return None
        hits = self._index.query(shapely.Point(xy), predicate="intersects")  # covers, for a point
        return int(min(hits)) if len(hits) else None

    def to_dict(self) -> dict:
        """The scenario file's form: ``{"buildings": [...]}``.

        Returns
        -------
        dict
            The JSON object.
        """
        out: dict = {"buildings": [b.to_dict() for b in self.buildings]}
        if self.ids:
            out["ids"] = list(self.ids)
        return out

    @classmethod
    def from_dict(cls, data: dict) -> World:
        """The world from the scenario file's form, validated (``parse_building``).

        Parameters
        ----------
        data : dict
            ``{"buildings": [...]}``, and ``ids`` for a part of a town.

        Returns
        -------
        World
            The world.

        Raises
        ------
        InputError
            A bad building (named by index).
        """
        buildings = tuple(parse_building(b, None, f"buildings[{i}]") for i, b in enumerate(data["buildings"]))
        return cls(buildings, tuple(int(i) for i in data.get("ids", ())))

    def to_trimesh(self):
        """The town as a trimesh Scene (ground plate and extruded buildings), e.g. to export GLB.

        Returns
        -------
        trimesh.Scene
            One mesh per building, and the ground.
        """
        import trimesh

        scene = trimesh.Scene()
        for i, b in enumerate(self.buildings):
            mesh = prism_mesh(b.to_shapely(), b.height)
            # vertex colours: face colours make trimesh convert through scipy when writing GLB
            mesh.visual.vertex_colors = [200, 90, 60, 255] if i % 2 else [70, 110, 200, 255]
            scene.add_geometry(mesh, geom_name=f"building_{i}")
        if self.buildings:
            xy = np.vstack([b.outline() for b in self.buildings])
            lo, hi = xy.min(axis=0) - 50, xy.max(axis=0) + 50
            ground = trimesh.creation.box(extents=[*(hi - lo), 0.2])
            ground.apply_translation([*(lo + hi) / 2, -0.1])
            ground.visual.vertex_colors = [90, 150, 70, 255]
            scene.add_geometry(ground, geom_name="ground")
        return scene


def prism_mesh(footprint: shapely.Polygon, height: float):
    """A closed trimesh prism: the footprint extruded from z = 0 to ``height`` (m), its
    courtyards walled.

    The caps are triangulated with GEOS (constrained Delaunay), so no triangulation engine is
    needed beside shapely.

    Parameters
    ----------
    footprint : shapely.Polygon
        The footprint (m).
    height : float
        The prism's height (m).

    Returns
    -------
    trimesh.Trimesh
        The closed prism.
    """
    import trimesh

    footprint = shapely.orient_polygons(footprint)  # exterior CCW, holes CW: the material left of every wall
    rings = [np.asarray(r.coords)[:-1] for r in (footprint.exterior, *footprint.interiors)]
    ring = np.vstack(rings)
    n = len(ring)
    triangles = shapely.get_parts(shapely.constrained_delaunay_triangles(footprint))
    tris = [shapely.get_coordinates(t)[:3] for t in triangles]
    index = {tuple(p): k for k, p in enumerate(ring.tolist())}
    cap = np.array([[index[tuple(p)] for p in t.tolist()] for t in tris])
    cap = np.array([t if shapely.LinearRing(ring[t]).is_ccw else t[::-1] for t in cap])
    vertices = np.vstack([np.column_stack([ring, np.zeros(n)]), np.column_stack([ring, np.full(n, height)])])
    sides = []
    first = 0
    for r in rings:  # each ring's walls, facing away from the material
        k = first + np.arange(len(r))
        j = first + (np.arange(len(r)) + 1) % len(r)
        sides += [np.column_stack([k, j, j + n]), np.column_stack([k, j + n, k + n])]
        first += len(r)
    faces = np.vstack([cap[:, ::-1], cap + n, *sides])
    return trimesh.Trimesh(vertices, faces, process=False)


def parse_building(data, source, path) -> Building:
    """A building from its file form: a rectangle or ``polygon``, with ``height`` (m).

    Parameters
    ----------
    data : dict
        The building's JSON object.
    source : str or None
        The input's file name, for error messages (None: not from a file).
    path : str
        Where it is in the file (``buildings[3]``), for error messages.

    Returns
    -------
    Building
        The building.

    Raises
    ------
    InputError
        A missing or bad field (named).
    """
    f = Fields(data, source, path)
    height = f.number("height", positive=True)
    if "polygon" in f.data:
        f.reject_unknown({"polygon", "holes", "height", "name"})
        exterior = parse_ring(f.data["polygon"], source, f.where("polygon"))
        holes = tuple(parse_ring(h, source, f"{f.where('holes')}[{k}]") for k, h in enumerate(f.list("holes")))
        footprint = PolygonObstacle(exterior, holes)
        if holes and not footprint.to_shapely().is_valid:
            reason = shapely.is_valid_reason(footprint.to_shapely())
            raise f.fail("holes", f"not holes of the polygon (each inside it, apart from the others): {reason}")
        return Building(footprint, height)
    f.reject_unknown(RECTANGLE_KEYS)
    return Building(parse_rectangle({k: v for k, v in f.data.items() if k != "height"}, source, path), height)
