"""``uavplan bench registration`` on real captures of bundled scenarios: every alignment it
bounds leaves at most that much error (the error is measured against the evidence the capture
made at its true pose, which the bench knows), and some captures are aligned at all."""

import pytest

from uavplan.pipeline.bench.registration import registration_rows
from uavplan.pipeline.files import bundled


@pytest.mark.parametrize("seed", [1, 2])
def test_registered_captures_stay_within_their_bound(seed):
    files = [bundled("scenarios") / name for name in ("default_town.json", "random_town_16.json")]
    rows = registration_rows(files, seed)
    bounded = [r for r in rows if r["bound_m"] is not None]
    assert len(bounded) >= 2
    for r in bounded:
        assert r["error_m"] <= r["bound_m"], r
        assert r["matched"] >= 3 and r["reach_m"] > 0
