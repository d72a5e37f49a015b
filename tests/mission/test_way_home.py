"""The way home the energy check counts and the UAV flies (``Mission.way_home_m``): planned in
the certified map, even when home itself lies beside a wall (docs/navigation.md, "The energy")."""

from __future__ import annotations

import math

import shapely

from uavplan.mapping.scenario import parse_scenario
from uavplan.mapping.scenes.families import dead_end
from uavplan.mission.mission_loop import MISSION_METHOD, Mission
from uavplan.mission.navigation import Strategy
from uavplan.mission.stages import STAGES, MapSource, StageName
from uavplan.pipeline.bench.missions import QUICK_CAMERA


def run(name, inputs):
    return STAGES[StageName(name)].run(inputs)


def test_home_beside_a_wall_is_reached_by_a_planned_way_not_by_the_route_flown_back():
    """The start is 3 m from a wall: no plan may end there (rho 10 m), and the first leg begins
    with an escape. Once the UAV has been into the dead end and out again, the route flown back
    would take it into the dead end once more; the way home must be planned to where the escape
    came out, then along the escape back to the start."""
    raw = dead_end(3)
    raw["camera"] = QUICK_CAMERA
    raw["battery_j"] = 1e9
    raw["buildings"] = [*raw["buildings"], {"center": [-7.0, 0.0], "width": 8.0, "length": 8.0, "height": 30.0}]
    scenario = parse_scenario(raw, "dead end, a wall beside the start")
    mission = Mission(scenario, run, Strategy.FREE_SPACE, False, MapSource.FREE_REGION, MISSION_METHOD)
    while not mission.done and mission.route_m < 3 * math.dist(mission.fix, scenario.start) + 100:
        mission.iterate()
    assert not mission.done and mission.summary.escapes == 1
    length, way = mission.way_home_from_here()  # as the flight home asks for it
    assert way is not None, "the route flown back was taken"
    path, _ = way
    # the oracle, GEOS on the true world: the way ends at the start through the escape's end,
    # keeps rho from every tall building until that last stretch, and is no longer than it is
    assert tuple(path[-1]) == tuple(scenario.start) and tuple(path[-2]) == tuple(mission.route[1])
    tall = shapely.union_all([b.to_shapely() for b in scenario.world.buildings if b.height >= scenario.altitude])
    assert tall.distance(shapely.LineString(path[:-1])) >= 0.999 * scenario.rho
    assert length == shapely.LineString(path).length or abs(length - shapely.LineString(path).length) < 1e-6 * length
    assert length < mission.route_m / 2  # the dead end is not flown again
