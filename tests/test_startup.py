"""Start-up (issue 25): what each command loads before it does anything. Read from the modules a real process
imports (``python -X importtime`` lists every one), not from timings: the times live in
``linkopt bench --only startup``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"

#: what --help and --version must not load: the compiler, numpy and what is built on it, yaml, the plots
HEAVY = ("numba", "llvmlite", "numpy", "scipy", "matplotlib", "yaml", "mujoco", "distributed", "dask")
#: linkopt's own layers below the command line
LAYERS = ("linkopt.solvers", "linkopt.model", "linkopt.kinematics", "linkopt.analysis", "linkopt.optimize",
          "linkopt.maps", "linkopt.usecases", "linkopt.io", "linkopt.viz", "linkopt.bench", "linkopt.jit")


def _loaded(*args: str) -> tuple[set[str], subprocess.CompletedProcess]:
    """The modules ``linkopt ARGS`` imports (the console script's code, run as ``python -m linkopt``)."""
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "linkopt", *args], capture_output=True,
                       text=True, cwd=ROOT, timeout=300)
    names = {line.rsplit("|", 1)[1].strip() for line in r.stderr.splitlines() if line.startswith("import time:")}
    return names - {"package"}, r


def _under(names: set[str], roots) -> list[str]:
    return sorted(n for n in names if any(n == r or n.startswith(r + ".") for r in roots))


@pytest.mark.parametrize("args", [["--help"], ["--version"], ["solve", "--help"], ["optimize", "--help"]])
def test_help_and_version_load_no_numerics(args):
    names, r = _loaded(*args)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "linkopt.cli.app" in names  # the listing is real: it names the modules that ran
    assert not _under(names, HEAVY), _under(names, HEAVY)
    assert not _under(names, LAYERS), _under(names, LAYERS)
    if args == ["--version"]:
        assert r.stdout.startswith("linkopt ")


def test_help_lists_every_command_in_order():
    """The commands load lazily, yet ``--help`` lists them all, in their order."""
    from linkopt.cli.app import COMMANDS

    r = subprocess.run([sys.executable, "-m", "linkopt", "--help"], capture_output=True, text=True, cwd=ROOT,
                       timeout=120, env={**__import__("os").environ, "COLUMNS": "200", "TERM": "dumb"})
    assert r.returncode == 0, r.stderr
    rows = [line.split()[1] for line in r.stdout.splitlines() if line.startswith("│ ") and len(line.split()) > 2]
    found = [name for name in rows if name in COMMANDS]
    assert found == list(COMMANDS), r.stdout


def test_solve_loads_only_what_it_runs():
    """A warm ``solve`` loads the kinematics and its kernels, and nothing of the optimizer, the maps, the
    plots or the other commands."""
    names, r = _loaded("solve", str(FIVE_BAR), "--motors", "motor_l=10,motor_r=-5")
    assert r.returncode == 0, r.stderr[-2000:]
    assert "solved" in r.stdout
    assert "linkopt.kinematics" in names and "numba" in names
    unwanted = _under(names, ("matplotlib", "linkopt.optimize", "linkopt.maps", "linkopt.viz", "linkopt.usecases",
                              "linkopt.bench", "distributed", "dask", "mujoco"))
    unwanted += [n for n in names if n.startswith("linkopt.cli.") and n.split(".")[2] not in
                 ("app", "render", "progress", "compiled", "solve")]
    assert not unwanted, unwanted
    # LAPACK and BLAS from scipy's two extension modules alone, not the scipy.linalg package (≈0.1–0.4 s)
    assert "linkopt.solvers._lapack" in names  # (it loads them by file: -X importtime does not list them)
    assert not {"scipy.linalg", "scipy.linalg._basic", "scipy.sparse"} & names, sorted(_under(names, ["scipy"]))
    # kernels loaded from the cache without numba's compile registries (`linkopt.jit._KernelCache`)
    assert "numba.core.caching" in names
    assert not {"numba.np.random.generator_core", "numba.typed.typeddict", "numba.np.arraymath"} & names


def test_kernels_load_from_the_cache_and_compile_in_one_process(tmp_path):
    """A kernel loaded from the cache without numba's registries runs, and a kernel compiled afterwards in
    the same process (which refreshes them) compiles and runs too; both give numpy's answers. The loaded
    library's bitcode is parsed only when the new kernel, which calls it, links it in (`linkopt.jit`)."""
    code = """
import numpy as np
from linkopt import jit
from linkopt.solvers import min_singular_triplet_k
from numba import njit  # not cached: compiled here, after min_singular_triplet_k's load
rng = np.random.default_rng(7)
J = rng.standard_normal((9, 6))
sigma = np.linalg.svd(J, compute_uv=False)[-1]
print(abs(min_singular_triplet_k(J)[0] - sigma) < 1e-12)
library = min_singular_triplet_k.overloads[min_singular_triplet_k.signatures[0]].library
print(not jit._LOAD_LAZY or library._bitcode is not None)  # loaded: its bitcode not parsed yet
@njit
def fresh(x, J):
    return np.sort(x)[0] + np.linalg.norm(x) + min_singular_triplet_k(J)[0]
x = rng.standard_normal(5)
print(abs(fresh(x, J) - (np.sort(x)[0] + np.linalg.norm(x) + sigma)) < 1e-12)
print(library._bitcode is None)  # linked into fresh: parsed
"""
    import os

    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    script = tmp_path / "load_then_compile.py"
    script.write_text(code)
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path, env=env,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split() == ["True"] * 4, r.stdout


def test_importing_the_layers_compiles_and_primes_nothing():
    """No kernel is compiled, loaded from the cache or called (LAPACK priming) at import time: every
    dispatcher of every kernel module is still empty after importing every layer."""
    code = """
import importlib, numba, sys
from numba.core.registry import CPUDispatcher
for unit in ("solvers", "model", "kinematics", "analysis", "optimize", "maps", "usecases", "io", "cli"):
    importlib.import_module("linkopt." + unit)
import linkopt.cli
from linkopt.jit import KERNEL_MODULES
loaded = []
for name in KERNEL_MODULES:
    mod = importlib.import_module(name)
    kernels = [v for v in vars(mod).values() if isinstance(v, CPUDispatcher)]
    assert kernels, name
    loaded += [f"{name}.{k.py_func.__name__}" for k in kernels if k.overloads]
print(len(loaded), loaded)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.startswith("0 []"), r.stdout


def test_the_console_script_exits_with_its_status_and_all_its_output(tmp_path):
    """The CLI ends without the interpreter's teardown (`linkopt.cli.app._leave`): what it printed arrives
    whole, piped, and the exit status is the command's."""
    ok = subprocess.run([sys.executable, "-m", "linkopt", "solve", str(FIVE_BAR), "--motors", "motor_l=10,motor_r=-5",
                         "--json"], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert ok.returncode == 0, ok.stderr
    import json

    assert json.loads(ok.stdout)["ok"] is True
    bad = subprocess.run([sys.executable, "-m", "linkopt", "solve", str(FIVE_BAR), "--motors", "motor_l=1e9"],
                         capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert bad.returncode == 2 and "beyond the motor's range" in bad.stderr, (bad.returncode, bad.stderr)
    usage = subprocess.run([sys.executable, "-m", "linkopt", "no-such-command"], capture_output=True, text=True,
                           cwd=tmp_path, timeout=120)
    assert usage.returncode == 2 and "no-such-command" in usage.stderr
