"""The scene families draw valid scenes of their kind, and the GEOS labeller says of each what
the family's own geometry says (widths against 2 rho and the pose margin, worked out by hand
here), whatever the turn and the wall build."""

import math

import numpy as np
import pytest
import shapely

from uavplan.mapping.scenario import parse_scenario
from uavplan.mapping.scenes import families as fam
from uavplan.mapping.scenes.labels import BAND_CLOSED, BAND_WAY, CLOSED, LABELS, WAY, label_scene, optimum_length_m

SEEDS = range(4)
# default noise: 3 sigma GNSS + (rho + m) tan(3 sigma heading), solved for m (the UAV sees a wall
# from no nearer than rho + m); a wall seen is placed no tighter than half of the extractor's 1 m
# corner margin beyond that
TAN_H = math.tan(math.radians(3.0))
MARGIN = (1.5 + 10.0 * TAN_H) / (1 - TAN_H)
PROOF_MARGIN = MARGIN + 0.5


def _tall(raw):
    """The scenario and its tall buildings, by GEOS here (not the labeller's own helper)."""
    s = parse_scenario(raw, raw["name"])
    return s, shapely.union_all([b.to_shapely() for b in s.world.buildings if b.height >= s.altitude])


@pytest.mark.parametrize("name", sorted(fam.FAMILIES))
def test_every_family_draws_valid_labelled_scenes(name):
    for seed in SEEDS:
        raw = fam.FAMILIES[name](seed)
        s = parse_scenario(raw, raw["name"])  # the validating parser accepts it
        label = label_scene(raw)
        assert label["label"] in LABELS and label["expected"]
        assert s.world.buildings
        assert raw == fam.FAMILIES[name](seed)  # seeded: the same scene again


def _width_label(width, rho=10.0):
    """A gate of ``width`` between two straight wall ends: the label from the numbers alone."""
    if width > 2 * (rho + MARGIN) + 0.05:
        return WAY
    if width > 2 * rho + 0.05:
        return BAND_WAY
    if width > 2 * (rho - PROOF_MARGIN) + 0.05:
        return BAND_CLOSED
    return CLOSED


def _near_an_edge(width):
    return min(abs(width - 2 * (10 + MARGIN)), abs(width - 20), abs(width - 2 * (10 - PROOF_MARGIN))) < 0.1


def test_a_gate_is_labelled_by_its_width():
    checked = set()
    for seed in range(200):  # until every label is met (closed gates, under 14.7 m, are 1 in 20)
        raw = fam.gap(seed)
        width = float(raw["description"].split("gate ")[1].split(" m")[0])
        if _near_an_edge(width):  # a drawn width within 5 cm of a label's edge: either label is right
            continue
        assert label_scene(raw)["label"] == _width_label(width), (seed, width)
        checked.add(_width_label(width))
        if checked == set(LABELS) and seed >= 40:
            break
    assert checked == set(LABELS)  # the draws span the band and both sides of it


def test_rings_touching_at_corners_are_closed_and_diagonal_gaps_by_width():
    seen = set()
    for seed in range(30):
        raw = fam.ring(seed)
        label = label_scene(raw)["label"]
        if "touching only at corners" in raw["description"]:
            assert label == CLOSED
            seen.add("corners")
        else:
            width = float(raw["description"].split("gap ")[1].split(" m")[0])
            if not _near_an_edge(width):
                assert label == _width_label(width), (seed, width, label)
                seen.add(label)
    assert {"corners", WAY, BAND_WAY} <= seen


@pytest.mark.parametrize("build", fam.BUILDS)
def test_every_build_covers_the_same_ground(build):
    """One polygon, overlapping rectangles and touching rectangles of the same walls cover the
    same ground (overlaps stick out only where a thickness-wide bar crosses a corner's
    outside, by up to 2 m)."""
    walls = [[(50, 0), (150, 0), (150, 80), (70, 80)], [(100, -40), (100, 0)]]
    reference = shapely.union_all(
        [shapely.LineString(w).buffer(5, cap_style="square", join_style="mitre") for w in walls]
    )
    got = shapely.union_all(
        [_tall({**_scene(fam.walls_to_buildings(walls, 10.0, build, np.random.default_rng(0), 0.0))})[1]]
    )
    assert got.symmetric_difference(reference).area < (0.02 * reference.area if build == "overlapping" else 1.0)
    joined_up = got.buffer(0.01)  # touching faces are rounded to the millimetre in the file
    assert got.is_valid and len(getattr(joined_up, "geoms", [joined_up])) == 1  # one connected obstacle


def _scene(buildings):
    return fam.scenario("t", "t", buildings, (300.0, 0.0), 0.0, np.random.default_rng(0))


def test_a_turn_turns_everything_and_changes_no_label():
    raw = fam.u_trap(3)
    s, tall = _tall(raw)
    base = label_scene(raw)["label"]
    # the same walls, built again at other angles
    rng = np.random.default_rng(7)
    walls = [[(400, 90), (150, 90), (150, -90), (400, -90)]]
    labels = set()
    for angle in rng.uniform(0, 2 * math.pi, 5):
        scene = fam.scenario(
            "t", "t", fam.walls_to_buildings(walls, 10.0, "touching", rng, angle), (300.0, 0.0), angle, rng
        )
        _, t = _tall(scene)
        assert t.area == pytest.approx(10.0 * (180 + 2 * 250 + 10), rel=0.02)
        labels.add(label_scene(scene)["label"])
    assert labels == {WAY} and base in LABELS


