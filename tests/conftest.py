"""Shared settings: hypothesis profiles and the kernels warmed up once.

Two hypothesis profiles, chosen by ``HYPOTHESIS_PROFILE`` (default: ``ci`` when the ``CI``
variable is set, as on CI, else ``dev``):

- ``ci``: derandomized (the same examples every run, so a red CI is reproducible by running the
  suite again), health checks on;
- ``dev``: random examples, explored afresh each run, health checks on; a failure prints the
  seed to reproduce it (``--hypothesis-seed``).

No deadline in either: numba compiles a kernel on its first call, which no example should be
blamed for.
"""

import os

import pytest
from hypothesis import settings

settings.register_profile("ci", max_examples=40, deadline=None, derandomize=True, print_blob=True)
settings.register_profile("dev", max_examples=40, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else "dev"))


@pytest.fixture(scope="session", autouse=True)
def _compiled_kernels():
    from uavplan.planning.interest_points.planner import warm_up

    warm_up()
