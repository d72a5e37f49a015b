"""The paper's graph built the obvious way: every pair of vertices tested against every side.

This is the reference the lazy planner must match (same vertices, same eq. (9), Dijkstra from
networkx on the full graph) and the baseline of ``uavplan bench plan``. Its cost grows as
``V^2 * S``: usable up to a few hundred rectangles.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import cast

import networkx as nx
import numpy as np

from uavplan.mapping.world_file import PlanningProblem
from uavplan.planning.geometry.segment_distance import point_segment_distances
from uavplan.planning.interest_points.admissible_edges import admissible_mask
from uavplan.planning.interest_points.points import interest_points
from uavplan.planning.tolerance import clearance_floor


@dataclass(frozen=True)
class ExhaustiveResult:
    """Shortest path on the full graph (``path`` empty when there is none)."""

    path: tuple[tuple[float, float], ...]
    length_m: float
    vertices: int
    edges: int
    seconds: float


def exhaustive_vertices(problem: PlanningProblem) -> np.ndarray:
    """A, B and every eq. (13) point at >= rho from every side and inside the boundary.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).

    Returns
    -------
    ndarray, shape (V, 2)
        A, B, then the usable interest points (m).
    """
    m = problem.obstacle_map
    segs = m.segments()
    pts = np.unique(np.round(interest_points(segs, problem.rho), 9), axis=0)
    if len(pts) and len(segs):
        clear = np.concatenate(
            [point_segment_distances(pts[i : i + 256], segs).min(axis=1) for i in range(0, len(pts), 256)]
        )
        pts = pts[clear >= clearance_floor(problem.rho)]
    pts = pts[m.inside_boundary(pts)] if len(pts) else pts
    return np.vstack([np.array([problem.start, problem.goal], dtype=float), pts.reshape(-1, 2)])


def exhaustive_graph(problem: PlanningProblem, vertices: np.ndarray) -> nx.Graph:
    """Every admissible edge between the vertices, weighted by length (m).

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).
    vertices : ndarray, shape (V, 2)
        The graph's vertices (m).

    Returns
    -------
    networkx.Graph
        Vertex indices as nodes, every admissible pair as an edge weighted by its length
        (m).
    """
    segs = problem.obstacle_map.segments()
    i, j = np.triu_indices(len(vertices), k=1)
    edges = np.hstack([vertices[i], vertices[j]])
    ok = admissible_mask(edges, segs, problem.rho)
    graph: nx.Graph = nx.Graph()
    graph.add_nodes_from(range(len(vertices)))
    lengths = np.hypot(edges[:, 2] - edges[:, 0], edges[:, 3] - edges[:, 1])
    graph.add_weighted_edges_from(zip(i[ok].tolist(), j[ok].tolist(), lengths[ok].tolist()))
    return graph


def exhaustive_plan(problem: PlanningProblem) -> ExhaustiveResult:
    """Dijkstra (networkx) on the full graph; the baseline's time includes the graph build.

    Parameters
    ----------
    problem : PlanningProblem
        The obstacles, start A, goal B, rho (m) and speed (m/s).

    Returns
    -------
    ExhaustiveResult
        The path, its length and the time of building the graph and searching it.

    Raises
    ------
    NoPathError
        No admissible path joins A and B.
    """
    t0 = time.perf_counter()
    vertices = exhaustive_vertices(problem)
    graph = exhaustive_graph(problem, vertices)
    try:
        # with a target, networkx gives (length, the path's nodes)
        length, order = cast(tuple[float, list[int]], nx.single_source_dijkstra(graph, 0, 1))
        path = tuple((float(x), float(y)) for x, y in vertices[order])
    except nx.NetworkXNoPath:
        length, path = float("inf"), ()
    return ExhaustiveResult(path, float(length), len(vertices), graph.number_of_edges(), time.perf_counter() - t0)
