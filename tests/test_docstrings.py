"""Every public function and method of the packages has a numpydoc docstring that documents
each parameter and what it returns (numpydoc's own validator), and every example in a
docstring runs and prints what it says."""

import ast
import doctest
import importlib
from pathlib import Path

import pytest
from numpydoc.validate import validate

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("pipeline", "perception", "mapping", "planning", "mission", "uavplan")
# GL08 no docstring, PR01 a parameter not documented, PR02 one documented that does not exist,
# PR10 a parameter's colon not spaced, RT01 no Returns for a function that returns, RT02 a
# single return value named, GL07 sections out of numpydoc's order
CHECKS = {"GL08", "PR01", "PR02", "PR10", "RT01", "RT02", "GL07"}


def _modules():
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            yield (name if package == "uavplan" else f"uavplan.{name}"), path


def _public_functions():
    """(module, qualified name) of every public function and method, properties aside."""
    for module, path in _modules():
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.FunctionDef) and not node.name.startswith("_"):
                yield module, node.name
            elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
                for item in node.body:
                    if not isinstance(item, ast.FunctionDef) or item.name.startswith("_"):
                        continue
                    if any(
                        isinstance(d, ast.Name) and d.id in ("property", "cached_property") for d in item.decorator_list
                    ):
                        continue
                    yield module, f"{node.name}.{item.name}"


def test_every_public_function_has_a_numpydoc_docstring():
    found, failures = 0, []
    for module, name in _public_functions():
        importlib.import_module(module)
        found += 1
        errors = [f"{code} {text}" for code, text in validate(f"{module}.{name}")["errors"] if code in CHECKS]
        if errors:
            failures.append(f"{module}.{name}: {'; '.join(errors)}")
    assert found > 300  # the walk found the code (385 public defs when this was written)
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize("module", sorted({m for m, p in _modules() if ">>>" in p.read_text()}))
def test_docstring_examples(module):
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
