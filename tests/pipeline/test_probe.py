"""The fast cases of the hostile user's probe (``tests/probe_faults.py``), each a separate
process judged from outside: no traceback, no hang, nothing protected changed, the exit code
and words a user should see."""

import pytest

from tests.probe_faults import cases, run_case

FAST = [c for c in cases() if not c.slow]


@pytest.mark.parametrize("case", FAST, ids=[c.name for c in FAST])
def test_the_probe_case_ends_well(case, tmp_path):
    verdict, detail = run_case(case, tmp_path)
    assert verdict == "ok", detail
