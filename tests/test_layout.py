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
SHARED_LEAVES = {  # modules at a package's top that its rooms may use (docs/ARCHITECTURE.md)
    "planning": {"errors", "result", "tolerance", "compiled", "methods"},
    "pipeline": {"files", "progress", "parallel", "cli", "mission_run", "perceive", "bundled_worlds", "town_scenario"},
    "mission": {"stages", "navigation", "targets", "no_path", "pose", "energy", "tour"},
    "mapping": {
        "codec",
        "errors",
        "rectangle",
        "obstacle_map",
        "world",
        "world_file",
        "scenario",
        "validate",
        "geodesy",
        "known_map",
        "jit_cache",
        "jit",
        "geojson",
        "points",
    },
}
DOCS = ("README.md", *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs").glob("*.md")))


def _part(module: str) -> str | None:
    """The package of ``uavplan.<package>.…`` (None for anything else)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "uavplan" else None


def _imported_modules(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            assert node.level == 0, f"{path}: a relative import (the house writes uavplan.… in full)"
            names.add(node.module)
    return names


def _imported_packages(path: Path) -> set[str]:
    return {_part(m) for m in _imported_modules(path)} & set(MAY_IMPORT)


def test_no_generic_top_level_import_name():
    """Every import of the project's code goes through ``uavplan.`` (an installed wheel has no
    top-level ``planning`` or ``mapping``: an import without the prefix would only work in the
    work tree)."""
    bare = {
        str(p.relative_to(ROOT)): sorted(m for m in _imported_modules(p) if m.split(".")[0] in MAY_IMPORT)
        for top in (*MAY_IMPORT, "tests", "uavplan")
        for p in sorted((ROOT / top).rglob("*.py"))
    }
    assert not {k: v for k, v in bare.items() if v}


def _sub_package(path: Path) -> str:
    """``planning/exact/method.py`` -> ``exact``; a module at a package's top -> ``""``."""
    rel = path.relative_to(ROOT).parts
    return rel[1] if len(rel) > 2 else ""


@pytest.mark.parametrize("package", sorted(MAY_IMPORT))
def test_no_sub_package_imports_its_own_package_top(package):
    """A room never imports upward: a module in ``planning/exact/`` imports no module that sits
    at ``planning/``'s top, except the shared leaves the table in docs/ARCHITECTURE.md names
    (errors, results, tolerance, compiled helpers, codecs)."""
    leaves = SHARED_LEAVES.get(package, set())
    wrong = []
    for p in sorted((ROOT / package).rglob("*.py")):
        if not _sub_package(p):
            continue
        for m in _imported_modules(p):
            parts = m.split(".")
            if (
                parts[:2] == ["uavplan", package]
                and len(parts) == 3
                and parts[2] not in leaves
                and not (ROOT / package / parts[2]).is_dir()
            ):
                wrong.append(f"{p.relative_to(ROOT)} imports {m}")
    assert not wrong


@pytest.mark.parametrize("package", sorted(MAY_IMPORT))
def test_no_import_points_up_the_table(package):
    wrong = {
        str(p.relative_to(ROOT)): sorted(_imported_packages(p) - MAY_IMPORT[package] - {package})
        for p in sorted((ROOT / package).rglob("*.py"))
    }
    assert not {k: v for k, v in wrong.items() if v}


def _paths(text: str) -> set[str]:
    return set(re.findall(r"`((?:\.ci|data|docs|tests|pipeline|perception|mapping|planning|mission)/[\w./-]*)`", text))


def _refs(text: str) -> set[str]:
    return {
        r
        for r in re.findall(r"`((?:pipeline|perception|mapping|planning|mission)(?:\.\w+)+)", text)
        if not r.endswith((".mcap", ".json", ".png", ".py", ".md"))
    }  # file names, not modules


def test_the_docs_name_code_at_all():
    """The two checks below had something to check (the patterns still match the docs' style)."""
    texts = [(ROOT / d).read_text() for d in DOCS]
    assert sum(len(_paths(t)) for t in texts) >= 40 and sum(len(_refs(t)) for t in texts) >= 20


@pytest.mark.parametrize("doc", DOCS)
def test_every_path_the_docs_name_exists(doc):
    text = (ROOT / doc).read_text()
    paths = _paths(text)
    missing = [p for p in sorted(paths) if "<" not in p and "*" not in p and not (ROOT / p).exists()]
    assert not missing


@pytest.mark.parametrize("doc", DOCS)
def test_every_module_the_docs_name_exists(doc):
    """``package.module`` and ``package.module.name`` references resolve (a renamed module or
    function leaves no stale pointer in the docs)."""
    text = (ROOT / doc).read_text()
    refs = _refs(text)
    unresolved = []
    for ref in sorted(refs):
        parts = ref.split(".")
        for k in range(len(parts), 0, -1):  # the longest importable prefix, then attributes
            try:
                obj = importlib.import_module("uavplan." + ".".join(parts[:k]))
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
    on_disk = {p.name for p in ROOT.iterdir() if (p / "__init__.py").exists()}
    assert on_disk == set(MAY_IMPORT) | {"tests", "uavplan", "data"}


