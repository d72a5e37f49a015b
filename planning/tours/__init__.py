"""Tours on a known map: legs between every pair of places, then the order (Held-Karp)."""
