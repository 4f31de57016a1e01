"""The anchors of ``linkopt bench`` (issue 11, part 4): the compiled closed-form five-bar and MuJoCo's
kinematic Gauss–Newton on the same loop agree with linkopt's FK, and the bench reports them beside
linkopt's warm FK solve (text and JSON), or says why not (MuJoCo not installed, not a five-bar).
No timing is asserted here: the performance targets live in the benchmarks."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from linkopt.bench import (
    GN_TOL,
    closed_form_anchor,
    five_bar_geometry,
    five_bar_tip,
    mujoco_anchor,
    mujoco_loop,
    shipped,
)
from linkopt.cli import app
from linkopt.io import load_mechanism
from linkopt.kinematics import end_effector_values, solve_forward, solve_forward_path

runner = CliRunner()


@pytest.mark.parametrize("file, spread", [("five_bar.yaml", 12.0), ("optimized/five_bar.yaml", 40.0)])
def test_closed_form_agrees_with_linkopt_fk_on_random_motor_values(file, spread):
    """Random motor values (degrees within ±spread of rest: the initial design's forward-singular
    curve lies beyond ±12°), reached by linkopt along its path from rest; the closed form follows
    the file (the optimized design has other joint locations)."""
    mech = load_mechanism(shipped(file))
    g, L = five_bar_geometry(mech), mech.reference_length
    for a in np.random.default_rng(7).uniform(-np.radians(spread), np.radians(spread), (8, 2)):
        fk = solve_forward_path(mech, a)
        assert fk.success, (np.degrees(a), fk.message)
        tip = np.array(five_bar_tip(g, a[0], a[1]))
        assert np.abs(tip - end_effector_values(mech, fk.x)).max() < 1e-9 * L, np.degrees(a)
    # the cranks pointing apart (-x and +x): the rods cannot meet
    assert np.isnan(five_bar_tip(g, np.radians(90.0), np.radians(-90.0))).all()


def test_closed_form_is_for_five_bars_only():
    info, timer = closed_form_anchor(load_mechanism(shipped("neck_2dof.yaml")), np.zeros(2), np.zeros(2))
    assert info["status"] == "not a five-bar" and "five joints" in info["detail"] and timer is None


@pytest.mark.parametrize("file", ["five_bar.yaml", "neck_2dof.yaml"])
def test_mujoco_gauss_newton_converges_and_agrees_with_linkopt_fk(file):
    mech = load_mechanism(shipped(file))
    loop = mujoco_loop(mech)
    scale = 1.0 / mech.motor_scales()
    a0 = np.full(mech.n_motors, 5.0) * scale
    s0 = solve_forward_path(mech, a0).x
    _, res0 = loop.solve(np.zeros(loop.m.nq), a0)
    assert res0 <= GN_TOL and loop.pose_error(s0) < 1e-8
    q0 = loop.d.qpos.copy()
    for step in np.random.default_rng(3).uniform(-3.0, 3.0, (4, mech.n_motors)):  # degrees from a0
        a1 = a0 + step * scale
        fk = solve_forward(mech, a1, start=s0)
        assert fk.success
        it, res = loop.solve(q0, a1)
        assert res <= GN_TOL and 0 < it <= 10
        assert loop.pose_error(fk.x) < 1e-8, step
    info, timer = mujoco_anchor(mech, a0, a0 + scale, solve_forward(mech, a0 + scale, start=s0).x)
    assert info["status"] == "ok" and info["agreement"] < 1e-8 and timer() > 0


def test_without_mujoco_the_anchor_says_not_installed(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco raises ImportError
    mech = load_mechanism(shipped("five_bar.yaml"))
    assert mujoco_loop(mech) is None
    info, timer = mujoco_anchor(mech, np.zeros(2), np.zeros(2), None)
    assert info == {"status": "not installed"} and timer is None
    r = runner.invoke(app, ["bench", "--only", "kinematics", "--repeat", "3"])
    assert r.exit_code == 0, r.output
    line = next(x for x in r.output.splitlines() if "MuJoCo kinematic Gauss–Newton" in x)
    assert line.count("not installed") == 2
    assert "closed form (compiled)" in r.output


def test_bench_json_reports_the_anchors_beside_the_warm_fk():
    r = runner.invoke(app, ["bench", "--only", "kinematics", "--repeat", "3", "--json"])
    assert r.exit_code == 0, r.output
    rows = {row["mechanism"]: row for row in json.loads(r.stdout)["kinematics"]}
    five, neck = rows["five-bar"], rows["neck-2dof"]
    cf = five["anchors"]["closed_form"]
    assert cf["status"] == "ok" and cf["agreement"] < 1e-9 and cf["seconds"] > 0
    assert cf["linkopt_over"] == pytest.approx(five["warm_fk"] / cf["seconds"])
    assert neck["anchors"]["closed_form"]["status"] == "not a five-bar"
    for row in (five, neck):
        gn = row["anchors"]["mujoco_gauss_newton"]
        assert gn["status"] == "ok" and gn["residual"] <= GN_TOL and gn["agreement"] < 1e-8
        assert gn["iterations"] >= 1 and gn["seconds"] > 0
        assert gn["linkopt_over"] == pytest.approx(row["warm_fk"] / gn["seconds"])


def test_bench_linalg_shows_the_sparse_and_inverse_iteration_kernels_beside_the_current_ones():
    """Issue 25, item 5: JᵀJ from the nonzeros (SP1) and eq. 2 + σ_min from one Cholesky factor with inverse
    iteration (SP2), timed beside the kernels in use, and as accurate (against the SVD, against eq. 2 in use)."""
    r = runner.invoke(app, ["bench", "--only", "linalg", "--repeat", "3", "--json"])
    assert r.exit_code == 0, r.output
    rows = json.loads(r.stdout)["linalg"]
    assert [row["mechanism"] for row in rows] == ["five-bar", "neck-3dof", "stewart-gough"]
    for row in rows:
        assert 0 < row["fill"] < 0.2 and row["gram_error"] < 1e-14
        assert row["sigma_error_new"] is not None and row["sigma_error_new"] < 1e-12 and row["sigma_error_now"] < 1e-12
        assert row["dsdv_error"] < 1e-10
        assert all(row[k] > 0 for k in ("gram_dense", "gram_sparse", "sens_sigma_now", "sens_sigma_new"))
    text = runner.invoke(app, ["bench", "--only", "linalg", "--repeat", "3"])
    assert text.exit_code == 0 and "JᵀJ sparse (SP1)" in text.output and "inverse iteration (SP2)" in text.output
