"""The exact method: the shortest rho-keeping path of tangents and arcs, and its reference."""
