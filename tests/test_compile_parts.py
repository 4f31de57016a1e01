"""The kernels' compile in parts (`linkopt.jit.compile_part`): the clearance and effort kernels compile
the first time a process needs them, with their own stamp and their own line on stderr, and a
design without solid parts or a load never compiles them."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _env(cache: Path) -> dict:
    env = dict(os.environ, LINKOPT_CACHE_DIR=str(cache))
    env.pop("NUMBA_CACHE_DIR", None)
    return env


def test_a_part_compiles_once_per_install_and_tells_the_notice(tmp_path):
    code = ("import linkopt.jit as j; said = []; warmed = []; "
            "j.on_compile(lambda part, s: said.append((part, s is None))); "
            "j.compile_part('demo', lambda: warmed.append(1)); j.compile_part('demo', lambda: warmed.append(1)); "
            "print(len(warmed), said, j.kernels_ready('demo'), j.kernels_ready(), sorted(j.compiled_parts))")
    run = lambda: subprocess.run([sys.executable, "-c", code], env=_env(tmp_path), capture_output=True, text=True,
                                 check=True).stdout.strip()
    # the first process warms once (not again in the same process), told before and after, and stamps
    # that part only; the next process finds the stamp: no warm-up, no notice
    assert run() == "1 [('demo', True), ('demo', False)] True False ['demo']"
    assert run() == "0 [] True False ['demo']"


def test_a_design_without_solid_parts_or_a_load_never_needs_the_physical_kernels():
    code = ("import sys; from linkopt.io import load_mechanism, resolve_config; "
            "from linkopt.analysis import evaluate_design; import linkopt.jit as j; "
            "m = load_mechanism(sys.argv[1]); evaluate_design(m, resolve_config(m, None), per_dimension=2); "
            "print('physical' in j.compiled_parts)")
    for name, needs in (("five_bar.yaml", False), ("five_bar_frame.yaml", True)):
        out = subprocess.run([sys.executable, "-c", code, str(ROOT / "mechanisms" / name)], capture_output=True,
                             text=True, check=True).stdout.strip()
        assert out == str(needs), (name, out)


@pytest.mark.slow
def test_the_cli_says_each_compile_once_on_an_empty_cache(tmp_path):
    """An empty cache: the five-bar check compiles the main kernels only (one line), the framed five-bar
    then the clearance and effort kernels only (one line), and a second framed check compiles nothing."""
    env = _env(tmp_path / "cache")
    run = lambda name: subprocess.run([sys.executable, "-m", "linkopt", "check", str(ROOT / "mechanisms" / name)],
                                      env=env, capture_output=True, text=True, timeout=900)
    first = run("five_bar.yaml")
    assert first.returncode in (0, 1), first.stderr
    assert first.stderr.count("compiling linkopt's kernels") == 1 and "clearance and effort" not in first.stderr
    framed = run("five_bar_frame.yaml")
    assert framed.returncode in (0, 1), framed.stderr
    assert "compiling linkopt's kernels" not in framed.stderr
    assert framed.stderr.count("compiling linkopt's clearance and effort kernels") == 1, framed.stderr
    again = run("five_bar_frame.yaml")
    assert again.returncode == framed.returncode and "compiling" not in again.stderr, again.stderr


def test_plot_has_a_designs_physical_kernels_before_its_progress_line(tmp_path, monkeypatch):
    """``plot`` of a design with solid parts makes sure of its clearance kernels (compiled once, said on a line
    of its own) before its progress line starts, as ``check`` does, not under the line or in its workers."""
    from typer.testing import CliRunner

    import linkopt.cli.plot as cli_plot
    from linkopt import jit
    from linkopt.cli import app

    seen = []
    real_task = cli_plot.task

    def task(*args, **kwargs):
        seen.append(set(jit.compiled_parts))
        return real_task(*args, **kwargs)

    monkeypatch.setattr(cli_plot, "task", task)
    monkeypatch.setattr(jit, "compiled_parts", set())  # as in a fresh process
    r = CliRunner().invoke(app, ["plot", str(ROOT / "mechanisms" / "five_bar_frame.yaml"), "--resolution", "12",
                                 "-o", str(tmp_path / "frame.png")])
    assert r.exit_code == 0, r.output
    assert seen and "physical" in seen[0], seen