def test_every_kernel_takes_njit_from_the_configured_shim():
    """numba picks a kernel's cache folder when it is decorated: every module that compiles takes
    ``njit`` from ``uavplan.mapping.jit`` (the cache keyed by the sources configured first), never
    from numba itself; and the packages' ``__init__`` import no numba (the command line starts
    without it)."""
    direct = []
    for f in sorted(ROOT.glob("*/**/*.py")):
        rel = f.relative_to(ROOT)
        if rel.parts[0] in ("tests", "build", ".git") or rel in (Path("mapping/jit.py"), Path("mapping/jit_cache.py")):
            continue
        text = f.read_text(encoding="utf-8")
        if re.search(r"^\s*(from numba import .*\bnjit\b|import numba\b)", text, re.M) or "numba.njit" in text:
            direct.append(str(rel))
    assert not direct, direct
    import subprocess
    import sys

    code = "import sys, uavplan.pipeline.cli, uavplan.planning.errors; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False", out.stdout


CITATION = re.compile(r'(docs/[A-Za-z_]+\.md)(?:,\s*|\s*\()"([^"]+)"')  # docs/X.md, "Section" or docs/X.md ("Section"


def _citations():
    for f in sorted(ROOT.glob("*/**/*.py")):
        rel = f.relative_to(ROOT)
        if rel.parts[0] in ("build", ".git") or rel == Path("tests/test_layout.py"):
            continue
        for doc, section in CITATION.findall(f.read_text(encoding="utf-8")):
            yield str(rel), doc, " ".join(section.split())


def test_every_section_the_code_cites_is_a_heading_of_that_doc():
    """A comment or docstring that sends the reader to ``docs/X.md, "Section"`` names a heading
    that exists there (the start of it), so a renamed section leaves no stale pointer."""
    cited = list(_citations())
    assert len(cited) >= 5  # the pattern still matches the code's style
    wrong = []
    for where, doc, section in cited:
        text = (ROOT / doc).read_text(encoding="utf-8") if (ROOT / doc).exists() else ""
        headings = re.findall(r"^#+ (.+)$", text, re.M)
        if not any(h.strip().lower().startswith(section.lower()) for h in headings):
            wrong.append(f'{where}: {doc}, "{section}"')
    assert not wrong


def test_no_module_imports_itself_back_through_others():
    """No import circle between modules, counting the imports made inside functions (a lazy
    import that closes a circle only hides it: ``mapping.world`` and ``mapping.scenario`` had one)."""
    modules = {}
    for f in sorted(ROOT.glob("*/**/*.py")):
        rel = f.relative_to(ROOT)
        if rel.parts[0] in MAY_IMPORT:
            parts = list(rel.with_suffix("").parts)
            modules[".".join(["uavplan", *(parts[:-1] if parts[-1] == "__init__" else parts)])] = f
    edges: dict[str, set[str]] = {m: set() for m in modules}
    for m, f in modules.items():
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module in modules:
                subs = {f"{node.module}.{a.name}" for a in node.names} & set(modules)
                edges[m] |= subs or {node.module}
            elif isinstance(node, ast.Import):
                edges[m] |= {a.name for a in node.names} & set(modules)
    circles = []
    state: dict[str, int] = {}  # 1: on the current path, 2: done

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for n in sorted(edges[m] - {m}):
            if state.get(n) == 1:
                circles.append(path[path.index(n) :] + [n])
            elif n not in state:
                visit(n, [*path, n])
        state[m] = 2

    for m in sorted(modules):
        if m not in state:
            visit(m, [m])
    assert not circles


def test_no_compiled_function_takes_more_than_twelve_parameters():
    """Kernels take their data as bundles (named tuples: the grid and its lists, the swept sides,
    the scratch, the settings), not as long runs of arrays unpacked by position."""
    long = []
    for f in sorted(ROOT.glob("*/**/*.py")):
        rel = f.relative_to(ROOT)
        if rel.parts[0] not in MAY_IMPORT:
            continue
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef) and any("njit" in ast.unparse(d) for d in node.decorator_list):
                n = len(node.args.posonlyargs) + len(node.args.args) + len(node.args.kwonlyargs)
                if n > 12:
                    long.append(f"{rel}:{node.lineno} {node.name} ({n})")
    assert not long


def test_every_planted_bug_still_applies_to_the_code():
    """Each mutant of ``tests/mutants.py`` names text that occurs exactly once in its file: a
    mutant whose code moved on would be reported as not applying only when someone runs it."""
    from tests.mutants import MUTANTS

    stale = [(m.name, m.path) for m in MUTANTS if (ROOT / m.path).read_text().count(m.old) != 1]
    assert not stale, stale
