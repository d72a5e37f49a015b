"""The flight model and the turn speed profile: the paper's trends, and where the profile helps."""

import math

import numpy as np
import pytest

from uavplan.mapping import ObstacleMap, Rectangle
from uavplan.mission.flight import Disturbances, FlightInput, G, Multirotor, clearance, fly
from uavplan.mission.turn_speed import plan_turn_speeds, turning_angles
from uavplan.mission.virtual_point import arc_lengths, constant_speed, sample


def corner(theta_deg, leg=200.0):
    a = math.radians(theta_deg)
    return ((-leg, 0.0), (0.0, 0.0), (leg * math.cos(a), leg * math.sin(a)))


def test_virtual_point_obeys_eq_1():
    path = corner(90)
    t, pos, vel = sample(path, constant_speed(path, 7.0, 2.0), 0.01)
    speeds = np.hypot(*np.diff(pos, axis=0).T) / 0.01
    assert speeds.max() <= 7.0 + 1e-9  # eq. (1): never faster than v
    assert tuple(pos[0]) == path[0] and tuple(pos[-1]) == pytest.approx(path[-1], abs=1e-9)
    assert np.all(vel[0] == 0) and np.all(vel[-1] == 0)
    # cruise time plus the two 2 m/s^2 ramps (3.5 s each, 12.25 m each)
    assert t[-1] == pytest.approx(400 / 7 + 2 * (3.5 - 12.25 / 7), abs=0.05)


def test_straight_line_error_converges_to_zero():
    tr = fly(FlightInput(((0.0, 0.0), (500.0, 0.0)), 7.0))
    cruise = (tr.t > 20) & (tr.t < 60)
    assert tr.error[cruise].max() < 1e-3
    assert tr.error[-1] < 1e-2  # settled over B after V stopped


def test_error_grows_with_turning_angle_and_speed():
    by_angle = [fly(FlightInput(corner(a), 7.0)).max_error for a in (15, 30, 45, 60, 75)]
    assert all(a < b for a, b in zip(by_angle, by_angle[1:]))
    by_speed = [fly(FlightInput(corner(60), v)).max_error for v in (5.0, 6.0, 7.0, 8.0, 9.0)]
    assert all(a < b for a, b in zip(by_speed, by_speed[1:]))


@pytest.mark.parametrize("theta", [0, 30, 45, 60, 75])
def test_paper_settings_stay_within_rho(theta):
    # 7 m/s, rho = 10 m, roll limit 45 degrees (paper Table II, section VI-B)
    assert fly(FlightInput(corner(theta), 7.0)).max_error < 10.0


def test_profile_keeps_sharp_fast_turns_under_budget():
    path = corner(150)
    plain = fly(FlightInput(path, 15.0))
    turn = plan_turn_speeds(path, 15.0, e_max=8.0)
    slowed = fly(FlightInput(path, 15.0, profile=turn.profile))
    assert plain.max_error > 10.0  # constant speed breaks rho here
    assert slowed.max_error <= 8.0
    assert 0 < turn.corner_speeds[0] < 15.0
    assert turn.slow_down_before_m[0] == pytest.approx((15.0**2 - turn.corner_speeds[0] ** 2) / 4.0)
    assert turn.time_cost_s > 0


def test_profile_leaves_gentle_turns_alone():
    turn = plan_turn_speeds(corner(20), 7.0, e_max=8.0)
    assert turn.corner_speeds == (7.0,) and turn.time_cost_s == pytest.approx(0.0, abs=0.02)


def test_profile_needs_a_budget_above_the_slowing_lag():
    with pytest.raises(ValueError, match="cannot cover the lag"):
        plan_turn_speeds(corner(90), 7.0, e_max=0.5)


def test_tilt_limit_bounds_the_acceleration():
    vehicle = Multirotor(tilt_limit=math.radians(20))
    tr = fly(FlightInput(corner(120), 12.0, vehicle=vehicle))
    v = np.diff(tr.uav, axis=0) / 0.01
    a = np.diff(v, axis=0) / 0.01 + vehicle.drag * v[:-1]  # the integrator drags with the old velocity
    assert np.hypot(*a.T).max() <= G * math.tan(math.radians(20)) * 1.001


def test_same_seed_same_flight_and_noise_matters():
    noisy = Disturbances(wind=(2.0, -1.0), gust_sigma=1.5, gnss_sigma=0.8, seed=7)
    a = fly(FlightInput(corner(60), 7.0, disturbances=noisy))
    b = fly(FlightInput(corner(60), 7.0, disturbances=noisy))
    c = fly(
        FlightInput(
            corner(60), 7.0, disturbances=Disturbances(wind=(2.0, -1.0), gust_sigma=1.5, gnss_sigma=0.8, seed=8)
        )
    )
    assert np.array_equal(a.uav, b.uav)
    assert not np.array_equal(a.uav, c.uav)
    calm = fly(FlightInput(corner(60), 7.0))
    assert a.max_error != calm.max_error


