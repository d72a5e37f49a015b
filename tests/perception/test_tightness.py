"""Tightness: the extraction certifies most of what the camera can see, and still nothing that
is not free (judged on the ground truth with shapely, independently of the extractor)."""

import math
import statistics

import pytest
import shapely

from uavplan.mapping import Rectangle
from uavplan.mapping.world import Building, World
from uavplan.perception.camera import Camera
from uavplan.perception.extract import ExtractionSettings, extract
from uavplan.perception.judge import coverage, line_of_sight_bound, pose_uncertainty_bound
from uavplan.perception.synthetic import capture

CAMERA = Camera()  # the scenarios' 640 x 480
ALTITUDE, HORIZON = 15.0, 150.0


def block(x0, y0, x1, y1, height=40.0):
    return Building(Rectangle(((x0 + x1) / 2, (y0 + y1) / 2), x1 - x0, y1 - y0, 0.0), height)


SCENES = {
    # a 24 m street between two long blocks
    "street": (World((block(-140, 12, 140, 60), block(-140, -60, 140, -12))), (0.0, 0.0)),
    # a low building (8 m, flown over) in front of a tall one
    "low_in_front": (World((block(20, -20, 40, 20, 8.0), block(110, -30, 140, 30))), (0.0, 0.0)),
    # a crossing of two streets: four blocks, one in each quadrant
    "corner": (
        World(
            (block(12, 12, 90, 90), block(-90, 12, -12, 90), block(-90, -90, -12, -12), block(12, -90, 90, -12, 25.0))
        ),
        (0.0, 0.0),
    ),
}


def judged(world, pose, first_yaw, seed, settings=None):
    settings = settings or ExtractionSettings()
    photos = capture(world, pose, ALTITUDE, CAMERA, 8, seed=seed, first_yaw=first_yaw)
    ex = extract(photos, CAMERA, HORIZON, settings)
    disk = shapely.Point(pose).buffer(HORIZON, quad_segs=64)
    tall = shapely.union_all([b.to_shapely() for b in world.buildings if b.height >= ALTITUDE])
    visible = line_of_sight_bound([b.to_shapely() for b in world.buildings], pose, HORIZON)
    cover = shapely.union_all([shapely.Polygon(r.corners()) for r in ex.rectangles])
    return (
        ex,
        coverage(ex.free, visible, disk),
        tall.intersection(ex.free).area,
        tall.intersection(disk).difference(cover).area,
    )


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_most_of_the_visible_ground_is_certified_and_nothing_else(scene):
    world, pose = SCENES[scene]
    perfect, noisy = [], []
    visible = line_of_sight_bound([b.to_shapely() for b in world.buildings], pose, HORIZON)
    defaults = ExtractionSettings()
    bound = pose_uncertainty_bound(
        visible, pose, math.radians(3 * defaults.heading_sigma_deg), 3 * defaults.gnss_sigma_m
    )
    for first_yaw in (0.0, 0.3, 1.1):
        for seed in (0, 1):
            for settings, out in (
                (ExtractionSettings(gnss_sigma_m=0.0, heading_sigma_deg=0.0), perfect),
                (defaults, noisy),
            ):
                ex, cov, missed_free, missed_rects = judged(world, pose, first_yaw, seed, settings)
                assert missed_free <= 1e-6 and missed_rects <= 1e-6, (first_yaw, seed, missed_free, missed_rects)
                assert len(shapely.get_coordinates(ex.free)) <= 2 * settings.max_vertices
                out.append((cov["certified_over_visible"], ex.free.intersection(bound).area / bound.area))
    # with the pose known, nearly all of the line-of-sight bound (measured 0.957 on the street,
    # 0.972 at the corner; the merged-sector extractor before 0.925 and 0.941, the first one,
    # 6-degree sectors and a 3-pixel erosion, 0.45 and 0.72); over the low building more (1.27:
    # the rays pass over it)
    assert statistics.median(r for r, _ in perfect) >= (1.2 if scene == "low_in_front" else 0.94), perfect
    # with 3 sigma of heading and GNSS to allow for, nearly all of what any sound extractor
    # could keep (measured 0.911 on the street, 0.945 at the corner; before 0.796 and 0.853)
    assert min(b for _, b in noisy) >= 0.9, noisy
    assert max(r for r, _ in noisy) - min(r for r, _ in noisy) < 0.05, noisy  # the photos' headings hardly matter


def test_rays_over_a_low_building_certify_its_roof_and_beyond():
    world, pose = SCENES["low_in_front"]
    ex, _, _, _ = judged(world, pose, 0.0, 0)
    # from 15 m the ground behind the 8 m roof shows from x = 86 m to the tall face at x = 110
    assert ex.free.covers(shapely.LineString([(0.0, 0.0), (85.0, 0.0)]))
    assert not ex.free.intersects(shapely.box(110, -30, 140, 30))