def test_heights_stay_near_the_altitude_and_only_tall_walls_count():
    for seed in range(8):
        raw = fam.heights(seed)
        hs = {b["height"] for b in raw["buildings"]}
        assert all(0.05 <= abs(h - raw["altitude"]) <= 0.5 for h in hs)
        s, tall = _tall(raw)
        low = [b for b in s.world.buildings if b.height < s.altitude]
        assert all(not tall.contains(b.to_shapely().centroid) for b in low)


def test_near_wall_places_start_and_target_just_beyond_rho():
    for seed in range(6):
        raw = fam.near_wall(seed)
        s, tall = _tall(raw)
        d_start = tall.distance(shapely.Point(s.start))
        d_target = tall.distance(shapely.Point(s.target))
        assert 10.2 - 1e-6 <= d_start <= 15.0 + 1e-6 and 10.2 - 1e-6 <= d_target <= 15.0 + 1e-6


def test_long_trips_cross_2_km_through_200_buildings():
    for seed in range(2):
        s = parse_scenario(fam.long_trip(seed), "t")
        assert math.dist(s.start, s.target) >= 2000 and len(s.world.buildings) >= 200


def test_tours_have_3_to_6_destinations_clear_of_the_buildings():
    for seed in range(3):
        raw = fam.tour(seed)
        s, tall = _tall(raw)
        assert 3 <= len(s.destinations) <= 6
        assert all(tall.distance(shapely.Point(d.point)) > 30 for d in s.destinations)


def test_battery_short_exactly_when_its_factor_is_below_one():
    for seed in range(8):
        raw = fam.battery(seed)
        factor = float(raw["description"].split("battery ")[1].split(" x")[0])
        label = label_scene(raw)
        if label["optimum_m"] is not None:
            assert label["battery_short"] == (factor < 1.0)


def test_the_visibility_graph_optimum_matches_the_exact_planner():
    """Two shortest ways that share no code: GEOS + networkx here, tangents and arcs there."""
    from uavplan.mapping.world_file import PlanningProblem
    from uavplan.planning.exact.method import plan_exact

    for make, seed in ((fam.long_wall, 0), (fam.u_trap, 1), (fam.comb, 2), (fam.double_u, 0)):
        raw = make(seed)
        s = parse_scenario(raw, "t")
        problem = PlanningProblem(s.world.obstacles(s.altitude), tuple(s.start), tuple(s.target), s.rho, s.speed)
        exact = plan_exact(problem, timed=False).length_m
        graph = optimum_length_m(raw, quad_segs=32)
        assert graph <= exact * (1 + 1e-6)  # inscribed arcs: never longer
        assert graph == pytest.approx(exact, rel=2e-3)


def test_a_scene_the_parser_refuses_is_a_row_not_the_end_of_the_sweep():
    """A generator's bad scene (here a destination at the start) becomes an ``error`` row,
    never right; the sweep's other rows are kept."""
    from uavplan.pipeline.bench.missions import one_mission, right, summarise

    raw = fam.FAMILIES["tour"](0)
    bad = {**raw, "targets": [{**raw["targets"][0]}, {"lat": raw["origin"]["lat"], "lon": raw["origin"]["lon"]}]}
    item = {"name": "bad", "class": "tour", "scenario": bad, "family": "tour", "seed": 0}
    row = one_mission({**item, "strategy": "free-space", "map": "free-region", "method": "exact"})
    assert row["outcome"] == "error" and "is the start itself" in row["reason"]
    assert not right(row)
    assert summarise([row], "variant")["free-space"]["errors"] == 1


@pytest.mark.parametrize("seed", [5009, 5022, 5027])
def test_tour_destinations_are_never_inside_a_building(seed):
    """Seeds whose destinations once fell inside low buildings (3 rho from the tall ones only)."""
    from uavplan.mapping.scenario import parse_scenario

    parse_scenario(fam.FAMILIES["tour"](seed), f"tour_{seed}")


def test_a_closed_courtyard_admits_energy_only_below_three_laps_round_it():
    """Without a way the proof must see the whole enclosure: a battery under AMPLE (3) laps round
    it admits ``energy`` beside ``no_path``. The lap here by Minkowski's perimeter formula (a
    convex hull grown by rho is 2 pi rho longer), not the labeller's GEOS buffer."""
    closed = [raw for raw in (fam.courtyard(seed) for seed in range(40)) if label_scene(raw)["label"] == CLOSED]
    assert len(closed) >= 2
    for raw in closed[:2]:
        s, tall = _tall(raw)
        hull = tall.convex_hull
        there = max(hull.distance(shapely.Point(s.start)) - s.rho, 0.0)
        lap = 2 * there + hull.length + 2 * math.pi * s.rho
        for factor, energy_right in ((0.97, True), (1.03, False)):
            raw = dict(raw, battery_j=round(3.0 * lap * raw["energy_per_m"] * factor, 1))
            label = label_scene(raw)
            assert label["proof_lap_m"] == pytest.approx(lap, rel=0.005)
            assert ("energy" in label["expected"]) == energy_right and "no_path" in label["expected"]
