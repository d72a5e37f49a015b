"""Shared settings: hypothesis without deadlines (numba compiles on first use), kernels warmed up."""

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "default", max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much]
)
settings.load_profile("default")


@pytest.fixture(scope="session", autouse=True)
def _compiled_kernels():
    from uavplan.planning.interest_points.planner import warm_up

    warm_up()
