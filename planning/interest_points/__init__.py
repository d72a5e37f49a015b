"""The paper's planner (section IV): eq. (13) points, eq. (9) edges, the graph, ``plan``."""
