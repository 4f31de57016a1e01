"""linkopt imports only what pyproject.toml declares (or the standard library): a plain `pip install .`
brings exactly those, and the dev extras must not hide a missing one (typer 0.29 no longer depends on
click, which the dev extras bring through Dask: `import click` ran in the tests and failed on a fresh
install). Optional extras (MuJoCo, Dask) are imported only inside functions."""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "linkopt"

#: import name → the distribution that provides it, where they differ
PROVIDED_BY = {"yaml": "pyyaml", "llvmlite": "numba", "mpl_toolkits": "matplotlib"}  # shipped inside them


def _declared() -> set[str]:
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    return {re.match(r"[A-Za-z0-9_.-]+", d).group(0).lower() for d in deps}


def _top_level_imports(path: Path):
    """(module, line) of each import at the module's top level (not inside a function)."""
    tree = ast.parse(path.read_text())
    for node in tree.body:
        for n in ast.walk(node) if isinstance(node, (ast.If, ast.Try)) else [node]:
            if isinstance(n, ast.Import):
                yield from ((a.name, n.lineno) for a in n.names)
            elif isinstance(n, ast.ImportFrom) and not n.level and n.module:
                yield n.module, n.lineno


def test_every_module_top_import_is_declared_or_standard():
    declared = _declared()
    bad = []
    for path in sorted(PKG.rglob("*.py")):
        for module, line in _top_level_imports(path):
            top = module.split(".")[0]
            if top in sys.stdlib_module_names or top == "linkopt" or top == "__future__":
                continue
            if PROVIDED_BY.get(top, top).lower() not in declared:
                bad.append(f"{path.relative_to(ROOT)}:{line} imports {module}")
    assert not bad, "not in pyproject.toml's dependencies: " + "; ".join(bad)