def test_steady_wind_leaves_the_expected_offset():
    # with the wind unknown to the controller, the drag it causes is rejected by the
    # cascaded P-P loop only up to drag * w / (kp kv)
    wind = 3.0
    tr = fly(FlightInput(((0.0, 0.0), (0.0, 400.0)), 7.0, disturbances=Disturbances(wind=(wind, 0.0))))
    cruise = (tr.t > 30) & (tr.t < 50)
    expected = 0.25 * wind / (1.2 * 3.0)
    assert np.median(tr.error[cruise]) == pytest.approx(expected, rel=0.05)


def test_collision_is_reported_not_hidden():
    tr = fly(FlightInput(((0.0, 0.0), (100.0, 0.0)), 7.0))
    wall = ObstacleMap((Rectangle((50.0, 0.0), 4.0, 40.0),))
    gap = clearance(tr, wall)
    assert gap.collision and gap.min_distance_m == 0.0
    assert gap.first_collision_s == pytest.approx(tr.t[np.argmax(tr.uav[:, 0] >= 48.0)], abs=0.05)
    clear = clearance(tr, ObstacleMap((Rectangle((50.0, 30.0), 4.0, 20.0),)))
    assert not clear.collision and clear.min_distance_m == pytest.approx(20.0, abs=0.05)


def test_turning_angles():
    assert np.degrees(turning_angles(corner(75))) == pytest.approx([75.0])
    assert np.degrees(turning_angles(((0, 0), (1, 0), (1, 1), (0, 1)))) == pytest.approx([90.0, 90.0])
    assert arc_lengths(((0, 0), (3, 4), (3, 10))).tolist() == [0.0, 5.0, 11.0]


def test_flight_input_round_trips_through_dict():
    import json

    from uavplan.mission.flight import FlightInput

    turn = plan_turn_speeds(corner(120), 9.0, e_max=8.0)
    flight = FlightInput(corner(120), 9.0, profile=turn.profile, disturbances=Disturbances(wind=(1.0, 2.0), seed=3))
    again = FlightInput.from_dict(json.loads(json.dumps(flight.to_dict())))
    assert again == flight
    assert np.array_equal(fly(again).uav, fly(flight).uav)


def test_flight_report_without_obstacles_round_trips():
    import json

    from uavplan.mapping import ObstacleMap
    from uavplan.mission.flight import FlightReport
    from uavplan.mission.stages import FlyInput, fly_stage

    report = fly_stage(FlyInput(FlightInput(((0.0, 0.0), (50.0, 0.0)), 7.0), ObstacleMap()))
    assert report.min_clearance_m == math.inf and not report.collision
    data = json.loads(json.dumps(report.to_dict()))  # strict JSON: no Infinity
    assert data["min_clearance_m"] is None and FlightReport.from_dict(data) == report


@pytest.mark.parametrize("turn_deg", [30.0, 60.0, 85.0])
def test_v_follows_the_exact_paths_arcs_and_keeps_rho(turn_deg):
    """V(t) along the exact method's pieces lies on its arcs (radius rho round the corner) and on
    its segments, keeps rho from every side (GEOS), and takes as long as the arcs are long."""
    import shapely

    from uavplan.mapping.scenes.synthetic_worlds import turn_world
    from uavplan.mission.virtual_point import piece_ends, piece_lengths, sample_pieces
    from uavplan.planning.exact.method import plan_exact

    world = turn_world(turn_deg)
    exact = plan_exact(world)
    profile = constant_speed(piece_ends(exact.pieces), 7.0, 2.0)
    t, pos, _ = sample_pieces(exact.pieces, profile, 0.01)
    sides = shapely.MultiLineString([s.reshape(2, 2) for s in world.obstacle_map.segments()])
    assert shapely.distance(sides, shapely.points(pos)).min() >= world.rho * (1 - 1e-9)
    arc = next(p[1] for p in exact.pieces if p[0] == "arc")
    on_arc = np.abs(np.hypot(*(pos - arc.center).T) - arc.radius) < 1e-9
    assert on_arc.sum() >= 0.8 * arc.length_m / (7.0 * 0.01)  # V spends the arc's length on the arc itself
    assert pos[0] == pytest.approx(exact.path[0]) and pos[-1] == pytest.approx(exact.path[-1])
    ramps = 7.0 / 2.0  # a ramp at each end costs v / (2 a) seconds against constant speed
    assert t[-1] == pytest.approx(piece_lengths(exact.pieces).sum() / 7.0 + ramps, abs=0.05)
    flown = fly(FlightInput(exact.path, 7.0, pieces=exact.pieces))
    assert flown.virtual[: len(pos)] == pytest.approx(pos)


def test_pieces_of_straight_segments_sample_as_the_polyline():
    from uavplan.mission.virtual_point import sample_pieces

    path = [(0.0, 0.0), (100.0, 0.0), (100.0, 60.0), (20.0, 90.0)]
    pieces = tuple(("segment", a, b) for a, b in zip(path, path[1:]))
    profile = constant_speed(path, 7.0, 2.0)
    t1, p1, v1 = sample(path, profile, 0.01)
    t2, p2, v2 = sample_pieces(pieces, profile, 0.01)
    assert np.allclose(t1, t2) and np.allclose(p1, p2, atol=1e-9) and np.allclose(v1, v2, atol=1e-6)


