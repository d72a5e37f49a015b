"""The scenario file (README, Scenario file): one mission in a synthetic town.

``{"origin": {"lat", "lon"}, "start": [x, y], "target": {"lat", "lon"}, "rho": 10, "speed": 7,
"altitude": 15, "horizon": 150, "battery_j": 400000, "energy_per_m": 80, "buildings": [...]}``;
each building is a rectangle (``center``, ``width``, ``length``, ``angle_deg``) or a
``polygon`` ([[x, y], ...], optional ``holes``: [[[x, y], ...], ...] courtyards) with a
``height`` (m). Optional keys and their defaults:
``camera`` (``width`` 640, ``height`` 480, ``hfov_deg`` 90, ``pitch_deg`` 30, ``photos`` 8),
``noise`` (``pixel_sigma`` 4 grey levels, ``gnss_sigma_m`` 0.5, ``heading_sigma_deg`` 1,
``model`` ``independent`` or ``gauss-markov`` with ``gnss_tau_s`` 60 and ``heading_tau_s`` 60 s),
``wind`` ([wx, wy] m/s, default calm), ``seed`` (0), ``name``, ``description``.
A tour gives ``"targets": [{"lat", "lon", "name"}, ...]`` beside (or instead of) ``"target"``:
the destinations are ``target`` (named "target") and then ``targets``, in that order; a tour
comes home at the end, and so does a single target with ``"return_home": true``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from uavplan.mapping.errors import InputError
from uavplan.mapping.geodesy import LocalFrame
from uavplan.mapping.validate import Fields, check_lonlat, check_point
from uavplan.mapping.world import World, parse_building
from uavplan.mapping.world_file import (
    Destination,
    check_destinations,
    destination_name,
)

MAX_SEED = 2**63 - 1
MAX_PIXELS = 4096 * 4096  # a photo (16.8 MP: a capture of 8 is 400 MB of pixels as rendered)
MAX_PHOTOS = 64  # a capture's photos round the turn on the spot
MAX_BUILDINGS = 100_000  # a scenario's town
MAX_WIND_SHARE = 0.9
"""The strongest wind a scenario may state, as a share of the cruise speed: the flight holds
its course by crabbing into the wind, which needs airspeed to spare."""
CHOICES = {"model": ("independent", "gauss-markov")}  # settings that are words, not numbers
NOISE_LIMITS = {"pixel_sigma": 64.0, "gnss_sigma_m": 10.0, "heading_sigma_deg": 10.0}
"""The largest noise a scenario may state (grey levels, m, degrees): at 3 sigma of these a
capture's margins (30 m, 30 degrees) already certify nearly nothing; beyond, a mission only
wanders until its iteration limit."""
"""The largest seed (numpy's generators take any size, but the capture seeds derived from it are
64-bit; a seed is a whole number in 0 .. MAX_SEED)."""

SCENARIO_KEYS = {
    "origin",
    "start",
    "target",
    "targets",
    "rho",
    "speed",
    "altitude",
    "horizon",
    "battery_j",
    "energy_per_m",
    "buildings",
    "camera",
    "noise",
    "wind",
    "seed",
    "name",
    "description",
    "return_home",
}


@dataclass(frozen=True)
class CameraSettings:
    width: int = 640
    height: int = 480
    hfov_deg: float = 90.0
    pitch_deg: float = 30.0  # downward: the ground from about 6 m out is in view at 15 m altitude
    photos: int = 8


@dataclass(frozen=True)
class NoiseSettings:
    pixel_sigma: float = 4.0  # grey levels of sensor noise
    gnss_sigma_m: float = 0.5
    heading_sigma_deg: float = 1.0
    model: str = "independent"  # or "gauss-markov": the pose error wanders (mission.pose)
    # correlation times of the gauss-markov model (s): a consumer receiver's horizontal error
    # decorrelates over about a minute (D. L. Wilson, "GPS errors: correlation", autocorrelation
    # of a Garmin 12XL's error bends near 1 minute; an Ornstein-Uhlenbeck process fits L1
    # receivers better than white noise: Soundy et al., Sensors 20(21) 6050, 2020); the heading's
    # is taken equal for want of a measured one
    gnss_tau_s: float = 60.0
    heading_tau_s: float = 60.0


@dataclass(frozen=True)
class Scenario:
    """A mission: the town, where it starts, where it goes, and the UAV's budget (SI units)."""

    origin_lonlat: tuple[float, float]
    start: tuple[float, float]
    target_lonlat: tuple[float, float]
    rho: float
    speed: float
    altitude: float
    horizon: float
    battery_j: float
    energy_per_m: float
    world: World
    camera: CameraSettings = field(default_factory=CameraSettings)
    noise: NoiseSettings = field(default_factory=NoiseSettings)
    wind: tuple[float, float] = (0.0, 0.0)
    seed: int = 0
    name: str = ""
    targets: tuple[tuple[str, tuple[float, float]], ...] = ()  # (name, (lon, lat)) of every destination
    return_home: bool = False  # after the destinations, home (a tour of several always comes home)

    @property
    def frame(self) -> LocalFrame:
        return LocalFrame(*self.origin_lonlat)

    @property
    def target(self) -> tuple[float, float]:
        """The (first) target in the local frame (m)."""
        return self.frame.xy(self.target_lonlat)

    @property
    def destinations(self) -> tuple[Destination, ...]:
        """Every destination in the local frame (m): the one target, or the tour's targets."""
        if not self.targets:
            return (Destination("target", self.target),)
        return tuple(Destination(name, self.frame.xy(lonlat)) for name, lonlat in self.targets)


