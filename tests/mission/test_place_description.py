"""What an ``unresolved`` place says it would need (``free_space.describe_place``): the walls
seen this far apart, given how far short of them the camera's certified ground stops there."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.mission.strategies.free_space import Section, UncertainPlace, describe_place

RHO = 10.0
KEEP = 1.005 * RHO  # what a way keeps from what is not certified free (targets.MARGIN)


def gate(angle: float, width: float, short_a: float, short_b: float, hole: tuple[float, float] | None = None):
    """Two walls seen across a gate ``width`` wide (evidence every 0.5 m along each jamb, away
    from the gate), turned by ``angle`` round the origin, and certified ground across the gate
    from ``short_a`` past one wall point to ``short_b`` short of the other (a strip 40 m deep),
    less ``hole`` (from, to: an uncertified stretch along the section)."""
    along = np.array([math.cos(angle), math.sin(angle)])
    normal = np.array([-along[1], along[0]])
    a, b = -width / 2 * along, width / 2 * along
    s = np.arange(0.0, 30.0, 0.5)
    wall_a = a - np.outer(s, along)
    wall_b = b + np.outer(s, along)
    ev = np.column_stack([np.vstack([wall_a, wall_b]), np.full(2 * len(s), 2.5)])

    def strip(t0: float, t1: float) -> shapely.Polygon:  # from t0 to t1 m past a, 40 m deep
        p, q = a + t0 * along, a + t1 * along
        return shapely.Polygon([p - 20 * normal, q - 20 * normal, q + 20 * normal, p + 20 * normal])

    free = strip(short_a, width - short_b)
    if hole is not None:
        free = free.difference(strip(*hole))
    return ev, free, Section((0.0, 0.0), width, (float(a[0]), float(a[1])), (float(b[0]), float(b[1])), 5.0)


@settings(max_examples=60, deadline=None)
@given(
    angle=st.floats(0.0, 2 * math.pi),
    width=st.floats(20.5, 40.0),
    short_a=st.floats(0.0, 3.0),
    short_b=st.floats(0.0, 3.0),
)
def test_a_gate_needs_its_walls_seen_two_keeps_apart_plus_what_the_camera_left_uncertified(
    angle, width, short_a, short_b
):
    ev, free, section = gate(angle, width, short_a, short_b)
    place = describe_place(ev, free, section.middle, RHO, 30.0, section)
    # the oracle, by construction: the certified stretch across is width - short_a - short_b; a
    # way through keeps KEEP from each end of it, so the walls seen must be 2 KEEP + both shorts apart
    assert place.width_m == pytest.approx(width)
    assert place.width_max_m == pytest.approx(width + 5.0)  # each wall point's u is 2.5 m
    assert place.certified_m == pytest.approx(width - short_a - short_b, abs=1e-6)
    assert place.needed_m == pytest.approx(2 * KEEP + short_a + short_b, abs=1e-6)
    certifiable = width - short_a - short_b >= 2 * KEEP
    assert place.why.startswith("certified wide enough") == certifiable
    assert "needs them" in place.describe() and f"{place.needed_m:.1f} m apart" in place.describe()


def test_an_uncertified_stretch_across_counts_as_lost():
    """A hole in the certified ground across the gate: only the longest certified stretch can
    hold a way, so the walls seen would need to be that much farther apart."""
    ev, free, section = gate(0.3, 30.0, 1.0, 1.0, hole=(12.0, 14.0))  # stretches 1-12 and 14-29
    place = describe_place(ev, free, section.middle, RHO, 30.0, section)
    assert place.certified_m == pytest.approx(15.0)
    assert place.needed_m == pytest.approx(30.0 - 15.0 + 2 * KEEP)
    assert "margins beside the walls" in place.why


def test_a_gate_never_certified_says_so_and_one_seen_on_one_side_needs_two_flyable_keeps():
    ev, _, section = gate(1.0, 25.0, 0.0, 0.0)
    never = describe_place(ev, shapely.Polygon(), section.middle, RHO, 17.0, section)
    assert never.certified_m == 0.0 and never.needed_m == pytest.approx(25.0 + 2 * KEEP)
    assert "never certified" in never.why
    one_side = ev[: len(ev) // 2]  # wall a only, the centre measured from it
    place = describe_place(one_side, shapely.Polygon(), (0.0, 0.0), RHO, 17.0)
    assert place.width_m is None and place.certified_m is None and place.needed_m == 34.0
    assert "no wall was seen on one side" in place.why


def test_the_section_round_a_centre_runs_from_the_nearest_wall_to_the_nearest_across():
    """Without a section measured along the way, the place's own nearest wall point and the
    nearest one on the far side of the centre bound it."""
    ev, free, section = gate(2.0, 24.0, 2.0, 2.0)
    place = describe_place(ev, free, section.middle, RHO, 30.0)
    assert place.width_m == pytest.approx(24.0) and place.width_max_m == pytest.approx(29.0)
    assert place.certified_m == pytest.approx(20.0, abs=1e-6)
    assert place.needed_m == pytest.approx(4.0 + 2 * KEEP, abs=1e-6)


def test_old_logs_without_the_certified_stretch_still_read():
    old = {"centre": [1.0, 2.0], "width_m": 21.0, "needed_m": 34.6, "why": "w"}
    place = UncertainPlace.from_dict(old)
    assert place.certified_m is None and "certified free" not in place.describe()
    assert "certified_m" not in place.to_dict()
