"""``uavplan bench``: the benchmarks, their peers and their tables."""
