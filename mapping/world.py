"""The ground truth of a synthetic town: buildings (footprint + height) on flat ground.

Only ``perception.synthetic`` (the camera's view) and the evaluation see it; the planner sees
what perception made of it. Buildings lower than the flight altitude are not obstacles.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import shapely

from uavplan.mapping.obstacle_map import ObstacleMap, PolygonObstacle
from uavplan.mapping.rectangle import Rectangle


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

    def to_shapely(self) -> shapely.Polygon:
        """The footprint as a shapely polygon (made once).

        Returns
        -------
        shapely.Polygon
            The footprint (m).
        """
        return self._polygon

    @functools.cached_property
    def _polygon(self) -> shapely.Polygon:
        return shapely.Polygon(self.outline())

    def to_dict(self) -> dict:
        """The scenario file's form: the rectangle's keys, or ``polygon``, with ``height``.

        Returns
        -------
        dict
            The building's JSON object (read back by ``mapping.scenario.parse_building``).
        """
        if isinstance(self.footprint, Rectangle):
            return {**self.footprint.to_dict(), "height": self.height}
        return {"polygon": [list(p) for p in self.footprint.exterior], "height": self.height}


@dataclass(frozen=True)
class World:
    """Buildings on a flat ground plane (z = 0), local ENU metres."""

    buildings: tuple[Building, ...]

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
        tall = [b for b in self.buildings if b.height >= altitude]
        rects = tuple(b.footprint for b in tall if isinstance(b.footprint, Rectangle))
        polys = tuple(b.footprint for b in tall if isinstance(b.footprint, PolygonObstacle))
        return ObstacleMap(rects, polys)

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
        p = shapely.Point(xy)
        for i, b in enumerate(self.buildings):
            if b.to_shapely().covers(p):
                return i
        return None

    def to_dict(self) -> dict:
        """The scenario file's form: ``{"buildings": [...]}``.

        Returns
        -------
        dict
            The JSON object.
        """
        return {"buildings": [b.to_dict() for b in self.buildings]}

    @classmethod
    def from_dict(cls, data: dict) -> World:
        """The world from the scenario file's form, validated (``mapping.scenario.parse_building``).

        Parameters
        ----------
        data : dict
            ``{"buildings": [...]}``.

        Returns
        -------
        World
            The world.

        Raises
        ------
        InputError
            A bad building (named by index).
        """
        from uavplan.mapping.scenario import parse_building

        return cls(tuple(parse_building(b, None, f"buildings[{i}]") for i, b in enumerate(data["buildings"])))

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
    """A closed trimesh prism: the footprint extruded from z = 0 to ``height`` (m).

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

    ring = np.asarray(footprint.exterior.coords)[:-1]
    n = len(ring)
    tris = [np.asarray(t.exterior.coords)[:3] for t in shapely.constrained_delaunay_triangles(footprint).geoms]
    index = {tuple(p): k for k, p in enumerate(ring.tolist())}
    cap = np.array([[index[tuple(p)] for p in t.tolist()] for t in tris])
    cap = np.array([t if shapely.LinearRing(ring[t]).is_ccw else t[::-1] for t in cap])
    vertices = np.vstack([np.column_stack([ring, np.zeros(n)]), np.column_stack([ring, np.full(n, height)])])
    k = np.arange(n)
    j = (k + 1) % n
    sides = np.vstack([np.column_stack([k, j, j + n]), np.column_stack([k, j + n, k + n])])
    faces = np.vstack([cap[:, ::-1], cap + n, sides])
    return trimesh.Trimesh(vertices, faces, process=False)
