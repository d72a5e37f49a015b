"""The orchestrator and all I/O: files, the ``uavplan`` command line, plots, benchmarks."""
