"""The layering docs/ARCHITECTURE.md states holds in the code, and the paths and modules the
README and the architecture document name exist in the tree."""

import ast
import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MAY_IMPORT = {  # docs/ARCHITECTURE.md, "Packages and who may import whom"
    "mapping": set(),
    "planning": {"mapping"},
    "perception": {"mapping"},
    "mission": {"mapping", "planning", "perception"},
    "pipeline": {"mapping", "planning", "perception", "mission"},
}
DOCS = ("README.md", "docs/ARCHITECTURE.md")


def _imported_packages(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names & set(MAY_IMPORT)


@pytest.mark.parametrize("package", sorted(MAY_IMPORT))
def test_no_import_points_up_the_table(package):
    wrong = {str(p.relative_to(ROOT)): sorted(_imported_packages(p) - MAY_IMPORT[package] - {package})
             for p in sorted((ROOT / package).rglob("*.py"))}
    assert not {k: v for k, v in wrong.items() if v}


@pytest.mark.parametrize("doc", DOCS)
def test_every_path_the_docs_name_exists(doc):
    text = (ROOT / doc).read_text()
    paths = set(re.findall(r"`((?:\.ci|data|docs|tests|pipeline|perception|mapping|planning|mission)/[\w./-]*)`", text))
    assert len(paths) >= 5
    missing = [p for p in sorted(paths) if "<" not in p and "*" not in p and not (ROOT / p).exists()]
    assert not missing


@pytest.mark.parametrize("doc", DOCS)
def test_every_module_the_docs_name_exists(doc):
    """``package.module`` and ``package.module.name`` references resolve (a renamed module or
    function leaves no stale pointer in the docs)."""
    text = (ROOT / doc).read_text()
    refs = {r for r in re.findall(r"`((?:pipeline|perception|mapping|planning|mission)(?:\.\w+)+)", text)
            if not r.endswith((".mcap", ".json", ".png", ".py", ".md"))}  # file names, not modules
    assert len(refs) >= 5
    unresolved = []
    for ref in sorted(refs):
        parts = ref.split(".")
        for k in range(len(parts), 0, -1):  # the longest importable prefix, then attributes
            try:
                obj = importlib.import_module(".".join(parts[:k]))
            except ImportError:
                continue
            try:
                for name in parts[k:]:
                    obj = getattr(obj, name)
            except AttributeError:
                unresolved.append(ref)
            break
        else:
            unresolved.append(ref)
    assert not unresolved


def test_the_architecture_table_names_every_package():
    text = (ROOT / "docs/ARCHITECTURE.md").read_text()
    assert all(f"| `{p}/` |" in text for p in MAY_IMPORT)
    on_disk = {p.name for p in ROOT.iterdir() if (p / "__init__.py").exists() and p.name != "tests"}
    assert on_disk == set(MAY_IMPORT)
