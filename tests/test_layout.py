"""The package's layout rules, checked on the source (issues 10, 21): layers import only downwards, through each
unit's public seam (its ``__all__``: at most 40 names, written out); third-party libraries stay in their
layer; modules and functions stay short enough to read; imports sit at module tops. One test per rule, over
every module: each failure names the module and line (``linkopt/x/y.py:12: …``)."""

from __future__ import annotations

import ast
import functools
import subprocess
import sys
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "linkopt"

#: low to high; a module may import from its own layer and the ones before it; the package's entry
#: points (``import linkopt``, ``python -m linkopt``) are the top
LAYERS = [
    {"errors", "atomic", "jit", "lazy", "version", "runconfig", "solvers"},
    {"model"},
    {"kinematics"},
    {"analysis"},
    {"optimize", "maps"},
    {"usecases"},
    {"io", "viz"},
    {"bench"},
    {"cli"},
    {"__init__", "__main__"},
]
RANK = {name: i for i, group in enumerate(LAYERS) for name in group}
#: third-party packages that only one layer may import
OWNER = {"yaml": "io", "matplotlib": "viz", "typer": "cli", "rich": "cli"}
MAX_MODULE_LINES = 420
MAX_FUNCTION_LINES = 80
MAX_SEAM_NAMES = 40
#: imports that may wait until a function needs them: heavy optional libraries (matplotlib, through
#: viz and bench, costs ~0.3 s of start-up; distributed is an extra; rich.progress only for a live bar)
LAZY = {"viz", "bench", "matplotlib", "distributed", "dask", "mujoco", "rich.progress", "rich.live", "rich.markdown"}
#: the command line imports what lies below it inside its commands (issue 25: ``linkopt --help`` loads no
#: numpy, numba or yaml; ``linkopt solve`` nothing of the optimizer): any linkopt layer, and numpy
CLI_LAZY = {"numpy"} | {unit for unit in RANK if unit not in ("cli", "__init__", "__main__")}
MODULES = sorted(PKG.rglob("*.py"))


def _rel(path: Path) -> str:
    return str(path.relative_to(PKG.parent))


def _unit(path: Path) -> str:
    """The layer unit of a module: its subpackage, or its own name for a top-level module."""
    rel = path.relative_to(PKG)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


@functools.lru_cache(maxsize=None)
def _tree(path: Path) -> ast.Module:
    return ast.parse(path.read_text())


def _imports(path: Path):
    """(target parts, names, node) for every import of linkopt code in the module."""
    pkg_parts = list(path.relative_to(PKG).parts[:-1])
    for node in ast.walk(_tree(path)):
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


def _seam_file(unit: str) -> Path:
    return PKG / unit / "__init__.py" if (PKG / unit).is_dir() else PKG / f"{unit}.py"


@functools.lru_cache(maxsize=None)
def _seam(unit: str) -> tuple[list[str] | None, int]:
    """A unit's ``__all__`` as written (a list of strings, or ``list(NAME)`` of a dict written in the module),
    and its line; None where it is not written out."""
    tree = _tree(_seam_file(unit))
    dicts = {n.targets[0].id: n.value for n in tree.body
             if isinstance(n, ast.Assign) and isinstance(n.targets[0], ast.Name) and isinstance(n.value, ast.Dict)}
    for n in tree.body:
        if isinstance(n, (ast.Assign, ast.AnnAssign)) and getattr(n, "targets", [getattr(n, "target", None)])[0].id == "__all__":
            v = n.value
            if isinstance(v, (ast.List, ast.Tuple)) and all(isinstance(e, ast.Constant) for e in v.elts):
                return [e.value for e in v.elts], n.lineno
            if (isinstance(v, ast.Call) and getattr(v.func, "id", "") == "list" and len(v.args) == 1
                    and isinstance(v.args[0], ast.Name) and v.args[0].id in dicts):
                return [k.value for k in dicts[v.args[0].id].keys], n.lineno
            return None, n.lineno
    return None, 1


def _report(problems: list[str]) -> None:
    assert not problems, f"{len(problems)} problem(s):\n" + "\n".join(problems)


