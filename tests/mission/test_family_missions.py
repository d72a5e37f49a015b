"""Whole missions on the scene families (``mapping.scenes.families``), a fast seed of each,
judged by the families' GEOS labels (``mapping.scenes.labels``: the true tall buildings grown
with shapely, sharing no code with the mission) and by an independent clearance check of every
planned leg and the flown track against the true tall buildings (shapely distances).

The slow sweep over many seeds is a benchmark (``uavplan bench missions --families all``); this
keeps one seed of every family (and of the families Bug1 goes round) in the suite: about two
minutes with 320 x 240 photos.
"""

import math

import numpy as np
import pytest
import shapely

from uavplan.mapping.scenario import parse_scenario
from uavplan.mapping.scenes.families import FAMILIES, draw_walls, gate_scene, scenario, walls_to_buildings
from uavplan.mapping.scenes.labels import label_scene, tall_buildings
from uavplan.mission.targets import TargetKind
from uavplan.pipeline.mission_run import run_unrecorded

QUICK = {"width": 320, "height": 240}
SEED = 1  # the families' seed in the suite (the sweep's seeds are in docs/benchmarks.md)
BUG1_FAMILIES = ("u", "double_u", "comb", "spiral", "dead_end", "long_wall", "ring", "courtyard", "maze", "heights")


def fly_and_judge(raw: dict, strategy: str):
    """Fly ``raw`` with ``strategy``; the ending must be one its label allows, an ``unresolved``
    must name its places, and nothing planned or flown may come closer to a true tall building
    than rho (planned) or touch one (flown)."""
    raw = {**raw, "camera": dict(QUICK)}
    label = label_scene(raw)
    scenario = parse_scenario(raw, raw["name"])
    summary = run_unrecorded(scenario, strategy=strategy)
    outcome = summary.outcome.value
    assert outcome in label["expected"], (raw["name"], label["label"], outcome, summary.reason)
    if outcome == "unresolved":
        assert summary.uncertain_places, summary.reason
    tall = tall_buildings(scenario)
    for path in summary.planned_paths:
        if len(path) >= 2:
            assert shapely.LineString(path).distance(tall) >= scenario.rho * (1 - 1e-6), (raw["name"], path)
    for track in summary.flown_tracks:
        if len(track) >= 2:
            assert shapely.LineString(track).distance(tall) > 0.0, raw["name"]
    return label, summary


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_free_space_is_right_on_every_family(family):
    fly_and_judge(FAMILIES[family](SEED), "free-space")


@pytest.mark.parametrize("family", BUG1_FAMILIES)
def test_bug1_is_right_on_the_families_it_goes_round(family):
    fly_and_judge(FAMILIES[family](SEED), "bug1")


def test_bug1_goes_on_where_the_inset_region_parts_from_the_destination():
    """ring_17008 (a ring with a 26.9 m diagonal gap, its destination in the wedge seen through
    it): the reachable region came within rho of the destination through the gap, the one kept
    rho / 20 inside its edge did not, and Bug1 stopped "as close as is safe" 120 m short of a
    destination free-space reaches. That is no place beside a wall: Bug1 goes on and arrives."""
    label, summary = fly_and_judge(FAMILIES["ring"](17008), "bug1")
    assert label["label"] == "way" and summary.outcome.value == "reached", summary.reason


def test_a_gate_is_looked_at_again_from_where_the_uav_stands_while_looks_certify_more():
    """gap_17121 (a 24.49 m gate, 0.2 m above the band's edge): Bug1 goes round, goes on with
    free-space and looks at the gate; one look leaves the gate's mouth a little short of the
    certified width a way needs, and no nearer pose is left. While each look certifies more of
    the place, it looks again from where it stands (four looks), and flies through; with no look
    again it ends ``unresolved`` after one (measured with the look again removed). The scene
    was gap_17011 (24.77 m) until the evidence lost its constant 1 m corner margin (2026-12-24):
    its gate then needed one look only."""
    label, summary = fly_and_judge(FAMILIES["gap"](17121), "bug1")
    assert label["label"] == "way" and summary.outcome.value == "reached", summary.reason
    assert summary.target_kinds.count(TargetKind.LOOK) >= 2


def _gate(width: float, seed: int = 0) -> dict:
    import numpy as np

    rng = np.random.default_rng([seed, 77])
    angle, build, thickness = draw_walls(rng)
    return gate_scene(rng, width, angle, build, thickness, f"gate {width:g} m")


