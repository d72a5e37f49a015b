"""Bug1 temporary targets on known maps, the map merge's conservatism, and the energy rule."""

import math

import pytest
import shapely

from mapping.known_map import KnownMap, free_region, merge_view, planning_map
from mission.bug1 import NoReachableRegion, choose_target
from mission.energy import check_energy


def disk(c, r):
    return shapely.Point(c).buffer(r, quad_segs=64)


def test_target_inside_the_reachable_region_is_the_target():
    known = KnownMap(disk((0, 0), 150), disk((0, 0), 150))
    t = choose_target(known, (0, 0), (50, 20), 10.0)
    assert t.kind == "target" and t.point == (50, 20)


def test_target_beyond_the_known_map_gives_the_closest_reachable_point():
    known = KnownMap(disk((0, 0), 150), disk((0, 0), 150))
    t = choose_target(known, (0, 0), (700, 0), 10.0)
    assert t.kind == "temporary"
    assert t.point[0] == pytest.approx(150 - 10.0 * 1.01, abs=0.05) and abs(t.point[1]) < 0.05
    assert t.distance_to_target_m == pytest.approx(700 - t.point[0], abs=1e-6)


def test_obstructing_obstacle_gives_a_point_rho_from_its_contour():
    wall = shapely.box(40, -200, 60, 200)  # across the whole known disk
    free = disk((0, 0), 150).difference(wall)
    known = KnownMap(free, disk((0, 0), 150))
    t = choose_target(known, (0, 0), (100, 0), 10.0)
    assert t.kind == "temporary"
    assert shapely.Point(t.point).distance(wall) == pytest.approx(10.1, abs=0.05)  # rho (1 % spare) from it
    assert t.point[0] < 40  # on the UAV's side of the wall


def test_the_uavs_own_piece_is_used():
    walled = disk((0, 0), 150).difference(shapely.box(-200, -5, 200, 5))  # two halves
    known = KnownMap(walled, disk((0, 0), 150))
    t = choose_target(known, (0, 50), (0, -100), 10.0)
    assert t.point[1] > 0  # the target is in the other half: stop at this half's edge


def test_no_room_at_all():
    known = KnownMap(disk((0, 0), 5), disk((0, 0), 150))
    with pytest.raises(NoReachableRegion, match="rho = 10 m"):
        choose_target(known, (0, 0), (100, 0), 10.0)


def test_merging_views_only_adds_free_space():
    a = merge_view(None, (0, 0), 150, [100.0] * 60, 6.0)
    b = merge_view(a, (80, 0), 150, [20.0] * 60, 6.0)
    assert b.free.covers(a.free.buffer(-1e-6))  # what a certified stays certified
    assert b.area.covers(a.area.buffer(-1e-6))
    assert b.blocked().area < a.blocked().area + math.pi * 150**2  # and the map grew
    m = planning_map(b, (80, 0))
    assert m.boundary is not None and len(m.polygons) >= 1


def test_free_region_is_inside_the_arcs():
    star = free_region((0, 0), [50.0] * 60, 6.0)
    corners = shapely.get_coordinates(star)
    assert max(math.hypot(x, y) for x, y in corners) <= 50.0 + 1e-9  # chords lie inside the circle
    assert star.area > 0.99 * math.pi * 50**2


def test_energy_needs_the_way_back():
    ok = check_energy(100_000, leg_m=300, home_route_m=400, energy_per_m=80)
    assert ok.go and ok.needed_j == 80 * (300 + 300 + 400)
    short = check_energy(79_999, leg_m=300, home_route_m=400, energy_per_m=80)
    assert not short.go and "needs 80000 J, 79999 J left" in short.reason
    assert check_energy(0, 0, 0).go
    with pytest.raises(ValueError):
        check_energy(-1, 0, 0)