def test_a_flight_on_arcs_round_trips_through_the_log_and_a_plain_one_writes_no_pieces():
    from uavplan.mapping.scenes.synthetic_worlds import turn_world
    from uavplan.planning.exact.method import plan_exact

    exact = plan_exact(turn_world(60.0))
    flight = FlightInput(exact.path, 7.0, pieces=exact.pieces)
    assert FlightInput.from_dict(json_round_trip(flight.to_dict())) == flight
    assert "pieces" not in FlightInput(exact.path, 7.0).to_dict()


def json_round_trip(d):
    import json

    return json.loads(json.dumps(d))


@pytest.mark.parametrize("theta", [40.0, 90.0, 135.0])
def test_the_track_kept_passes_where_the_flight_came_closest(theta):
    """The report thins the track to every half second, but keeps the sample where the UAV came
    closest to an obstacle: the track's own distance (shapely, on the thinned polyline) is the
    clearance reported, to within the flight's step, for a turn flown past a post outside it
    (where the half-second chords cut away from the post and the thinned track alone would
    report more room than the UAV had)."""
    import shapely

    from uavplan.mission.flight import FlightReport

    path = corner(theta, 60.0)
    tr = fly(FlightInput(path, 9.0))
    a = math.radians(theta) / 2 - math.pi / 2  # the bisector out of the turn: chords cut away from it
    mid = tr.uav[np.argmin(np.hypot(*tr.uav.T))]  # mid-turn: where the flight passes the corner
    post = Rectangle(tuple(mid + 3.0 * np.array([math.cos(a), math.sin(a)])), 2.0, 2.0, 0.3)
    report = FlightReport.of(tr, ObstacleMap((post,)))
    kept = shapely.LineString(report.track).distance(shapely.Polygon(post.corners()))
    every = fly(FlightInput(path, 9.0)).uav[:: max(1, round(0.5 / (tr.t[1] - tr.t[0])))]
    assert len(report.track) < len(tr.uav) / 10
    assert kept == pytest.approx(report.min_clearance_m, abs=9.0 * (tr.t[1] - tr.t[0]))
    assert shapely.LineString(every).distance(shapely.Polygon(post.corners())) > kept  # thinning alone missed it


def test_a_flight_carries_the_gnss_error_it_starts_with_and_reports_where_it_ended():
    """``Disturbances.gnss_start``: the controller's fix starts off by exactly that error and wanders
    from it by the same Ornstein-Uhlenbeck process (correlation ``gnss_time``): over a 20 s leg
    with a 600 s correlation time it stays near its start, and the report gives its last value.
    The UAV flies where it believes the path is, so its track is offset by about minus the error."""
    from uavplan.mission.flight import FlightReport

    start = (1.2, -0.8)
    path = ((0.0, 0.0), (150.0, 0.0))
    moved = []
    for seed in range(9):
        carried = Disturbances(gnss_sigma=1.0, gnss_time=600.0, seed=seed, gnss_start=start)
        tr = fly(FlightInput(path, 7.0, disturbances=carried))
        report = FlightReport.of(tr, ObstacleMap())
        moved.append(math.hypot(report.gnss_error_end[0] - start[0], report.gnss_error_end[1] - start[1]))
    # over about 27 s each axis moves by sigma sqrt(1 - exp(-2 t / tau)) = 0.3 m (a median of
    # 0.35 m); an error drawn afresh would lie some 1.7 m from the start
    assert np.median(moved) < 0.7, moved
    cruise = (tr.t > 5) & (tr.t < tr.flight_time_s - 5)
    assert np.median(tr.uav[cruise, 1]) == pytest.approx(0.8, abs=0.4)  # flown at minus the fix's y error
    own = fly(FlightInput(path, 7.0, disturbances=Disturbances(gnss_sigma=1.0, gnss_time=600.0, seed=8)))
    assert not np.allclose(own.uav, tr.uav)  # without a start, a draw of its own


def test_the_gnss_error_carried_on_stays_within_the_bound_the_margins_are_sized_for():
    """Carried on from a capture (``start`` given), the flight's GNSS error never leaves 3 sigma, the
    bound every capture's margin assumes (``mission.pose.BOUND_SIGMAS``); a draw of its own (no
    start) is the plain process, which does (100,000 steps with a 2 s correlation time)."""
    from uavplan.mission.flight import _ou
    from uavplan.mission.pose import BOUND_SIGMAS

    carried = _ou(np.random.default_rng(3), 100_000, 0.5, 2.0, 0.05, start=(1.4, 0.3))
    plain = _ou(np.random.default_rng(3), 100_000, 0.5, 2.0, 0.05)
    assert tuple(carried[0]) == (1.4, 0.3)
    assert np.hypot(*carried.T).max() <= BOUND_SIGMAS * 0.5 * (1 + 1e-12)
    assert np.hypot(*plain.T).max() > BOUND_SIGMAS * 0.5