def test_a_wide_gate_is_flown_and_a_narrow_one_proven_closed():
    """Far from the band's edges both ways: a gate of 2 rho + 10 m is reached, one of 2 rho - 8 m
    is proven closed (``bench gates`` measures where between the two this camera decides)."""
    label, summary = fly_and_judge(_gate(30.0), "free-space")
    assert label["label"] == "way" and summary.outcome.value == "reached"
    label, summary = fly_and_judge(_gate(12.0), "free-space")
    assert label["label"] == "closed" and summary.outcome.value == "no_path"


def _tour_with_a_band_gate() -> dict:
    """A tour of three destinations; the middle one lies in a courtyard whose only gate is 21 m
    wide: wider than 2 rho (a rho-safe way exists, so nothing can prove it closed)
    and narrower than what the stated margins let any capture certify (2 (rho + m), 24.3 m)."""
    # the wall ends' centre lines 25 m apart, 4 m thick: 21 m between the ends
    walls = [[(-90.0, 12.5), (-90.0, 40.0), (-160.0, 40.0), (-160.0, -40.0), (-90.0, -40.0), (-90.0, -12.5)]]
    buildings = walls_to_buildings(walls, 4.0, "polygon", np.random.default_rng(0), 0.0)
    raw = scenario("tour with a band gate", "", buildings, (250.0, 0.0), 0.0, np.random.default_rng(0))
    s = parse_scenario(raw, raw["name"])
    # the courtyard's place in the middle of the shortest tour (541 m; every other order is
    # 635 m): second whichever way round the tour is flown, so a destination is still to come
    places = [(-60.0, 120.0), (-125.0, 0.0), (-60.0, -120.0)]
    lonlats = [s.frame.lonlat(p) for p in places]
    raw["targets"] = [{"lon": lon, "lat": lat, "name": f"place {i}"} for i, (lon, lat) in enumerate(lonlats)]
    del raw["target"]
    raw["battery_j"] = 3_000_000
    return raw


def test_a_tour_tries_an_unresolved_destination_again_after_the_others():
    """The tour's second destination lies behind a gate in the band (``_tour_with_a_band_gate``):
    ``unresolved``. The tour defers it, visits the others, and tries it again (afresh, with the
    map they added) before giving it up: so it is settled after every destination reached, and
    its reason names the gate."""
    raw = {**_tour_with_a_band_gate(), "camera": dict(QUICK)}
    label = label_scene(raw)
    assert label["labels"] == ["way", "band_way", "way"]  # the oracle agrees the gate is in the band
    summary = run_unrecorded(parse_scenario(raw, raw["name"]), strategy="free-space")
    reached = [d for d in summary.destinations if d["status"].value == "reached"]
    skipped = [d for d in summary.destinations if d["status"].value == "skipped"]
    assert reached and skipped
    for d in skipped:
        assert d["reason"].startswith("unresolved")
        assert d["iteration"] > max(r["iteration"] for r in reached)
    assert [d["name"] for d in skipped] == ["place 1"] and "walls seen" in skipped[0]["reason"]
    # the place is named at the gate (the wall ends' middle, (-90, 0)), measured across it: 21 m
    # between the true ends, within the evidence's uncertainty either side (2 e, e = m + 0.5 m)
    (place,) = summary.uncertain_places
    assert math.dist(place["centre"], (-90.0, 0.0)) < 5.0
    assert abs(place["width_m"] - 21.0) < 2 * (label["margin_m"] + 0.5)
    # the walls' uncertainty brackets the true 21 m; the camera certified no more across than is
    # free, and less than a way needs there, so the walls seen would have to be farther apart
    assert place["width_m"] <= 21.0 <= place["width_max_m"]
    assert 0.0 < place["certified_m"] <= 21.0 and place["needed_m"] > place["width_m"]


@pytest.mark.parametrize("seed", [9020, 9035])
def test_a_way_the_proof_leaves_open_by_a_hair_is_looked_at_and_proven_closed(seed):
    """Rings whose walls seen leave a narrow way for a point keeping rho - u: the strategy looks
    at that place from nearer (smaller u) instead of ending ``unresolved``, and proves the ring
    closed; without that look both end ``unresolved`` (measured). They were rings 9016 and 9704
    (docs/benchmarks.md) until the evidence lost its constant 1 m corner margin (2026-12-24):
    those are now proven without a look."""
    label, summary = fly_and_judge(FAMILIES["ring"](seed), "free-space")
    assert label["label"] == "closed" and summary.outcome.value == "no_path", summary.reason
    assert TargetKind.LOOK in summary.target_kinds
