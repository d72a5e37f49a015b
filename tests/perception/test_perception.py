"""Camera, renderer, segmenter and extractor; above all the safety property: no true obstacle
point inside the horizon lies in the map's free space (checked with GEOS)."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from uavplan.mapping import InputError, Rectangle
from uavplan.mapping.obstacle_map import PolygonObstacle
from uavplan.mapping.world import Building, World
from uavplan.perception.camera import Camera, ground_point
from uavplan.perception.extract import ExtractionSettings, extract
from uavplan.perception.raster import GROUND_LABEL
from uavplan.perception.segment import MIN_SATURATION, ground_mask
from uavplan.perception.synthetic import FACADES, GROUND, ROOF, SKY_HIGH, SKY_LOW, capture, ray_cast, render

SMALL = Camera(320, 240, math.radians(90), math.radians(30))


def test_projection_and_back_projection_agree():
    cam = Camera()
    u, v = np.array([10.5, 320.0, 600.25]), np.array([470.0, 300.0, 200.5])
    rays = cam.rays(0.7, u, v)
    ground = ground_point((3.0, -2.0, 15.0), rays)
    pu, pv = cam.project(np.column_stack([ground, np.zeros(3)]), (3.0, -2.0, 15.0), 0.7)
    assert pu == pytest.approx(u, abs=1e-9) and pv == pytest.approx(v, abs=1e-9)


def test_horizon_row_separates_ground_from_sky():
    cam = Camera()
    row = cam.horizon_row()
    assert cam.rays(0.0, [320.0], [row - 1])[0, 2] > 0 > cam.rays(0.0, [320.0], [row + 1])[0, 2]


def test_render_depth_of_a_wall():
    wall = World((Building(Rectangle((20.0, 0.0), 2.0, 40.0), 40.0),))  # its face at x = 19
    photo = render(wall, (0.0, 0.0, 15.0), 0.0, SMALL, pixel_sigma=0.0)
    r, c = SMALL.height // 2, SMALL.width // 2
    ray = SMALL.rays(0.0, [c + 0.5], [r + 0.5])[0]
    assert photo.label[r, c] == 0  # 30 degrees down, the ray is still 4 m up at x = 19
    assert photo.depth[r, c] == pytest.approx(19.0 / ray[0], rel=1e-9)
    assert photo.label[-1, c] == GROUND_LABEL  # the bottom row sees the ground in front of the wall
    assert photo.label[0, c] == 0  # the wall (40 m tall) fills the top row straight ahead


def patch(rgb, noise=4.0, seed=0):
    img = np.full((40, 40, 3), rgb, float) + np.random.default_rng(seed).normal(0, noise, (40, 40, 3))
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


@pytest.mark.parametrize("colour", list(FACADES) + [ROOF, SKY_LOW, SKY_HIGH])
def test_no_facade_roof_or_sky_colour_is_ground(colour):
    assert not ground_mask(patch(colour * 0.55)).any()  # the darkest shading
    assert not ground_mask(patch(np.minimum(colour * 1.0, 255))).any()


def test_ground_is_ground_and_doubt_is_obstacle():
    assert ground_mask(patch(GROUND, noise=8.0)).mean() > 0.5
    washed_out = GROUND + (255 - GROUND) * 0.8  # a pale green: saturation too low to trust
    assert not ground_mask(patch(washed_out)).any()
    dark = GROUND * 0.25
    assert not ground_mask(patch(dark)).any()
    mask = ground_mask(patch(GROUND, noise=0.0), erode_px=3)
    assert not mask[:, :3].any() and not mask[:, -3:].any() and mask[:, 3:-3].all()  # sideways only
    mask = ground_mask(patch(GROUND, noise=0.0), erode_px=0, erode_rows_px=2)
    assert not mask[:2].any() and mask[2:-2].all()
    assert MIN_SATURATION > 0


@st.composite
def worlds_and_poses(draw):
    n = draw(st.integers(1, 7))
    coord = st.floats(-120.0, 120.0)
    buildings = tuple(
        Building(
            Rectangle(
                (draw(coord), draw(coord)),
                draw(st.floats(5.0, 40.0)),
                draw(st.floats(5.0, 40.0)),
                draw(st.floats(0.0, math.pi)),
            ),
            draw(st.floats(5.0, 40.0)),
        )
        for _ in range(n)
    )
    world = World(buildings)
    pose = (draw(st.floats(-30.0, 30.0)), draw(st.floats(-30.0, 30.0)))
    tall = [b.to_shapely() for b in buildings if b.height >= 15.0]
    assume(all(g.distance(shapely.Point(pose)) > 2.0 for g in tall))
    return world, pose, draw(st.integers(0, 1000))


@given(worlds_and_poses())
def test_free_space_is_free_for_certain(case):
    world, pose, seed = case
    photos = capture(world, pose, 15.0, SMALL, 8, pixel_sigma=4.0, seed=seed)
    ex = extract(photos, SMALL, 100.0)
    disk = shapely.Point(pose).buffer(100.0, quad_segs=64)
    truth = shapely.union_all([b.to_shapely() for b in world.buildings if b.height >= 15.0])
    cover = shapely.union_all([shapely.Polygon(r.corners()) for r in ex.rectangles])
    missed = truth.intersection(disk).difference(cover)
    assert missed.area <= 1e-6, missed.area
    assert truth.intersection(ex.free).area <= 1e-6  # the free region the mission plans in, too
    for r in ex.rectangles:  # nothing reported beyond the horizon (plus the GNSS margin and hull)
        assert shapely.Polygon(r.corners()).distance(shapely.Point(pose)) < 100.0


def test_tightness_is_measured_and_low_buildings_cost_nothing():
    low = World((Building(Rectangle((40.0, 0.0), 20.0, 20.0), 8.0),))
    photos = capture(low, (0.0, 0.0), 15.0, SMALL, 8, seed=1)
    ex = extract(photos, SMALL, 100.0)
    # a building below the flight altitude is seen over: the way east stays open
    assert ex.sector_ranges_m[0] > 60.0 and ex.free_share() > 0.5
    tall = World((Building(Rectangle((40.0, 0.0), 20.0, 20.0), 30.0),))
    ex_tall = extract(capture(tall, (0.0, 0.0), 15.0, SMALL, 8, seed=1), SMALL, 100.0)
    assert ex_tall.sector_ranges_m[0] < 30.0 and ex_tall.free_share() < ex.free_share()


def test_bad_images_and_poses_are_named():
    world = World((Building(Rectangle((40.0, 0.0), 20.0, 20.0), 30.0),))
    photos = capture(world, (0.0, 0.0), 15.0, SMALL, 4, seed=1)
    blank = type(photos[0])(np.zeros_like(photos[0].rgb), photos[0].position, photos[0].yaw)
    with pytest.raises(InputError, match=r"photos\[0\]: blank image"):
        extract([blank, *photos[1:]], SMALL, 100.0)
    wrong = type(photos[0])(photos[0].rgb[:100], photos[0].position, photos[0].yaw)
    with pytest.raises(InputError, match=r"photos\[0\]: expected 240 x 320 pixels"):
        extract([wrong], SMALL, 100.0)
    empty = type(photos[0])(np.zeros((0, 0, 3), np.uint8), photos[0].position, photos[0].yaw)
    with pytest.raises(InputError, match="expected an \\(H, W, 3\\) RGB image"):
        extract([empty], SMALL, 100.0)
    nan_pose = type(photos[0])(photos[0].rgb, (math.nan, 0.0, 15.0), 0.0)
    with pytest.raises(InputError, match="pose must be finite"):
        extract([nan_pose], SMALL, 100.0)
    grounded = type(photos[0])(photos[0].rgb, (0.0, 0.0, 0.0), 0.0)  # a camera on the ground sees no spoke
    with pytest.raises(InputError, match=r"photos\[0\]: pose must be finite and above the ground"):
        extract([grounded], SMALL, 100.0)
    with pytest.raises(InputError, match=r"inside buildings\[0\] \(30 m tall\)"):
        capture(world, (40.0, 0.0), 15.0, SMALL, 4)
    with pytest.raises(InputError, match="no photos"):
        extract([], SMALL, 100.0)
    # over a building lower than the altitude is fine
    capture(World((Building(Rectangle((40.0, 0.0), 20.0, 20.0), 8.0),)), (40.0, 0.0), 15.0, SMALL, 3)


def test_settings_widen_for_pose_uncertainty():
    world = World((Building(Rectangle((40.0, 0.0), 20.0, 20.0), 30.0),))
    photos = capture(world, (0.0, 0.0), 15.0, SMALL, 8, seed=1)
    sure = extract(photos, SMALL, 100.0, ExtractionSettings(gnss_sigma_m=0.0, heading_sigma_deg=0.0))
    unsure = extract(photos, SMALL, 100.0, ExtractionSettings(gnss_sigma_m=2.0, heading_sigma_deg=3.0))
    assert unsure.free_share() < sure.free_share()


def test_world_exports_a_glb():
    import trimesh

    world = World(
        (Building(Rectangle((0.0, 0.0), 10.0, 20.0, 0.3), 25.0), Building(Rectangle((40.0, 0.0), 8.0, 8.0), 9.0))
    )
    data = world.to_trimesh().export(file_type="glb")
    back = trimesh.load(trimesh.util.wrap_as_stream(data), file_type="glb")
    assert len(back.geometry) == 3 and back.bounds[1][2] == pytest.approx(25.0)


def test_prism_of_a_concave_footprint_is_closed_with_the_right_volume():
    from uavplan.mapping.world import prism_mesh

    l_shape = shapely.Polygon([(0, 0), (10, 0), (10, 10), (5, 4), (0, 10)])
    mesh = prism_mesh(l_shape, 7.0)
    assert mesh.is_watertight and mesh.volume == pytest.approx(l_shape.area * 7.0)


@pytest.mark.parametrize("seed, density", [(41, "sparse"), (42, "medium"), (43, "dense")])
def test_evidence_of_walls_lies_within_its_uncertainty_of_a_tall_building(seed, density):
    """Every evidence point (x, y, u) has a true building at least as tall as the flight
    altitude within u of it (GEOS on the ground truth), at random poses of unseen towns."""
    import numpy as np
    import shapely

    from uavplan.mapping.scenario import parse_scenario
    from uavplan.mapping.scenes.trap_scenarios import random_town
    from uavplan.perception.camera import Camera
    from uavplan.perception.extract import ExtractionSettings, extract
    from uavplan.perception.synthetic import capture

    scenario = parse_scenario(random_town(seed, density))
    camera, settings = Camera.of_settings(scenario.camera), ExtractionSettings.for_noise(scenario.noise)
    tall = shapely.union_all([b.to_shapely() for b in scenario.world.buildings if b.height >= scenario.altitude])
    every = shapely.union_all([b.to_shapely() for b in scenario.world.buildings])
    rng = np.random.default_rng(seed)
    seen = 0
    for k in range(2):
        while True:
            pose = rng.uniform([-50, -150], [650, 150])
            if every.distance(shapely.Point(pose)) > 12:
                break
        photos = capture(scenario.world, tuple(pose), scenario.altitude, camera, 8, seed=k, max_range=200)
        ev = extract(photos, camera, scenario.horizon, settings).evidence
        seen += len(ev)
        if len(ev):
            off = shapely.distance(tall, shapely.points(ev[:, :2])) - ev[:, 2]
            assert off.max() <= 1e-9, ev[int(np.argmax(off))]
    assert seen > 50  # the check had something to check


@settings(max_examples=40, deadline=None)
@given(worlds_and_poses(), st.sampled_from([0.0, 4.0]), st.sampled_from([1, 0]))
def test_evidence_lies_within_its_own_error_of_a_tall_wall_with_the_pose_exact(case, pixel_sigma, erode_px):
    """With the pose exact, each evidence point's radius less the pose's share (the range and the
    pixel alone: ``own_error_m``) still reaches a face of a building at least as tall as the
    flight altitude (GEOS on the ground truth): no margin for the pose hides a range drawn too
    tight. A face, not the building: registration matches points to walls, and a point drawn
    too deep into a building is as wrong for it as one drawn short. Every building is made tall
    here: a low one of a tall one's colour, seen at its corner in front of it, passes for the
    tall one (``perception.evidence``'s stated assumption). With low ones drawn too, the random
    profile found such a point 0.18 m beyond its own error. Without the sideways erosion
    (``erode_px`` 0) a column is kept only where its neighbours' spokes are ground too."""
    from uavplan.perception.evidence import own_error_m

    world, pose, seed = case
    world = World(tuple(Building(b.footprint, max(b.height, 16.0)) for b in world.buildings))
    assume(all(b.to_shapely().distance(shapely.Point(pose)) > 2.0 for b in world.buildings))
    photos = capture(world, pose, 15.0, SMALL, 8, pixel_sigma=pixel_sigma, seed=seed)
    exact = ExtractionSettings(gnss_sigma_m=0.0, heading_sigma_deg=0.0, pixel_sigma=pixel_sigma, erode_px=erode_px)
    ev = extract(photos, SMALL, 100.0, exact).evidence
    if len(ev) == 0:
        return
    faces = shapely.union_all([b.to_shapely() for b in world.buildings if b.height >= 15.0]).boundary
    off = shapely.distance(faces, shapely.points(ev[:, :2])) - own_error_m(ev, pose, exact)
    assert off.max() <= 1e-9, ev[int(np.argmax(off))]


@settings(max_examples=12, deadline=None)
@given(worlds_and_poses(), st.floats(0.0, 2 * math.pi), st.sampled_from([8.0, 15.0, 30.0]))
def test_fast_renderer_sees_what_the_reference_ray_caster_sees(case, yaw, altitude):
    world, pose, seed = case
    assume(world.building_at(pose) is None)
    fast = render(world, (*pose, altitude), yaw, SMALL, pixel_sigma=0.0)
    ref = ray_cast(world, (*pose, altitude), yaw, SMALL)
    same = fast.label == ref.label
    assert same.mean() >= 0.999, same.mean()  # a pixel may flip only where two faces meet exactly
    hit = same & np.isfinite(ref.depth)
    assert np.allclose(fast.depth[hit], ref.depth[hit], rtol=1e-9, atol=0.0)
    assert np.array_equal(fast.rgb[same], ref.rgb[same])


def test_sensor_noise_is_seeded_and_unit_scaled():
    world = World((Building(Rectangle((40.0, 0.0), 20.0, 20.0), 30.0),))
    clean = render(world, (0.0, 0.0, 15.0), 0.0, SMALL, pixel_sigma=0.0)
    a = render(world, (0.0, 0.0, 15.0), 0.0, SMALL, pixel_sigma=4.0, seed=7)
    b = render(world, (0.0, 0.0, 15.0), 0.0, SMALL, pixel_sigma=4.0, seed=7)
    c = render(world, (0.0, 0.0, 15.0), 0.0, SMALL, pixel_sigma=4.0, seed=8)
    assert np.array_equal(a.rgb, b.rgb) and not np.array_equal(a.rgb, c.rgb)
    inner = (clean.rgb > 20) & (clean.rgb < 235)  # away from the clipping at 0 and 255
    noise = a.rgb.astype(float)[inner] - clean.rgb.astype(float)[inner]
    assert abs(noise.mean()) < 0.05 and 3.8 < noise.std() < 4.2  # rounding adds 1/12 of a level
    assert np.abs(noise).max() <= 4.0 * 3.47 + 1  # Irwin-Hall of four: tails stop at 3.46 sigma


@st.composite
def polygon_towns_and_pose_errors(draw):
    """Regular polygons of 3 to 8 sides (corners of 60 degrees and wider, the extractor's
    assumption) and rectangles, tall and low, a pose clear of them, and an estimated pose off
    by up to 3 sigma of GNSS (1.5 m) and heading (3 degrees) of the default noise."""
    parts = []
    for _ in range(draw(st.integers(2, 8))):
        cx, cy = draw(st.floats(-110.0, 110.0)), draw(st.floats(-110.0, 110.0))
        height = draw(st.sampled_from([8.0, 20.0, 40.0]))
        if draw(st.booleans()):
            k, radius, turn = draw(st.integers(3, 8)), draw(st.floats(4.0, 30.0)), draw(st.floats(0.0, math.pi))
            ring = [
                (cx + radius * math.cos(turn + 2 * math.pi * i / k), cy + radius * math.sin(turn + 2 * math.pi * i / k))
                for i in range(k)
            ]
            parts.append(Building(PolygonObstacle(tuple(ring)), height))
        else:
            parts.append(
                Building(
                    Rectangle(
                        (cx, cy), draw(st.floats(4.0, 40.0)), draw(st.floats(4.0, 40.0)), draw(st.floats(0.0, math.pi))
                    ),
                    height,
                )
            )
    world = World(tuple(parts))
    pose = (draw(st.floats(-30.0, 30.0)), draw(st.floats(-30.0, 30.0)))
    tall = [b.to_shapely() for b in parts if b.height >= 15.0]
    assume(all(g.distance(shapely.Point(pose)) > 3.0 for g in tall))
    shift, towards = draw(st.floats(0.0, 1.5)), draw(st.floats(0.0, 2 * math.pi))
    error = (shift * math.cos(towards), shift * math.sin(towards), math.radians(draw(st.floats(-3.0, 3.0))))
    return world, pose, error, draw(st.integers(0, 1000))


@settings(max_examples=40, deadline=None)
@given(polygon_towns_and_pose_errors())
def test_free_space_is_free_for_certain_from_an_estimated_pose(case):
    from dataclasses import replace

    world, pose, (dx, dy, dyaw), seed = case
    camera = Camera()
    taken = capture(world, pose, 15.0, camera, 8, pixel_sigma=4.0, seed=seed)
    believed = (pose[0] + dx, pose[1] + dy, 15.0)  # what the UAV thinks: the margins must cover the rest
    photos = [replace(p, position=believed, yaw=p.yaw + dyaw) for p in taken]
    ex = extract(photos, camera, 150.0, ExtractionSettings())
    truth = shapely.union_all([b.to_shapely() for b in world.buildings if b.height >= 15.0])
    assert truth.intersection(ex.free).area <= 1e-6
    disk = shapely.Point(believed[:2]).buffer(150.0 - 2.0, quad_segs=64)  # within the horizon, less the shift
    cover = shapely.union_all([shapely.Polygon(r.corners()) for r in ex.rectangles])
    assert truth.intersection(disk).difference(cover).area <= 1e-6


@pytest.mark.parametrize("turn_deg", [0.0, 25.0, 50.0, 75.0, 100.0, 125.0, 150.0])
def test_a_wall_of_every_facade_colour_gives_evidence_at_every_shade(turn_deg):
    """One straight wall of six touching buildings, one of each facade colour (colours go by
    index), turned so that the sun lights it at another shade: every piece in good view gives
    evidence of itself (a dark grey or orange facade in the shade was taken for a roof once,
    and a wall of it gave none)."""
    from uavplan.mapping.world import Building
    from uavplan.perception.camera import Camera
    from uavplan.perception.extract import ExtractionSettings, extract
    from uavplan.perception.synthetic import capture

    a = math.radians(turn_deg)
    u, n = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
    pieces = [Rectangle(tuple(u * (k - 2.5) * 12.0 + n * 25.0), 12.0, 8.0, a) for k in range(len(FACADES))]
    world = World(tuple(Building(r, 30.0) for r in pieces))
    camera, settings = Camera(width=320, height=240), ExtractionSettings()
    ev = extract(capture(world, (0.0, 0.0), 15.0, camera, 8, seed=3), camera, 150.0, settings).evidence
    for k, r in enumerate(pieces):
        d = shapely.distance(shapely.Polygon(r.corners()), shapely.points(ev[:, :2]))
        assert np.sum(d <= ev[:, 2]) >= 10, f"no evidence of facade colour {k} ({FACADES[k]}) turned {turn_deg}"


COURTYARD = Building(
    PolygonObstacle(
        ((0.0, 0.0), (90.0, 0.0), (90.0, 70.0), (0.0, 70.0)),
        (((20.0, 15.0), (70.0, 15.0), (70.0, 55.0), (20.0, 55.0)),),
    ),
    12.0,
)


@pytest.mark.parametrize("pose", [(-30.0, 35.0, 30.0), (45.0, 35.0, 30.0), (45.0, 35.0, 8.0), (120.0, 90.0, 40.0)])
def test_a_courtyard_is_open_ground_walled_in(pose):
    """Every pixel's first hit, checked with GEOS on the footprint with its hole: a roof pixel
    lies on the roof (not over the courtyard), a ground pixel off the building, a wall pixel
    on a wall; and from above or inside, the courtyard's ground is seen."""
    world = World((COURTYARD, Building(Rectangle((150.0, 35.0), 20.0, 20.0), 30.0)))
    footprint = COURTYARD.to_shapely()
    walls = footprint.boundary
    camera = Camera(160, 120, math.radians(90), math.radians(60))
    seen_in_courtyard = 0
    for yaw in np.linspace(0, 2 * math.pi, 6, endpoint=False):
        for photo in (render(world, pose, yaw, camera, pixel_sigma=0.0), ray_cast(world, pose, yaw, camera)):
            rays = camera.rays(yaw)
            hit = np.asarray(pose) + photo.depth[..., None] * rays
            ok = np.isfinite(photo.depth)
            on_it = photo.label == 0
            pts = shapely.points(hit[..., 0], hit[..., 1])
            roof = on_it & ok & np.isclose(hit[..., 2], COURTYARD.height, atol=1e-6)
            wall = on_it & ok & ~roof
            ground = (photo.label == GROUND_LABEL) & ok
            assert np.all(shapely.covers(footprint, pts[roof]))  # no roof over the courtyard
            assert np.all(shapely.distance(walls, pts[wall]) < 1e-6) and np.all(hit[..., 2][wall] <= 12.0 + 1e-6)
            assert not np.any(shapely.intersects(footprint.buffer(-1e-6), pts[ground]))
            seen_in_courtyard += int(np.sum(shapely.contains(shapely.Polygon(footprint.interiors[0]), pts[ground])))
    if pose[2] > COURTYARD.height and math.dist(pose[:2], (45.0, 35.0)) < 1 or pose[2] < COURTYARD.height:
        assert seen_in_courtyard > 100


def test_a_uav_may_stand_in_a_courtyard_but_not_in_the_building():
    world = World((COURTYARD,))
    capture(world, (45.0, 35.0), 8.0, SMALL, 3)  # in the courtyard, under the roofs: allowed
    with pytest.raises(InputError, match=r"buildings\[0\]"):
        capture(world, (10.0, 35.0), 8.0, SMALL, 3)


@pytest.mark.parametrize("dist", [7.5, 7.75, 8.0, 8.5])
def test_a_sharp_corner_poking_between_two_pixel_centres_is_never_certified_free(dist):
    """The sharpest corner the extractor assumes (60 degrees, README / perception docs) pointing
    at the camera along a photo's centre column, close in (7.5-8.5 m, where a row's step in range
    is smaller than a pixel's step sideways), with no noise at all: the rays through the pixel
    centres either side of its tip reach the ground just before its sides, so only the corner
    allowance keeps the tip out of the certified wedges. Judged by GEOS: no area of the building
    inside the free region."""
    from uavplan.mapping.scenario import CameraSettings

    camera = Camera.of_settings(CameraSettings())
    half, side = math.radians(30.0), 12.0
    tip = (dist, 0.0)
    ring = (
        tip,
        (dist + side * math.cos(half), -side * math.sin(half)),
        (dist + side * math.cos(half), side * math.sin(half)),
    )
    building = Building(PolygonObstacle(ring), 40.0)
    photos = capture(World((building,)), (0.0, 0.0), 15.0, camera, 8, pixel_sigma=0.0, seed=0)
    free = extract(photos, camera, 150.0, ExtractionSettings(gnss_sigma_m=0.0, heading_sigma_deg=0.0)).free
    assert free.intersection(building.to_shapely()).area <= 1e-9
    assert free.distance(shapely.Point(tip)) < 1.0  # and the ground round the tip is certified: not vacuous