def test_imports_go_down_the_layers_through_public_seams():
    problems = []
    for path in MODULES:
        unit = _unit(path)
        for target, names, node in _imports(path):
            where, dest = f"{_rel(path)}:{node.lineno}", target[0]
            if dest not in RANK:
                problems.append(f"{where}: imports unknown linkopt unit {dest!r}")
                continue
            if RANK[dest] > RANK[unit]:
                problems.append(f"{where}: {unit} (layer {RANK[unit]}) imports {dest} (layer {RANK[dest]}), a higher layer")
            if dest == unit:
                continue
            if len(target) > 1:
                problems.append(f"{where}: imports linkopt.{'.'.join(target)}, inside {dest}: import from {dest}'s seam")
                continue
            private = [n for n in names if n.startswith("_") and not (n.startswith("__") and n.endswith("__"))]
            if private:
                problems.append(f"{where}: imports private {private} from {dest}")
            seam = _seam(dest)[0]
            outside = [n for n in names if seam is not None and n not in seam and n not in private]
            if outside:
                problems.append(f"{where}: imports {outside} from {dest}, not in its seam (__all__)")
    _report(problems)


def test_every_seam_is_short_and_written_out():
    problems = []
    for unit in sorted(RANK):
        if unit in ("__init__", "__main__") or not _seam_file(unit).exists():
            continue
        names, line = _seam(unit)
        where = f"{_rel(_seam_file(unit))}:{line}"
        if names is None:
            problems.append(f"{where}: __all__ is not written out (a list of names)")
        elif (PKG / unit).is_dir() and len(names) > MAX_SEAM_NAMES:
            problems.append(f"{where}: __all__ has {len(names)} names (at most {MAX_SEAM_NAMES})")
        elif len(set(names)) != len(names):
            problems.append(f"{where}: __all__ names {sorted(n for n in names if names.count(n) > 1)} twice")
    _report(problems)


def test_third_party_libraries_stay_in_their_layer():
    problems = []
    for path in MODULES:
        unit = _unit(path)
        for node in ast.walk(_tree(path)):
            mods = []
            if isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                mods = [node.module]
            for m in mods:
                owner = OWNER.get(m.split(".")[0])
                if owner is not None and owner != unit:
                    problems.append(f"{_rel(path)}:{node.lineno}: imports {m}, which belongs in {owner}/")
    _report(problems)


def test_modules_and_functions_are_short():
    problems = []
    for path in MODULES:
        n = path.read_text().count("\n")
        if n > MAX_MODULE_LINES:
            problems.append(f"{_rel(path)}:1: {n} lines (at most {MAX_MODULE_LINES})")
        for node in ast.walk(_tree(path)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > MAX_FUNCTION_LINES:
                    problems.append(f"{_rel(path)}:{node.lineno}: {node.name} has {length} lines "
                                    f"(at most {MAX_FUNCTION_LINES})")
    _report(problems)


def test_all_is_declared_once():
    problems = []
    for path in MODULES:
        augmented = [n.lineno for n in ast.walk(_tree(path)) if isinstance(n, ast.AugAssign)
                     and isinstance(n.target, ast.Name) and n.target.id == "__all__"]
        problems += [f"{_rel(path)}:{line}: __all__ extended; declare it once" for line in augmented]
    _report(problems)


def test_imports_are_at_module_top_unless_heavy_and_optional():
    problems = []
    for path in MODULES:
        for fn in ast.walk(_tree(path)):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                if isinstance(node, ast.Import):
                    mods = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom):
                    mods = [node.module or node.names[0].name]
                else:
                    continue
                if isinstance(node, ast.ImportFrom) and node.level:  # relative: the linkopt unit it names
                    mods = [(node.module or node.names[0].name).split(".")[0]]
                lazy = LAZY | (CLI_LAZY if _unit(path) == "cli" else set())
                problems += [f"{_rel(path)}:{node.lineno}: imports {m} inside {fn.name}; import it at the module top"
                             for m in mods if not (m in lazy or m.split(".")[0] in lazy)]
    _report(problems)