def _lonlat(f: Fields, key: str | int, names: bool = False) -> tuple[float, float]:
    if isinstance(key, str) and key not in f.data:
        raise f.fail(key, 'missing (expected {"lat": .., "lon": ..} in degrees)')
    value = f.data[key] if isinstance(key, str) else f.data["targets"][key]
    where = f.where(key) if isinstance(key, str) else f"targets[{key}]"
    sub = Fields(value, f.source, where)
    sub.reject_unknown({"lat", "lon", "name"} if names else {"lat", "lon"})
    lat, lon = sub.number("lat"), sub.number("lon")
    check_lonlat(lon, lat, f.source, where)
    return lon, lat


def _targets(f: Fields) -> tuple[tuple[str, tuple[float, float]], ...]:
    """(name, (lon, lat)) of each destination: ``target`` first (if given), then ``targets``."""
    out = [("target", _lonlat(f, "target"))] if "target" in f.data or "targets" not in f.data else []
    for i, item in enumerate(f.list("targets")):
        lonlat = _lonlat(f, i, names=True)
        out.append((destination_name(item, f"target {len(out)}", f.source, f"targets[{i}]"), lonlat))
    return tuple(out)


def _settings(cls, data, source, path, ints=()):
    if data is None:
        return cls()
    f = Fields(data, source, path)
    f.reject_unknown(set(cls.__dataclass_fields__))
    values: dict = {}
    for key in cls.__dataclass_fields__:
        if key in CHOICES and key in f.data:
            if f.data[key] not in CHOICES[key]:
                raise f.fail(key, f"expected one of {', '.join(CHOICES[key])}, got {f.data[key]!r}")
            values[key] = f.data[key]
        elif key in f.data:
            v = f.number(key, positive=key not in ("pitch_deg", "pixel_sigma", "gnss_sigma_m", "heading_sigma_deg"))
            if key in ints:
                if v != int(v):
                    raise f.fail(key, f"must be a whole number, got {v}")
                v = int(v)
            if v < 0:
                raise f.fail(key, f"must be >= 0, got {v}")
            values[key] = v
    return cls(**values)