def test_uncertainty_costs_free_space_and_none_goes_missing():
    world, pose = SCENES["corner"]
    sure = judged(world, pose, 0.0, 0, ExtractionSettings(gnss_sigma_m=0.0, heading_sigma_deg=0.0))
    unsure = judged(world, pose, 0.0, 0, ExtractionSettings(gnss_sigma_m=2.0, heading_sigma_deg=3.0))
    assert unsure[1]["certified_over_visible"] < sure[1]["certified_over_visible"] - 0.05
    assert sure[2] <= 1e-6 and unsure[2] <= 1e-6


def test_line_of_sight_bound_matches_the_shadow_of_one_building():
    square = shapely.box(40, -10, 60, 10)
    visible = line_of_sight_bound([square], (0.0, 0.0), 150.0)
    # the shadow: the square and everything behind its two silhouette corners (40, -10), (40, 10)
    far = 1000.0
    shadow = shapely.Polygon([(40, -10), (far, -10 * far / 40), (far, 10 * far / 40), (40, 10)]).union(square)
    disk = shapely.Point(0, 0).buffer(150.0, quad_segs=256)
    exact = disk.difference(shadow)
    assert visible.area == pytest.approx(exact.area, rel=2e-3)
    assert visible.symmetric_difference(exact).area < 0.005 * exact.area
    assert line_of_sight_bound([square], (50.0, 0.0), 150.0).is_empty  # inside a building: sees nothing


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_the_papers_map_frees_less_than_the_free_region_and_nothing_that_is_not_free(scene):
    """``--map rectangles``: the horizon disk less the rectangles lies inside the certified free
    region (so it frees no obstacle either), and gives some of it away: a rectangle round a 6
    degree sector reaching 150 m is some 16 m across at its far end, so in a street it covers
    most of the street."""
    world, pose = SCENES[scene]
    tall = shapely.union_all([b.to_shapely() for b in world.buildings if b.height >= ALTITUDE])
    for first_yaw, seed in ((0.0, 0), (0.7, 1)):
        ex = judged(world, pose, first_yaw, seed)[0]
        paper = ex.free_of_rectangles()
        assert paper.difference(ex.free).area <= 1e-6 * ex.free.area
        assert tall.intersection(paper).area <= 1e-6
        assert 0 < paper.area < ex.free.area  # measured: 16-18 % in the street, 12 % at the crossing, 98 % low_in_front


def test_with_the_estimated_pose_nothing_that_is_not_free_is_certified_over_many_seeds():
    """Photos rendered at the true pose, extracted at the estimated one (GNSS fix and heading
    estimate drawn by ``mission.pose``, up to 3 sigma off, and four poses at exactly 3 sigma of
    both): the margins keep every obstacle out of the free region and under the rectangles,
    judged on the truth."""
    from dataclasses import replace

    from uavplan.mission.pose import pose_error

    settings = ExtractionSettings()
    bound_m, bound_rad = 3 * settings.gnss_sigma_m, math.radians(3 * settings.heading_sigma_deg)
    at_the_bound = [
        (bound_m * math.cos(a), bound_m * math.sin(a), sign * bound_rad)
        for a, sign in ((0.3, 1), (1.9, -1), (3.5, 1), (5.1, -1))
    ]  # the worst the margins allow
    worst = 0.0
    for scene in sorted(SCENES):
        world, pose = SCENES[scene]
        tall = shapely.union_all([b.to_shapely() for b in world.buildings if b.height >= ALTITUDE])
        for seed in range(12 + len(at_the_bound)):
            drawn = pose_error(seed, settings.gnss_sigma_m, settings.heading_sigma_deg)
            dx, dy, dyaw = drawn if seed < 12 else at_the_bound[seed - 12]
            worst = max(
                worst,
                math.hypot(dx, dy) / (3 * settings.gnss_sigma_m),
                abs(dyaw) / math.radians(3 * settings.heading_sigma_deg),
            )
            photos = [
                replace(p, position=(pose[0] + dx, pose[1] + dy, ALTITUDE), yaw=p.yaw + dyaw)
                for p in capture(world, pose, ALTITUDE, CAMERA, 8, seed=seed, first_yaw=0.2 * seed)
            ]
            ex = extract(photos, CAMERA, HORIZON, settings)
            disk = shapely.Point(ex.center).buffer(HORIZON, quad_segs=64)
            cover = shapely.union_all([shapely.Polygon(r.corners()) for r in ex.rectangles])
            assert tall.intersection(ex.free).area <= 1e-6, (scene, seed)
            assert tall.intersection(disk).difference(cover).area <= 1e-6, (scene, seed)
    assert worst >= 1 - 1e-9  # the errors reached the margins
