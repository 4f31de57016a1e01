"""The package's layout rules, checked on the source (issue 10): layers import only downwards,
through each subpackage's public seam; third-party libraries stay in their layer; modules and
functions stay short enough to read."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "linkopt"

#: low to high; a module may import from its own layer and the ones before it
LAYERS = [
    {"errors", "atomic", "jit", "numerics", "solvers"},
    {"model"},
    {"kinematics"},
    {"analysis"},
    {"optimize"},
    {"io", "viz"},
    {"bench"},
    {"cli"},
]
RANK = {name: i for i, group in enumerate(LAYERS) for name in group}
#: third-party packages that only one layer may import
OWNER = {"yaml": "io", "matplotlib": "viz", "typer": "cli", "rich": "cli"}
MAX_MODULE_LINES = 420
MAX_FUNCTION_LINES = 80
MODULES = sorted(p for p in PKG.rglob("*.py"))


def _unit(path: Path) -> str:
    """The layer unit of a module: its subpackage, or its own name for a top-level module."""
    rel = path.relative_to(PKG)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def _imports(tree: ast.AST, path: Path):
    """(unit imported, names, node) for every import of linkopt code in the module."""
    pkg_parts = list(path.relative_to(PKG).parts[:-1])
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg_parts[: len(pkg_parts) - (node.level - 1)] if node.level > 1 else pkg_parts
                target = base + (node.module.split(".") if node.module else [])
            elif node.module and node.module.split(".")[0] == "linkopt":
                target = node.module.split(".")[1:]
            else:
                continue
            if target:
                yield target, [a.name for a in node.names], node
            else:  # from linkopt import x / from .. import x
                for a in node.names:
                    yield [a.name], [], node


def _rel(path: Path) -> str:
    return str(path.relative_to(PKG.parent))


#: the package's entry points (``import linkopt``, ``python -m linkopt``) sit above every layer
ENTRY_POINTS = {PKG / "__init__.py", PKG / "__main__.py"}


@pytest.mark.parametrize("path", [p for p in MODULES if p not in ENTRY_POINTS], ids=_rel)
def test_imports_go_down_the_layers_through_public_seams(path):
    tree = ast.parse(path.read_text())
    unit = _unit(path)
    for target, names, node in _imports(tree, path):
        dest = target[0]
        if dest == "__version__":
            continue
        assert dest in RANK, f"{_rel(path)}:{node.lineno} imports unknown linkopt unit {dest!r}"
        assert RANK[dest] <= RANK[unit], \
            f"{_rel(path)}:{node.lineno}: {unit} (layer {RANK[unit]}) imports {dest} (layer {RANK[dest]}), a higher layer"
        if dest != unit:
            private = [n for n in names if n.startswith("_")]
            assert not private, f"{_rel(path)}:{node.lineno} imports private {private} from another layer unit {dest}"


@pytest.mark.parametrize("path", MODULES, ids=_rel)
def test_third_party_libraries_stay_in_their_layer(path):
    tree = ast.parse(path.read_text())
    unit = _unit(path)
    for node in ast.walk(tree):
        mods = []
        if isinstance(node, ast.Import):
            mods = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            mods = [node.module]
        for m in mods:
            owner = OWNER.get(m.split(".")[0])
            assert owner is None or owner == unit, f"{_rel(path)}:{node.lineno} imports {m}, which belongs in {owner}/"


@pytest.mark.parametrize("path", MODULES, ids=_rel)
def test_modules_and_functions_are_short(path):
    text = path.read_text()
    n = text.count("\n")
    assert n <= MAX_MODULE_LINES, f"{_rel(path)} has {n} lines (at most {MAX_MODULE_LINES})"
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            length = node.end_lineno - node.lineno + 1
            assert length <= MAX_FUNCTION_LINES, \
                f"{_rel(path)}:{node.lineno} {node.name} has {length} lines (at most {MAX_FUNCTION_LINES})"


@pytest.mark.parametrize("path", MODULES, ids=_rel)
def test_all_is_declared_once(path):
    tree = ast.parse(path.read_text())
    augmented = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.AugAssign)
                 and isinstance(n.target, ast.Name) and n.target.id == "__all__"]
    assert not augmented, f"{_rel(path)}: __all__ extended at lines {augmented}; declare it once"


#: imports that may wait until a function needs them: heavy optional libraries (matplotlib, through
#: viz and bench, costs ~0.3 s of start-up; distributed is an extra; rich.progress only for a live bar)
LAZY = {"viz", "bench", "matplotlib", "distributed", "dask", "mujoco", "rich.progress", "rich.live", "rich.markdown"}


@pytest.mark.parametrize("path", MODULES, ids=_rel)
def test_imports_are_at_module_top_unless_heavy_and_optional(path):
    tree = ast.parse(path.read_text())
    for fn in ast.walk(tree):
        if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for node in ast.walk(fn):
            if isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                mods = [node.module or node.names[0].name]
            else:
                continue
            for m in mods:
                assert m in LAZY or m.split(".")[0] in LAZY, \
                    f"{_rel(path)}:{node.lineno} imports {m} inside {fn.name}; import it at the module top"
