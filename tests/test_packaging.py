"""Issue 14, item 2 (and the packaging bits of item 6): the examples ship with the package.

A non-editable install could not run its own examples (`linkopt bench`: ``…/site-packages/mechanisms/
five_bar.yaml: no such file``; ``-c configs/five_bar_quick.yaml`` only inside a checkout). Now the
wheel holds ``mechanisms/``, ``mechanisms/optimized/`` and ``configs/`` as package data,
`linkopt.io.examples_dir` finds them in any install, ``-c NAME`` names a shipped configuration, and
``linkopt examples [--copy DIR]`` lists or copies them. The last test builds the wheel, installs it
into a fresh virtual environment and runs the examples from an empty folder.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from importlib import metadata
from pathlib import Path

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

import linkopt.cli.examples  # noqa: F401  (registers the command until linkopt/cli/__init__.py imports it)
from linkopt.version import __version__
from linkopt.bench import example_config, shipped
from linkopt.cli import app
from linkopt.errors import MechanismError
from linkopt.io import (
    examples_dir,
    list_examples,
    load_config,
    shipped_config,
    shipped_example,
)

ROOT = Path(__file__).resolve().parents[1]
runner = CliRunner()

MECHANISMS = sorted(p.name for p in (ROOT / "mechanisms").glob("*.yaml") if not p.name.endswith(".optimized.yaml"))
OPTIMIZED = sorted(p.name for p in (ROOT / "mechanisms" / "optimized").glob("*.yaml"))
CONFIGS = sorted(p.name for p in (ROOT / "configs").glob("*.yaml"))


# --------------------------------------------------------------------------- the lookup
def test_examples_dir_finds_the_shipped_folders():
    assert sorted(p.name for p in examples_dir("mechanisms").glob("*.yaml")) == MECHANISMS
    assert sorted(p.name for p in examples_dir("optimized").glob("*.yaml")) == OPTIMIZED
    assert sorted(p.name for p in examples_dir("configs").glob("*.yaml")) == CONFIGS
    assert "five_bar.yaml" in MECHANISMS and "five_bar.yaml" in OPTIMIZED and "five_bar_quick.yaml" in CONFIGS


def test_shipped_example_by_name_with_or_without_suffix():
    assert shipped_example("five_bar") == shipped_example("five_bar.yaml") == examples_dir() / "five_bar.yaml"
    assert shipped_example("five_bar", "optimized") == examples_dir("optimized") / "five_bar.yaml"
    assert shipped_example("six_bar") is None
    assert shipped_example("optimized/five_bar") is None  # a name, not a path
    assert shipped_example("") is None


def test_bench_and_table_one_use_the_lookup():
    """`linkopt.bench.shipped` went two folders up from its own file: a checkout only."""
    assert shipped("five_bar.yaml") == examples_dir() / "five_bar.yaml"
    assert shipped("five_bar.yaml").is_file()
    assert example_config(None, "neck_3dof.yaml") == examples_dir("configs") / "neck_3dof.yaml"
    assert example_config(None, "five_bar") is None  # no configs/five_bar.yaml: the defaults


def test_config_by_bare_name_is_the_shipped_one(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no such file here
    shipped_cfg = load_config(ROOT / "configs" / "five_bar_quick.yaml")
    assert load_config("five_bar_quick") == shipped_cfg
    assert load_config(Path("five_bar_quick.yaml")) == shipped_cfg
    assert shipped_config("five_bar_quick") == examples_dir("configs") / "five_bar_quick.yaml"


def test_an_existing_file_wins_over_the_shipped_config(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("five_bar_quick.yaml").write_text("optimizer: {particles: 3}\n", encoding="utf-8")
    assert shipped_config("five_bar_quick.yaml") is None
    assert load_config("five_bar_quick.yaml").optimizer.particles == 3


def test_a_name_that_is_neither_file_nor_shipped_says_so(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(MechanismError) as info:
        load_config("five_bar_quik")
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("five_bar_quik: cannot read the configuration: ")
    assert "nor is 'five_bar_quik' a shipped configuration" in msg and "five_bar_quick" in msg
    with pytest.raises(MechanismError) as info:  # a path is only a path
        load_config(tmp_path / "five_bar_quick.yaml")
    assert "shipped" not in str(info.value)


def test_check_takes_a_shipped_config_by_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    fb = str(ROOT / "mechanisms" / "optimized" / "five_bar.yaml")
    r = runner.invoke(app, ["check", fb, "-c", "five_bar_quick", "--samples", "2", "--json"])
    assert r.exit_code == 0, r.output
    r = runner.invoke(app, ["check", fb, "--config", "five_bar_quik", "--samples", "2"])
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "nor is 'five_bar_quik' a shipped configuration" in lines[0]


# --------------------------------------------------------------------------- linkopt examples
def test_examples_lists_mechanisms_optimized_designs_and_configs():
    r = runner.invoke(app, ["examples"])
    assert r.exit_code == 0, r.output
    for name in ("five_bar", "neck_3dof", "five_bar_quick", "Symmetric planar five-bar.", "optimized designs",
                 "run configurations", "--copy DIR"):
        assert name in r.stdout
    r = runner.invoke(app, ["examples", "--json"])
    assert r.exit_code == 0
    doc = json.loads(r.stdout)
    assert {(d["kind"], d["name"] + ".yaml") for d in doc} == (
        {("mechanisms", n) for n in MECHANISMS} | {("optimized", n) for n in OPTIMIZED}
        | {("configs", n) for n in CONFIGS})
    fb = next(d for d in doc if d["kind"] == "mechanisms" and d["name"] == "five_bar")
    assert fb["summary"] == "Symmetric planar five-bar." and fb["copy_to"] == "five_bar.yaml"
    assert all(e.summary for e in list_examples())


def test_examples_copy_writes_every_file_then_refuses_to_overwrite(tmp_path):
    dest = tmp_path / "mine"
    r = runner.invoke(app, ["examples", "--copy", str(dest)])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in dest.glob("*.yaml")) == MECHANISMS
    assert sorted(p.name for p in (dest / "optimized").glob("*.yaml")) == OPTIMIZED
    assert sorted(p.name for p in (dest / "configs").glob("*.yaml")) == CONFIGS
    assert (dest / "five_bar.yaml").read_bytes() == (ROOT / "mechanisms" / "five_bar.yaml").read_bytes()
    assert "copied" in r.stderr and "linkopt check" in r.stderr

    (dest / "five_bar.yaml").write_text("mine\n", encoding="utf-8")
    r = runner.invoke(app, ["examples", "--copy", str(dest)])
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "--copy" in lines[0] and "exists" in lines[0] and "--force" in lines[0]
    assert (dest / "five_bar.yaml").read_text() == "mine\n"  # nothing was copied

    r = runner.invoke(app, ["examples", "--copy", str(dest), "--force"])
    assert r.exit_code == 0, r.output
    assert (dest / "five_bar.yaml").read_bytes() == (ROOT / "mechanisms" / "five_bar.yaml").read_bytes()


def test_examples_bad_input_is_one_line_exit_2(tmp_path):
    r = runner.invoke(app, ["examples", "--force"])
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1 and "--force" in r.stderr
    afile = tmp_path / "a.txt"
    afile.write_text("x")
    r = runner.invoke(app, ["examples", "--copy", str(afile)])
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1 and "is a file" in r.stderr


# --------------------------------------------------------------------------- the app's own options
def test_version_h_and_completion():
    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0 and r.stdout.strip() == f"linkopt {__version__}"
    r = runner.invoke(app, ["-h"])
    assert r.exit_code == 0 and "--install-completion" in r.stdout and "--show-completion" in r.stdout
    assert "examples" in r.stdout
    r = runner.invoke(app, ["check", "-h"])
    assert r.exit_code == 0 and "--dense" in r.stdout
    r = runner.invoke(app, ["examples", "-h"])
    assert r.exit_code == 0 and "--copy" in r.stdout


def test_license_file():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License") and "the linkopt developers" in text


# --------------------------------------------------------------------------- the wheel, installed
def _setuptools_new_enough() -> bool:
    """PEP 639 ``license = "MIT"`` needs setuptools ≥ 77 (pyproject's build requirement)."""
    try:
        return int(metadata.version("setuptools").split(".")[0]) >= 77
    except metadata.PackageNotFoundError:
        return False


def _build_wheel(tmp: Path) -> Path:
    """The wheel of a copy of the checkout (the build leaves nothing in the checkout)."""
    src = tmp / "src"
    src.mkdir()
    for name in ("linkopt", "mechanisms", "configs", "docs"):
        shutil.copytree(ROOT / name, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, src / name)
    isolation = ["--no-build-isolation"] if _setuptools_new_enough() else []  # else pip fetches setuptools
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", *isolation, "-q", "-w", str(tmp / "dist"),
                    str(src)], check=True, timeout=300)
    (wheel,) = (tmp / "dist").glob("linkopt-*.whl")
    return wheel


