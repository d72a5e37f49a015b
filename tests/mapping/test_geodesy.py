"""The local frame's scale error is bounded and added to rho, so every clearance ``uavplan plan
--geojson`` reports is true in the place's UTM zone, at 0, 10, 100 and 400 km from the start.

Oracles: PROJ's own scale factors (``Proj.get_factors``), and distances measured by shapely in
the UTM zone (EPSG 326xx) of the place, projected by pyproj from the path's lon/lat: neither
touches the frame's formulas."""

import contextlib
import io
import json
import math

import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from pyproj import Proj, Transformer

from uavplan.mapping.geodesy import K_UTM_MIN, LocalFrame, scale_bound
from uavplan.pipeline.cli import main

RHO = 10.0
LAT0, LON0 = 60.0, 24.0
METRES_PER_DEG_LON = 111_320.0 * math.cos(math.radians(LAT0))  # a rough placing only


@given(lon0=st.floats(-179, 179), lat0=st.floats(-80, 80), dx=st.floats(-2.0e6, 2.0e6), dy=st.floats(-1.5e6, 1.5e6))
def test_the_scale_bound_is_above_proj_s_scale(lon0, lat0, dx, dy):
    frame = LocalFrame(lon0, lat0)
    lon, lat = frame.lonlat((dx, dy))
    if abs(lat) > 84:
        return
    x, _ = frame.xy((lon, lat))  # the point's own easting (round trip)
    proj = Proj(f"+proj=tmerc +lat_0={lat0!r} +lon_0={lon0!r} +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m")
    k = proj.get_factors(lon, lat).meridional_scale
    assert k <= scale_bound(abs(x))
    assert scale_bound(abs(x)) - k < 0.03 * (k - 1) + 2e-9  # tight: (a/b)^6 - 1 = 2 % of the excess at worst


def _wall(lon, lat, half_ns_m, half_ew_m):
    d_lon, d_lat = half_ew_m / (111_320.0 * math.cos(math.radians(lat))), half_ns_m / 110_574.0
    return [
        [lon - d_lon, lat - d_lat],
        [lon + d_lon, lat - d_lat],
        [lon + d_lon, lat + d_lat],
        [lon - d_lon, lat + d_lat],
        [lon - d_lon, lat - d_lat],
    ]


def _square(lon, lat, half_m):
    return _wall(lon, lat, half_m, half_m)


def _map(distance_km):
    """A north-south wall across the straight way, 300 m before a goal ``distance_km`` east of the
    start, and two small buildings (south-west of the start, north-east of the goal: the frame's
    grid north turns away from true north far east) that stretch the map's box over both ends."""
    goal_lon = LON0 + distance_km * 1000.0 / METRES_PER_DEG_LON
    wall_lon = goal_lon - 300.0 / METRES_PER_DEG_LON
    features = [
        {
            "type": "Feature",
            "id": "way/wall",
            "properties": {},
            "geometry": {"type": "Polygon", "coordinates": [_wall(wall_lon, LAT0, 150.0, 10.0)]},
        },
        {
            "type": "Feature",
            "id": "way/west",
            "properties": {},
            "geometry": {"type": "Polygon", "coordinates": [_square(LON0 - 0.01, LAT0 - 0.01, 10.0)]},
        },
        {
            "type": "Feature",
            "id": "way/east",
            "properties": {},
            "geometry": {"type": "Polygon", "coordinates": [_square(goal_lon + 0.01, LAT0 + 0.01, 10.0)]},
        },
    ]
    return {"type": "FeatureCollection", "features": features}, (goal_lon, LAT0)


def _utm(lon, lat):
    zone = int((lon + 180) // 6) + 1
    return Transformer.from_crs("EPSG:4326", f"EPSG:{32600 + zone if lat >= 0 else 32700 + zone}", always_xy=True)


def _plan_args(path, goal) -> list[str]:
    """``uavplan plan`` on the GeoJSON map ``path`` from the origin to ``goal`` (lon, lat)."""
    start, end = f"{LON0},{LAT0}", f"{goal[0]},{goal[1]}"
    return ["plan", "--geojson", str(path), "--start", start, "--goal", end, "--pad", "100"]


@pytest.mark.parametrize("method", ["interest-points", "exact"])
@pytest.mark.parametrize("distance_km", [0.5, 10, 100, 400])
def test_every_reported_clearance_is_true_in_utm(tmp_path, distance_km, method):
    data, goal = _map(distance_km)
    path = tmp_path / "map.geojson"
    path.write_text(json.dumps(data))
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main([*_plan_args(path, goal), "--rho", str(RHO), "--method", method, "--json"])
    assert code == 0
    result = json.loads(out.getvalue())
    assert result["rho"] == RHO
    utm = _utm(*goal)  # the zone of the wall's place
    wall = shapely.Polygon([utm.transform(*p) for p in data["features"][0]["geometry"]["coordinates"][0]])
    flown = shapely.LineString([utm.transform(*p) for p in result["path_lonlat"]])
    measured = wall.exterior.distance(flown)
    assert not wall.intersects(flown)
    assert measured >= RHO
    assert measured >= result["min_clearance_m"]
    assert result["min_clearance_m"] >= RHO * (1 - 1e-9)
    # the path hugs the wall: this is the clearance that matters, not one far from it
    assert measured < RHO * 1.01 + 1.0


def test_an_area_beyond_the_frame_s_reach_is_refused(tmp_path, capsys):
    data, goal = _map(2500)
    path = tmp_path / "map.geojson"
    path.write_text(json.dumps(data))
    assert main(["plan", "--geojson", str(path), "--start", f"{LON0},{LAT0}", "--goal", f"{goal[0]},{goal[1]}"]) == 2
    assert "beyond the 2000 km the local frame is accurate over" in capsys.readouterr().err


def test_utm_scale_is_never_below_its_central_value():
    """The constant the bound divides by: UTM's scale at a zone's central meridian (PROJ's)."""
    p = Proj("EPSG:32635")
    assert p.get_factors(27.0, 45.0).meridional_scale == pytest.approx(K_UTM_MIN, abs=1e-7)
    assert min(p.get_factors(lon, 45.0).meridional_scale for lon in (24.0, 25.5, 27.0, 28.5, 30.0)) >= K_UTM_MIN - 1e-9


def test_the_text_output_reports_the_same_ground_clearance(tmp_path):
    """Without --json the printed clearance and rho are the ground's too, 400 km east."""
    import re

    data, goal = _map(400)
    path = tmp_path / "map.geojson"
    path.write_text(json.dumps(data))
    args = _plan_args(path, goal)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main([*args, "--json"]) == 0
    result = json.loads(out.getvalue())
    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        assert main(args) == 0
    printed = re.search(r"min clearance: ([\d.]+) m \(rho = ([\d.]+) m\)", text.getvalue())
    assert printed and float(printed.group(2)) == RHO
    assert float(printed.group(1)) == pytest.approx(result["min_clearance_m"], abs=1e-6)
    utm = _utm(*goal)
    wall = shapely.Polygon([utm.transform(*p) for p in data["features"][0]["geometry"]["coordinates"][0]])
    flown = shapely.LineString([utm.transform(*p) for p in result["path_lonlat"]])
    assert RHO * (1 - 1e-9) <= float(printed.group(1)) <= wall.exterior.distance(flown) + 1e-6
