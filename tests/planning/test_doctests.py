"""The examples in the public docstrings run and say what they print."""

import doctest

import pytest

import planning.exact
import planning.planner
import planning.tour_order


@pytest.mark.parametrize("module", [planning.planner, planning.exact, planning.tour_order], ids=lambda m: m.__name__)
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