def _fresh_venv(tmp: Path) -> Path:
    """A new virtual environment that sees this one's dependencies (numpy, …) but not its linkopt: a
    ``.pth`` adds this environment's site-packages as plain folders (their own .pth files, e.g. an
    editable linkopt's finder, are not run); the venv's own site-packages comes first."""
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / ("Scripts" if os.name == "nt" else "bin") / ("python.exe" if os.name == "nt" else "python")
    site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    outer = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    (Path(site) / "_outer_environment.pth").write_text("\n".join(sorted(outer)) + "\n", encoding="utf-8")
    return python


@pytest.mark.slow
def test_the_wheel_installed_in_a_fresh_venv_runs_its_examples_from_an_empty_folder(tmp_path):
    wheel = _build_wheel(tmp_path)
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        meta = z.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "linkopt").rglob("*.py")}
    assert modules <= names, f"not in the wheel (list the subpackage in pyproject.toml): {sorted(modules - names)}"
    for folder, files in (("mechanisms", MECHANISMS), ("mechanisms/optimized", OPTIMIZED), ("configs", CONFIGS)):
        assert {f"linkopt/examples/{folder}/{f}" for f in files} <= names
    assert "linkopt/examples/docs/mechanism-format.md" in names  # linkopt docs format, from any install
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    for line in ("License-Expression: MIT", "Author: the linkopt developers", "Classifier: Programming Language",
                 "Keywords: "):
        assert line in meta
    assert "Project-URL" not in meta  # no public URL yet

    python = _fresh_venv(tmp_path)
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "--no-index", "-q",
                    str(wheel)], check=True, timeout=300)
    exe = python.parent / ("linkopt.exe" if os.name == "nt" else "linkopt")
    work = tmp_path / "empty"
    work.mkdir()
    # a cold kernel cache of its own (issue 11): compiled once, by the first command that computes
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR")}
    env["LINKOPT_CACHE_DIR"] = str(tmp_path / "kernel-cache")

    def run(*args):
        return subprocess.run([str(exe), *args], cwd=work, env=env, capture_output=True, text=True, timeout=300)

    where = subprocess.run([str(python), "-c", "import linkopt; print(linkopt.__file__)"], cwd=work, env=env,
                           capture_output=True, text=True, check=True).stdout
    assert Path(where.strip()).is_relative_to(tmp_path / "venv"), where  # the wheel's linkopt, not the checkout
    r = run("examples", "--json")
    assert r.returncode == 0, r.stderr
    listed = json.loads(r.stdout)
    assert len(listed) == len(MECHANISMS) + len(OPTIMIZED) + len(CONFIGS)
    assert all(Path(d["path"]).is_relative_to(tmp_path / "venv") for d in listed)  # the package data
    r = run("docs", "format")
    assert r.returncode == 0 and r.stdout.startswith("# The linkopt mechanism file"), r.stderr
    r = run("examples", "--copy", ".")
    assert r.returncode == 0, r.stderr
    assert "compiling" not in r.stderr  # copying files needs no kernels
    r = run("check", "five_bar.yaml")
    assert r.returncode == 1, r.stdout + r.stderr  # the initial design fails, with its verdict
    assert "FAIL five_bar.yaml" in r.stdout and "out of reach" in r.stdout
    assert r.stderr.count("compiling linkopt's kernels") == 1  # one line, the first time
    assert any((tmp_path / "kernel-cache").rglob("*.nbi"))  # numba's index files, in the user cache
    r = run("check", "optimized/five_bar.yaml")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "compiling" not in r.stderr  # cached
    assert "PASS optimized/five_bar.yaml" in r.stdout
    r = run("bench", "--only", "kinematics", "--repeat", "3", "--json")  # its examples from the package data
    assert r.returncode == 0, r.stderr
    assert {row["mechanism"] for row in json.loads(r.stdout)["kinematics"]} == {"five-bar", "neck-2dof"}
    # the README's round from the same empty folder: export to MuJoCo, and a circle traced to motor commands
    r = run("export", "optimized/five_bar.yaml", "--mjcf", "fb.xml")
    assert r.returncode == 0, r.stderr
    model = mujoco.MjModel.from_xml_path(str(work / "fb.xml"))
    assert model.nu == 2 and model.neq == 2
    rows = ["t,x,y"] + [f"{i / 10},{20 * np.cos(i * np.pi / 18)},{80 + 20 * np.sin(i * np.pi / 18)}" for i in range(37)]
    (work / "circle.csv").write_text("\n".join(rows) + "\n")
    r = run("trace", "optimized/five_bar.yaml", "--ee", "circle.csv", "-o", "motors.csv")
    assert r.returncode == 0, r.stdout + r.stderr
    assert (work / "motors.csv").read_text().splitlines()[0] == "t,motor_l,motor_r"
    assert len((work / "motors.csv").read_text().splitlines()) == 38


def test_run_folders_are_ignored_by_git():
    assert "*.optimized.run/" in (ROOT / ".gitignore").read_text().splitlines()