def parse_scenario(data, source: str | None = None) -> Scenario:
    """Validate a scenario object; every error names the file and the field.

    Parameters
    ----------
    data : dict
        The decoded JSON (README, Scenario file).
    source : str, optional
        The file name, used in every error message.

    Returns
    -------
    Scenario
        The town, the start, the destinations (``target`` and/or ``targets``), rho (m), speed
        (m/s), altitude and horizon (m), the battery (J) and its cost (J/m), camera and noise.

    Raises
    ------
    InputError
        Naming the file, the field and the value: unknown keys, missing or non-finite
        numbers, a start or destination inside a building (destinations by index and name),
        repeated destinations, a horizon not beyond 2 rho.
    """
    f = Fields(data, source)
    f.reject_unknown(SCENARIO_KEYS)
    origin, targets = _lonlat(f, "origin"), _targets(f)
    if not targets:
        raise InputError('no destination: give "target" or a non-empty "targets" list', source, "targets")
    buildings = tuple(parse_building(b, source, f"buildings[{i}]") for i, b in enumerate(f.list("buildings")))
    camera = _settings(CameraSettings, data.get("camera"), source, "camera", ints=("width", "height", "photos"))
    if not (10 <= camera.hfov_deg <= 170):
        raise InputError(f"must be in [10, 170], got {camera.hfov_deg}", source, "camera.hfov_deg")
    if not (0 <= camera.pitch_deg < 80):
        raise InputError(f"must be in [0, 80), got {camera.pitch_deg}", source, "camera.pitch_deg")
    if camera.width < 16 or camera.height < 16 or camera.photos < 3:
        raise InputError("needs width and height >= 16 pixels and at least 3 photos", source, "camera")
    if camera.width * camera.height > MAX_PIXELS or camera.photos > MAX_PHOTOS:
        raise InputError(
            f"at most {MAX_PIXELS:,} pixels a photo and {MAX_PHOTOS} photos a capture (README, Limits), got "
            f"{camera.width} x {camera.height} and {camera.photos}",
            source,
            "camera",
        )
    noise = _settings(NoiseSettings, data.get("noise"), source, "noise")
    for key, most in NOISE_LIMITS.items():
        if getattr(noise, key) > most:
            raise InputError(f"at most {most:g} (README, Limits), got {getattr(noise, key):g}", source, f"noise.{key}")
    if len(buildings) > MAX_BUILDINGS:
        raise InputError(f"at most {MAX_BUILDINGS:,} (README, Limits), got {len(buildings):,}", source, "buildings")
    home = f.data.get("return_home", False)
    if not isinstance(home, bool):
        raise f.fail("return_home", f"must be true or false, got {home!r}")
    seed = f.data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        raise f.fail("seed", f"must be a whole number in 0 .. 2^63 - 1, got {seed!r}")
    scenario = Scenario(
        origin_lonlat=origin,
        start=f.point("start"),
        target_lonlat=targets[0][1],
        rho=f.number("rho", positive=True),
        speed=f.number("speed", positive=True),
        altitude=f.number("altitude", positive=True),
        horizon=f.number("horizon", positive=True),
        battery_j=f.number("battery_j", positive=True),
        energy_per_m=f.number("energy_per_m", positive=True),
        world=World(buildings),
        camera=camera,
        noise=noise,
        wind=check_point(f.data["wind"], source, "wind") if "wind" in f.data else (0.0, 0.0),
        seed=seed,
        name=str(f.data.get("name", "")),
        targets=targets if "targets" in f.data else (),
        return_home=home,
    )
    if math.hypot(*scenario.wind) >= MAX_WIND_SHARE * scenario.speed:
        raise InputError(
            f"must be under {MAX_WIND_SHARE:g} x the speed ({MAX_WIND_SHARE * scenario.speed:g} m/s): against a "
            f"stronger wind the UAV cannot hold its course, got {math.hypot(*scenario.wind):g} m/s",
            source,
            "wind",
        )
    if scenario.horizon <= 2 * scenario.rho:
        raise InputError(f"must exceed 2 rho = {2 * scenario.rho:g} m, got {scenario.horizon:g}", source, "horizon")
    field = "targets" if scenario.targets else "target"
    destinations = check_destinations(scenario.start, scenario.destinations, source, field)
    places = [("start", scenario.start)] + [
        ("target" if not scenario.targets else f"{field} (destination {i}, {d.name!r})", d.point)
        for i, d in enumerate(destinations)
    ]
    for which, point in places:
        inside = scenario.world.building_at(point)
        if inside is not None:
            x, y = point
            raise InputError(f"({x:.2f}, {y:.2f}) m lies inside buildings[{inside}]", source, which)
    return scenario
