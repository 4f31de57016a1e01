"""What a person sees while linkopt works (issue 20): the library's progress callbacks, the live line and
the piped lines, the compile notice's stamp, and the smaller frictions a newcomer met (1-motor plots,
motors declared at the top level, a motor with no range, the format spec, the listed examples,
--patience, the edge-of-α− warning, too few copies for a certificate)."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import linkopt as lo
import linkopt.cli.progress as progress_mod
from linkopt.analysis import certify, dense_check, design_thresholds, evaluate_design, trials_to_show
from linkopt.analysis.robustness import wilson_interval
from linkopt.analysis.terms import max_f_sing
from linkopt.cli import app
from linkopt.cli.progress import Task
from linkopt.io import list_examples, load_mechanism, resolve_config
from linkopt.jit import kernels_stamp

ROOT = Path(__file__).resolve().parents[1]
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
OPTIMIZED = ROOT / "mechanisms" / "optimized" / "five_bar.yaml"
runner = CliRunner()

PENDULUM = """\
linkopt: 1
name: pendulum
units: {length: mm, angle: deg}
bodies: [ground, arm]
ground: ground
joints:
  shoulder: {type: revolute, bodies: [ground, arm], at: [0, 0, 0], axis: [0, 0, 1]MOTOR}
end_effector:
  y: {point: {body: arm, at: [100, 0, 0]}, coordinate: y, range: [-80, 80]}
