"""The ``order_tour`` stage: the order from what the UAV knows, the current destination kept,
the energy for the rest of the tour and the way home; the scenario's targets."""

import itertools
import json
import math

import numpy as np
import pytest

from uavplan.mapping.errors import InputError
from uavplan.mapping.scenario import parse_scenario
from uavplan.mapping.scenes.trap_scenarios import courtyard_closed, lat_lon
from uavplan.mapping.world_file import Destination
from uavplan.mission.strategies.free_space import optimistic_lengths
from uavplan.mission.tour import TourChoice, TourInput, order_tour

PLACES = (
    Destination("a", (100.0, 0.0)),
    Destination("b", (100.0, 100.0)),
    Destination("c", (0.0, 100.0)),
    Destination("far", (2000.0, 0.0)),
)


def tour_input(**changes) -> TourInput:
    base = dict(
        known=None,
        position=(0.0, 0.0),
        home=(0.0, 0.0),
        destinations=PLACES,
        pending=(0, 1, 2),
        current=None,
        rho=10.0,
        energy_left_j=80 * 10_000.0,
        energy_per_m=80.0,
    )
    base.update(changes)
    return TourInput(**base)


def straight_best(points, home, order_of):
    """Every order by hand: the shortest closed tour over straight lines."""

    def length(o):
        pts = [points[0], *(order_of[k] for k in o), home]
        return sum(math.dist(p, q) for p, q in zip(pts, pts[1:]))

    return min(itertools.permutations(order_of), key=length), length


def test_with_nothing_known_the_order_is_the_shortest_over_straight_lines():
    out = order_tour(tour_input())
    coords = {k: PLACES[k].point for k in (0, 1, 2)}
    best, length = straight_best([(0.0, 0.0)], (0.0, 0.0), coords)
    assert length(out.order) == pytest.approx(length(best))
    assert out.estimated_m == pytest.approx(400.0) and out.not_attempted == ()


def test_the_current_destination_stays_first():
    out = order_tour(tour_input(current=1))
    assert out.order[0] == 1 and sorted(out.order) == [0, 1, 2]


def test_the_energy_leaves_out_what_the_estimate_cannot_fit():
    out = order_tour(tour_input(pending=(0, 1, 2, 3), energy_left_j=80 * 1000.0))
    assert 3 in out.not_attempted and sorted(out.order) == [0, 1, 2]  # "far" alone needs 4000 m
    assert out.estimated_m <= 1000.0
    nothing = order_tour(tour_input(pending=(3,), current=3, energy_left_j=80 * 1000.0))
    assert nothing.order == () and nothing.not_attempted == (3,)
    assert "not attempted (energy): far" in nothing.reason


def test_a_wall_seen_lengthens_the_estimate_round_it():
    # a wall of evidence between the UAV and "a" (x = 50, y from -200 to 60): the way to "a" goes round it
    wall = np.array([[50.0, y, 0.5] for y in np.arange(-200.0, 60.0, 1.0)])
    d = optimistic_lengths(wall, [(0.0, 0.0), (100.0, 0.0), (0.0, 100.0)], 10.0)
    assert d[0, 2] == pytest.approx(100.0)  # clear: straight
    round_the_end = math.dist((0, 0), (50, 69.5)) + math.dist((50, 69.5), (100, 0))
    assert d[0, 1] == pytest.approx(round_the_end, rel=0.1) and d[0, 1] == d[1, 0]
    assert d[1, 2] >= math.dist((100, 0), (0, 100))


class Known:
    def __init__(self, evidence):
        self.evidence = evidence


def test_walls_seen_reorder_the_tour_and_the_order_is_the_best_over_the_estimates():
    rng = np.random.default_rng(4)
    places = tuple(Destination(f"p{k}", tuple(map(float, rng.uniform(-300, 300, 2)))) for k in range(5))
    plain = order_tour(tour_input(destinations=places, pending=tuple(range(5)), position=(0.0, 0.0), home=(0.0, -50.0)))
    changed = 0
    for seed in range(12):
        r = np.random.default_rng(seed)
        a, b = r.uniform(-300, 300, 2), r.uniform(-300, 300, 2)
        wall = np.column_stack([np.linspace(a[0], b[0], 300), np.linspace(a[1], b[1], 300), np.full(300, 0.5)])
        i = tour_input(known=Known(wall), destinations=places, pending=tuple(range(5)), home=(0.0, -50.0))
        out = order_tour(i)
        d = optimistic_lengths(wall, [(0.0, 0.0), *(p.point for p in places), (0.0, -50.0)], 10.0)

        def length(o, d=d):
            nodes = [0, *(k + 1 for k in o), 6]
            return sum(d[u, v] for u, v in zip(nodes, nodes[1:]))

        assert length(out.order) == pytest.approx(min(length(o) for o in itertools.permutations(range(5))))
        assert out.estimated_m == pytest.approx(length(out.order))
        changed += out.order not in (plain.order,)
    assert changed >= 1  # what the UAV has seen changes the order


def test_the_record_round_trips():
    out = order_tour(tour_input(current=2))
    assert TourChoice.from_dict(json.loads(json.dumps(out.to_dict()))) == out
    i = tour_input(current=2)
    assert TourInput.from_dict(json.loads(json.dumps(i.to_dict()))) == i


def scenario_with_targets(targets):
    raw = courtyard_closed()
    raw.pop("target")
    raw["targets"] = targets
    return raw


def test_scenario_targets_are_named_in_order():
    raw = scenario_with_targets([{**lat_lon(300, 170), "name": "north"}, lat_lon(480, 0)])
    sc = parse_scenario(raw, "tour.json")
    assert [d.name for d in sc.destinations] == ["north", "target 1"]
    assert sc.destinations[1].point == pytest.approx((480.0, 0.0), abs=1e-3)


@pytest.mark.parametrize(
    "targets, message",
    [
        ([], "tour.json: targets: no destination"),
        ([lat_lon(300, 170), lat_lon(300, 170)], "destination 1 ('target 1')"),
        ([{**lat_lon(300, 170), "name": "n"}, {**lat_lon(206, 0), "name": "wall"}], "destination 1, 'wall'"),
        ([{**lat_lon(300, 170), "name": 3}], "targets[0].name: expected a non-empty text"),
        ([{"lat": 200, "lon": 2.35}], "targets[0]"),
        ([lat_lon(0, 0)], "is the start itself"),
    ],
)
def test_bad_targets_are_named(targets, message):
    with pytest.raises(InputError) as e:
        parse_scenario(scenario_with_targets(targets), "tour.json")
    assert message in str(e.value)
