"""The data shipped with uavplan (``uavplan.data``): the paper's worlds, the bundled scenarios,
the Helsinki footprints and the Foxglove layout, read through ``importlib.resources``
(``uavplan.pipeline.files.bundled``)."""
