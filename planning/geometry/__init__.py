"""Plane geometry the planners share: distances, hulls, containment, a spatial grid, fast angles."""