"""


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def _recorder():
    seen = []
    return seen, lambda done, total, stage: seen.append((done, total, stage))


def _counts_up(seen, stage):
    """The (done, total) told for ``stage``: it only counts up."""
    got = [(d, t) for d, t, s in seen if s == stage]
    assert got, (stage, seen[:5])
    done = [d for d, _ in got]
    assert done == sorted(done) and all(d <= t for d, t in got), got[-5:]
    return got


# --------------------------------------------------------------------------- the library's callbacks
def test_evaluate_design_and_the_dense_check_count_up_to_their_totals():
    mech = load_mechanism(FIVE_BAR)
    cfg = resolve_config(mech)
    seen, cb = _recorder()
    ev = evaluate_design(mech, cfg, progress=cb)
    assert _counts_up(seen, "IK samples")[-1] == (len(ev.ik), 2 * len(ev.ik))
    assert _counts_up(seen, "adversarial samples")[-1] == (2 * len(ev.ik), 2 * len(ev.ik))
    seen.clear()
    dense_check(mech, design_thresholds(mech, cfg).alpha_minus, 8, progress=cb)
    assert _counts_up(seen, "backward sweep")[-1] == (64, 64)
    assert _counts_up(seen, "two-way check")


def test_the_certificate_counts_its_copies_then_each_margin_level():
    mech = load_mechanism(OPTIMIZED)
    cfg = resolve_config(mech, None, {"robustness": {"trials": 4, "margin_steps": 1}})
    seen, cb = _recorder()
    cert = certify(mech, cfg, progress=cb)
    assert _counts_up(seen, "tolerance")[-1] == (4, 4) and cert.trials == 4
    assert [s for _, _, s in seen if s.startswith("margin")] and seen[-1][2] == "margin level 1/1"


def test_the_fewest_trials_that_can_show_the_required_rate():
    for required in (0.5, 0.9, 0.95, 0.99):
        n = trials_to_show(required)
        assert wilson_interval(n, n)[0] >= required > wilson_interval(n - 1, n - 1)[0]
    assert trials_to_show(0.95) == 73


# --------------------------------------------------------------------------- the live line, the piped lines
@pytest.mark.parametrize("width", [40, 60, 80, 120])
def test_the_live_line_fits_the_width_and_keeps_what_it_is_first(width):
    t = Task("optimize five-bar", 40, mode="lines")
    t.update(7, stage="iteration", detail="best fails: 2/9 targets unreached, objective 4.12", eta=65.0, eta_bound="≤")
    lines = t.live_text(width).plain.split("\n")
    assert all(len(ln) < width for ln in lines) and lines[0].startswith("optimize five-bar: iteration 7/40"), lines
    if width >= 60:
        assert "ETA ≤ 65 s" in lines[0] and "objective 4.12" in lines[-1], lines
    assert len(lines) == (1 if width >= 120 else 2)  # the details beside the count, or below it


def test_piped_commands_print_progress_lines_and_quiet_ones_none(monkeypatch):
    monkeypatch.setattr(progress_mod, "FIRST_LINE", 0.0)
    monkeypatch.setattr(progress_mod, "EVERY", 0.0)
    r = run("check", OPTIMIZED, "--dense", "6", "--tolerance", "--trials", "3", "--workers", "1")
    assert r.exit_code == 0, r.output
    for words in ("check five-bar: IK samples ", "check five-bar: backward sweep ", "/36",
                  "certify five-bar: tolerance ", "/3 copies"):
        assert words in r.stderr, (words, r.stderr)
    r = run("check", OPTIMIZED, "--dense", "6", "-q")
    assert r.exit_code == 0 and r.stderr == "", r.stderr
    r = run("check", OPTIMIZED, "--json")
    assert r.exit_code == 0 and "check five-bar" not in r.stderr  # --json alone: no progress


def test_the_stamp_changes_with_the_install_path_and_a_touched_source(tmp_path):
    here = kernels_stamp()
    assert here is not None
    copy = tmp_path / "elsewhere"
    shutil.copytree(ROOT / "linkopt", copy / "linkopt", ignore=shutil.ignore_patterns("__pycache__"))
    there = kernels_stamp(copy)
    assert there != here  # numba keys its cache on the folder: a second install compiles again
    source = copy / "linkopt" / "analysis" / "_kernels.py"
    os.utime(source, (source.stat().st_atime, source.stat().st_mtime + 10))
    assert kernels_stamp(copy) != there


# --------------------------------------------------------------------------- frictions
def test_a_one_motor_plot_draws_samples_the_original_and_the_mechanism(tmp_path):
    f = tmp_path / "pendulum.yaml"
    f.write_text(PENDULUM.replace("MOTOR", ", motor: {range: [-120, 120]}"))
    r = run("plot", f, "--samples", "--draw", "--motors", "shoulder=30", "--before", f, "-o", tmp_path / "p.png")
    assert r.exit_code == 0, r.output
    from linkopt import viz

    mech = load_mechanism(f)
    fig, _ = viz.design_figure(mech, ("motor", "ee"), 20, config=resolve_config(mech), samples=True, draw=True,
                               before=mech)
    labels = {t.get_text() for leg in fig.legends for t in leg.get_texts()}
    assert {"IK samples", "adversarial samples", "original design"} <= labels
    assert len(fig.axes) == 2 + 2  # the two curves, the rest pose and the adversarial sample drawn


def test_motors_are_said_to_go_on_their_joints(tmp_path):
    f = tmp_path / "m.yaml"
    f.write_text(PENDULUM.replace("MOTOR", "") + "motors: [shoulder]\n")
    r = run("info", f)
    assert r.exit_code == 2 and "a motor is declared on the joint it drives" in r.output, r.output
    f.write_text(PENDULUM.replace("MOTOR", ""))
    r = run("info", f)
    assert r.exit_code == 2 and "add motor: {range: [lo, hi]} to a revolute or prismatic joint" in r.output


def test_info_says_a_motor_without_a_range_is_not_limited(tmp_path):
    f = tmp_path / "m.yaml"
    f.write_text(PENDULUM.replace("MOTOR", ", motor: {}"))
    r = run("info", f)
    assert r.exit_code == 0, r.output
    assert "none deg" not in r.output and "none (not limited)" in r.output


def test_the_format_spec_ships_and_docs_prints_it():
    r = run("docs", "format")
    assert r.exit_code == 0 and r.stdout.startswith("# The linkopt mechanism file, format 1")
    r = run("docs", "format", "--path")
    assert r.exit_code == 0 and Path(r.stdout.strip()).name == "mechanism-format.md"
    r = run("docs", "nope")
    assert r.exit_code == 2 and "unknown document 'nope'" in r.output


def test_a_users_optimized_file_beside_the_examples_is_not_listed_as_shipped():
    mine = ROOT / "mechanisms" / "five_bar.optimized.yaml"
    existed = mine.exists()
    if not existed:
        mine.write_text(FIVE_BAR.read_text())
    try:
        names = {(e.kind, e.name) for e in list_examples()}
        assert ("mechanisms", "five_bar") in names and ("mechanisms", "five_bar.optimized") not in names
    finally:
        if not existed:
            mine.unlink()


def test_patience_on_the_command_line_stops_the_run(tmp_path):
    shutil.copy(OPTIMIZED, tmp_path / "d.yaml")
    (tmp_path / "c.yaml").write_text("sampling: {per_dimension: 2}\noptimizer: {particles: 2, iterations: 6, "
                                     "seed: 3, workers: 1}\nrobustness: {trials: 2, margin_steps: 0, copies: 0}\n")
    r = run("optimize", tmp_path / "d.yaml", "-c", tmp_path / "c.yaml", "--patience", "1", "--json")
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["iterations"] == 2 and "has not improved for 1 iteration" in data["message"], data


def test_a_design_on_the_edge_of_alpha_minus_without_a_tolerance_is_warned(tmp_path):
    mech = load_mechanism(OPTIMIZED)
    ev = evaluate_design(mech, resolve_config(mech))
    worst = max_f_sing(ev)
    assert worst == max(s.measure.f_sing for s in [*ev.ik, *ev.adversarial])
    text = OPTIMIZED.read_text().replace("tolerance: {position: 0.25}", "")
    f = tmp_path / "edge.yaml"  # α− just above the worst adversarial f_sing, no tolerance: it passes by 1 %
    f.write_text(text.replace("alpha_minus: 31.1001427151", f"alpha_minus: {worst * 1.01!r}"))
    r = run("check", f)
    assert r.exit_code == 0, r.output
    assert "passes by 1.0 % of α− only" in r.stderr and "tolerance: {position: 0.25}" in r.stderr, r.stderr
    rep = json.loads(run("check", f, "--json").stdout)
    assert rep["warnings"] and abs(rep["edge"] - 0.01 / 1.01) < 1e-6
    assert json.loads(run("check", OPTIMIZED, "--json").stdout)["warnings"] == []  # it has a tolerance


def test_importing_linkopt_compiles_nothing(tmp_path):
    """A cold import used to compile (the LAPACK priming ran at import, 39 s, before any notice)."""
    import subprocess
    import sys

    cache = tmp_path / "cache"
    env = {**os.environ, "LINKOPT_CACHE_DIR": str(cache), "PYTHONPATH": str(Path(lo.__file__).parents[1])}
    env.pop("NUMBA_CACHE_DIR", None)
    subprocess.run([sys.executable, "-c", "import linkopt, linkopt.cli, linkopt.analysis, linkopt.optimize"],
                   env=env, check=True, timeout=120)
    assert not list(cache.rglob("*.nbi")), sorted(cache.rglob("*"))
