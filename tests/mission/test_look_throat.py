"""Where a look before a give-up aims (``free_space.throat``) and when a place is looked at again
(``navigation._look_pose``): a gate's centre, whatever the way's angle and offset through it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.mission.strategies.free_space import throat


def gate_evidence(centre, angle: float, width_m: float, step_m: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Wall points every ``step_m`` along a straight wall 60 m long each side of a gate
    ``width_m`` wide centred at ``centre``, the wall turned by ``angle``, each point's u 2 m (one
    side) or 2.5 m (the other) at the wall's end, growing by 0.1 m a metre along it; and the two
    wall ends."""
    along = np.array([math.cos(angle), math.sin(angle)])
    c = np.asarray(centre, float)
    s = np.arange(width_m / 2, width_m / 2 + 60.0, step_m)
    pts = np.vstack([c + s[:, None] * along, c - s[:, None] * along])
    ends = np.array([c + width_m / 2 * along, c - width_m / 2 * along])
    u = np.concatenate([2.0 + 0.1 * (s - width_m / 2), 2.5 + 0.1 * (s - width_m / 2)])
    return np.column_stack([pts, u]), ends


@settings(max_examples=60, deadline=None)
@given(
    angle=st.floats(0.0, 2 * math.pi),
    width=st.floats(12.0, 32.0),
    offset=st.floats(-0.25, 0.25),
    cross=st.floats(-0.7, 0.7),
    cx=st.floats(-500.0, 500.0),
    cy=st.floats(-500.0, 500.0),
)
def test_the_throat_of_a_way_through_a_gate_is_the_gates_centre(angle, width, offset, cross, cx, cy):
    ev, ends = gate_evidence((cx, cy), angle, width)
    along = np.array([math.cos(angle), math.sin(angle)])
    normal = np.array([-along[1], along[0]])
    through = np.array([cx, cy]) + offset * width * along  # where the way crosses the wall line
    heading = normal * math.cos(cross) + along * math.sin(cross)
    path = np.array([through - 25.0 * heading, through + 25.0 * heading])
    leave = path[0] + 3.0 * heading  # the way leaves reach 22 m before the gate
    section = throat(path, ev, leave, 30.0)
    assert section is not None
    # the oracle: the gate's centre is the wall ends' midpoint, by construction, and the width
    # the walls seen leave there is the distance between the ends (points every 0.5 m)
    assert math.dist(section.middle, ends.mean(axis=0)) <= 1.0
    assert abs(section.width - width) <= 1.0
    sides = sorted(min(math.dist(side, end) for end in ends) for side in (section.left, section.right))
    assert sides[1] <= 1.0 and math.dist(section.left, section.right) == pytest.approx(section.width)
    assert 4.5 <= section.spread <= 4.5 + 2 * 0.1 * sides[1] + 1e-9  # the two ends' u, 2 and 2.5 m


def test_no_throat_without_walls_on_both_sides():
    path = np.array([[0.0, -30.0], [0.0, 30.0]])
    assert throat(path, np.zeros((0, 3)), path[0], 30.0) is None  # no wall seen
    wall_left = np.column_stack([np.full(50, -8.0), np.linspace(-30, 30, 50), np.full(50, 2.0)])
    assert throat(path, wall_left, path[0], 30.0) is None  # a wall on one side only


def test_a_way_beside_the_reachable_region_is_followed_where_the_region_goes():
    """The reachable region is a strip 100 m long (a corridor's middle); the optimistic way runs
    parallel to it 3 m outside. Its own leave point is where the UAV stands; the one beside the
    region is at the strip's far end, on the region, and is returned."""
    import shapely

    from uavplan.mapping.known_map import KnownMap
    from uavplan.mission.navigation import NavigationState, TargetInput, _beside_band, _beside_leave_point
    from uavplan.mission.strategies.free_space import leave_point
    from uavplan.mission.targets import MARGIN, reachable_region

    rho = 10.0
    grow = rho * MARGIN
    free = shapely.box(-grow, -2 - grow, 100 + grow, 2 + grow)
    known = KnownMap(free, free.buffer(50.0))
    at = (0.0, 0.0)
    situation = TargetInput(known, at, (300.0, 5.0), rho, 2.5, 150.0, NavigationState())
    region = reachable_region(known, at, rho)
    assert region.bounds == pytest.approx((0.0, -2.0, 100.0, 2.0), abs=0.05)
    path = np.array([[0.0, 5.0], [300.0, 5.0]])
    own, along, _ = leave_point(path, region)
    assert along == 0.0  # the way itself is outside the region from its start
    got = _beside_leave_point(situation, path, region, _beside_band(situation, region))
    assert got is not None and region.covers(shapely.Point(got))
    assert 95.0 <= got[0] <= 100.0  # where the region ends, under the way's band's end
    far = np.array([[0.0, 12.0], [300.0, 12.0]])  # 10 m outside: not beside it
    assert _beside_leave_point(situation, far, region, _beside_band(situation, region)) is None