def test_kernels_are_private_modules():
    """The compiled kernels (what `linkopt.jit` compiles) live in ``_kernels.py`` (or ``_<part>_kernels.py``) modules, behind their
    subpackage's seam, and the readiness stamp keys on each of them."""
    problems = []
    for path in MODULES:
        compiles = any(target == ["jit"] and "njit" in names for target, names, _ in _imports(path))
        kernels = path.name.startswith("_") and path.name.endswith("_kernels.py")  # _kernels.py, _sweep_kernels.py
        if compiles and not kernels:
            problems.append(f"{_rel(path)}:1: compiles kernels (linkopt.jit.njit): it must be a private _kernels.py")
        if kernels:
            dotted = "linkopt." + ".".join(path.relative_to(PKG).with_suffix("").parts)
            if dotted not in (PKG / "jit.py").read_text():
                problems.append(f"{_rel(path)}:1: not in linkopt.jit.KERNEL_MODULES (the compiled-kernels stamp)")
    _report(problems)


def _loaded_by(statement: str) -> set[str]:
    code = f"import sys; {statement}; print('\\n'.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    return set(out.split())


def test_a_low_layer_loads_nothing_above_it():
    """``import linkopt.solvers`` loads no yaml, io or kinematics (the top level and each seam load lazily
    what they must); the model loads no compiler either. numba itself imports PyYAML (its config reader),
    so the compiled kernels bring yaml only through numba, nothing of linkopt above them."""
    loaded = _loaded_by("import linkopt.solvers")
    assert not {m for m in loaded if m == "yaml" or m.startswith(("yaml.", "numba", "linkopt.io", "linkopt.kinematics",
                                                                 "linkopt.model", "linkopt.analysis"))}, loaded
    assert {m for m in loaded if m.startswith("linkopt")} == {"linkopt", "linkopt.lazy", "linkopt.version",
                                                                  "linkopt.solvers"}
    loaded = _loaded_by("import linkopt.model")
    assert not {m for m in loaded if m == "yaml" or m.startswith(("numba", "linkopt.io", "linkopt.kinematics"))}
    kernels = _loaded_by("from linkopt.solvers import sigma_min")
    with_numba = _loaded_by("import numba")
    assert not {m for m in kernels - with_numba if m.startswith(("yaml", "linkopt.io", "linkopt.kinematics"))}


def test_equation_labels_are_unique_across_the_package():
    """An equation label, ``(B1)`` at the end of a docstring's equation line, names one equation: it is defined in
    one module only (a subpackage's `_kernels` module may restate its wrappers' equations)."""
    import re

    label = re.compile(r"\(([A-Z][A-Za-z]?[0-9]+'?)\)\s*$")
    defined: dict[str, dict[Path, int]] = {}
    for path in MODULES:
        for i, line in enumerate(path.read_text().splitlines(), 1):
            m = label.search(line)
            if m and not line.lstrip().startswith(("#", "return", "raise")):
                defined.setdefault(m.group(1), {}).setdefault(path, i)

    def clash(where: dict[Path, int]) -> bool:
        plain = [p for p in where if p.name != "_kernels.py"]
        units = {_unit(p) for p in where}
        return len(plain) > 1 or len(units) > 1

    problems = [f"({name}) is defined in {len(where)} modules: "
                + ", ".join(f"{_rel(p)}:{i}" for p, i in where.items())
                for name, where in sorted(defined.items()) if clash(where)]
    _report(problems)


def test_a_lazy_seam_name_is_never_one_of_its_modules():
    """A seam that loads its names on first use (PEP 562) must not name a function after the module that holds
    it: once that module is imported (by a sibling, at any time), the import system binds the package's
    attribute to the module, and ``from linkopt.unit import name`` gives the module instead of the function."""
    problems = []
    for unit in sorted(RANK):
        seam = _seam_file(unit)
        if seam.name != "__init__.py" or not seam.exists():
            continue
        tree = _tree(seam)
        lazy = {n.targets[0].id: n.value for n in tree.body if isinstance(n, ast.Assign)
                and isinstance(n.targets[0], ast.Name) and n.targets[0].id in ("_SEAM", "_LAZY")
                and isinstance(n.value, ast.Dict)}
        modules = {p.stem for p in seam.parent.glob("*.py")} | {p.name for p in seam.parent.iterdir() if p.is_dir()}
        for table in lazy.values():
            for key in table.keys:
                if isinstance(key, ast.Constant) and key.value in modules:
                    problems.append(f"{_rel(seam)}:{key.lineno}: {key.value!r} is both a name of the seam and a module")
    _report(problems)
