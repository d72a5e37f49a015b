"""Merging views stays conservative: after several real captures, no true obstacle in free space."""

import math

import shapely
from hypothesis import event, given, settings
from hypothesis import strategies as st

from tests.helpers import assert_safe
from tests.perception.test_perception import worlds_and_poses
from uavplan.mapping import PlanningProblem
from uavplan.mapping.known_map import merge_view, planning_map
from uavplan.perception.camera import Camera
from uavplan.perception.extract import extract
from uavplan.perception.synthetic import capture
from uavplan.planning import PlanningError, plan

SMALL = Camera(320, 240, math.radians(90), math.radians(30))


@settings(max_examples=15)
@given(worlds_and_poses(), st.floats(-40.0, 40.0), st.floats(-40.0, 40.0))
def test_merged_views_never_free_an_obstacle_and_plans_stay_inside(case, dx, dy):
    world, pose, seed = case
    second = (pose[0] + dx, pose[1] + dy)
    tall = shapely.union_all([b.to_shapely() for b in world.buildings if b.height >= 15.0])
    known = None
    for k, at in enumerate((pose, second)):
        if tall.distance(shapely.Point(at)) <= 2.0:
            continue
        ex = extract(capture(world, at, 15.0, SMALL, 8, seed=seed + k), SMALL, 100.0)
        known = merge_view(known, ex.center, ex.horizon_m, ex.free)
    assert tall.intersection(known.free).area <= 1e-6
    m = planning_map(known, pose)
    try:
        r = plan(PlanningProblem(m, pose, second, 10.0), "astar")
    except PlanningError as e:  # no safe plan in what is known (an endpoint in the unknown, say):
        event(f"no plan: {type(e).__name__}")  # the map's safety above was checked all the same
        return
    event("planned")
    assert_safe(PlanningProblem(m, pose, second, 10.0), r)
    assert known.free.buffer(1e-6).covers(shapely.LineString(r.path).buffer(9.9))
