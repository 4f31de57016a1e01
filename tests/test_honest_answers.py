"""Honest answers (issue 23, items 16-18): a cone too narrow to move is named as the limit, an interrupted
certificate is said to be interrupted (not "does NOT pass"), a spherical linkage's locked copies are called
locked (and why a position tolerance cannot be judged on it), and a backward solve that crosses a fold of
the FK or ends on a singularity says so instead of "solved" (checked against closed forms and against FK)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from parallel_closed_forms import joints_of, rpr_ik, rpr_type2
from typer.testing import CliRunner

from linkopt.analysis import CopyJudge, certify, design_thresholds, perturbed_copy, trace_path
from linkopt.analysis.robustness import rigid_loop
from linkopt.cli import app
from linkopt.errors import MechanismError
from linkopt.io import dump_mechanism, load_mechanism, parse_mechanism, resolve_config
from linkopt.optimize import optimize_design, optimized_header
from linkopt.optimize.run import optimized_description

ROOT = Path(__file__).parent.parent
REF = ROOT / "tests" / "reference"
RPR = REF / "planar_3rpr.yaml"
SPHERICAL = REF / "spherical_five_bar.yaml"
OPTIMIZED = ROOT / "mechanisms" / "optimized" / "five_bar.yaml"
runner = CliRunner()
TINY = {"sampling": {"per_dimension": 2}, "optimizer": {"particles": 3, "iterations": 1, "seed": 1, "workers": 1},
        "robustness": {"trials": 4, "margin_steps": 0, "copies": 0}}


# --------------------------------------------------------------------------- item 16: a cone of 1e-9°
def test_a_cone_too_narrow_to_move_is_named_as_what_stops_the_targets(tmp_path):
    text = (ROOT / "mechanisms" / "neck_2dof.yaml").read_text()
    old = "ball_l:  {type: spherical, bodies: [crank_l, rod_l], at: [-30, -20, 20]}"
    assert old in text
    path = tmp_path / "cone.yaml"
    path.write_text(text.replace(old, old[:-1] + ", cone: 1.0e-9}"))
    r = runner.invoke(app, ["check", str(path), "--samples", "2"])
    assert r.exit_code == 1, r.output
    line = r.stdout.strip().splitlines()[-1]
    assert "4 of 4 targets out of reach: stopped by joint ball_l at its cone 1e-09°" in line, line
    assert "no limit" not in line and "local minimum" not in line


# --------------------------------------------------------------------------- item 16: the certificate interrupted
@pytest.fixture(scope="module")
def optimized():
    mech = load_mechanism(OPTIMIZED)
    assert mech.tolerance is not None
    return mech, resolve_config(mech, None, TINY)


def test_an_interrupted_certificate_is_said_to_be_interrupted(optimized, monkeypatch):
    mech, cfg = optimized

    def ctrl_c(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr("linkopt.optimize.driver.certify", ctrl_c)
    res = optimize_design(mech, cfg)
    assert res.status == 2 and res.nominal and res.certificate_interrupted and not res.success
    header, description = optimized_header(Path("f.yaml"), res), optimized_description(Path("f.yaml"), res)
    for text in (header, description):
        assert "does NOT pass" not in text, text
        assert "its tolerance certificate was interrupted: run linkopt check --tolerance on it" in text, text
    assert "passes nominally, but its tolerance certificate was interrupted" in header


def test_a_run_interrupted_before_its_certificate_does_not_claim_to_pass_it(optimized):
    mech, cfg = optimized

    def ctrl_c(info):
        raise KeyboardInterrupt

    res = optimize_design(mech, cfg, iterations=2, callback=ctrl_c)
    assert res.status == 2 and res.nominal and res.certificate is None and not res.success
    description = optimized_description(Path("f.yaml"), res)
    assert "passes linkopt check --tolerance" not in description  # it was never certified
    assert "the run was interrupted before its tolerance certificate" in description


def test_the_cli_writes_an_interrupted_certificate_into_the_optimized_file(tmp_path, monkeypatch):
    src = tmp_path / "fb.yaml"
    src.write_text(OPTIMIZED.read_text())
    conf = tmp_path / "c.yaml"
    conf.write_text(json.dumps(TINY))

    def ctrl_c(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr("linkopt.optimize.driver.certify", ctrl_c)
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--json"])
    assert r.exit_code == 130, r.output
    text = (tmp_path / "fb.optimized.yaml").read_text()
    assert "passes nominally, but its tolerance certificate was interrupted" in text and "does NOT pass" not in text
    data = json.loads(r.stdout)
    assert data["after"]["passes_nominally"] is True and data["after"]["passes"] is False


# --------------------------------------------------------------------------- item 17: a spherical five-bar
@pytest.fixture(scope="module")
def spherical():
    mech = load_mechanism(SPHERICAL)
    return mech, resolve_config(mech)


def test_every_copy_of_a_spherical_five_bar_is_locked_as_the_loader_says_of_it(spherical):
    mech, cfg = spherical
    assert rigid_loop(mech) == "spherical"
    copy = perturbed_copy(mech, 0, mech.tolerance.position, 0.0, 0)
    # independent of the certificate: the loader's own mobility check of such a copy (what `info` runs)
    with pytest.raises(MechanismError) as e:
        parse_mechanism(dump_mechanism(copy), "copy.yaml")
    assert "the mechanism is locked at rest: with the motors free it has 0 free motions, it needs 2" in str(e.value)
    verdict = CopyJudge(mech, cfg, design_thresholds(mech, cfg), 0.0, 0).evaluate(0, mech.tolerance.position)
    assert verdict.locked and not verdict.passes and verdict.found == () and verdict.reasons == [("locked", None)]


def test_the_certificate_of_a_spherical_five_bar_says_its_copies_are_locked(spherical):
    r = runner.invoke(app, ["check", str(SPHERICAL), "--tolerance", "--json"])
    assert r.exit_code == 1, r.output
    rob = json.loads(r.stdout)["robustness"]
    assert rob["trials"] == 30 and rob["passed"] == 0 and rob["locked"] == 30 and rob["rigid_loop"] == "spherical"
    assert [x["reason"] for x in rob["reasons"]] == ["locked"]  # not "target ... out of reach"
    assert rob["margin"] is None and rob["margin_levels"] == []  # no margin: a smaller error locks them too
    s = rob["summary"]
    assert "every copy is locked, cannot move with its motors free: its joint axes miss the common centre" in s
    assert "a position tolerance cannot be judged on a rigid spherical loop" in s and "out of reach" not in s


def test_optimize_refuses_a_tolerance_no_copy_of_which_can_move(tmp_path):
    r = runner.invoke(app, ["optimize", str(SPHERICAL), "-o", str(tmp_path / "o.yaml")])
    assert r.exit_code == 2, r.output
    line = r.stderr.strip()
    at = SPHERICAL.read_text().splitlines().index("tolerance: {position: 0.25}") + 1
    assert f"{SPHERICAL}:{at}: tolerance: a copy built to this tolerance is locked" in line
    assert "remove the tolerance: block" in line and len(line.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_a_planar_design_keeps_its_certificate(optimized):
    """Position errors leave a planar loop's axes parallel: its copies move, none is locked."""
    mech, cfg = optimized
    cert = certify(mech, cfg)
    assert cert.locked == 0 and cert.rigid_loop == "planar" and cert.passed == 4


# --------------------------------------------------------------------------- item 18: a 3-RPR's fold
def solve_json(*args):
    r = runner.invoke(app, ["solve", str(RPR), "--json", *args])
    return r.exit_code, json.loads(r.stdout)


def test_the_3rpr_has_its_type_ii_singularity_at_yaw_minus_20_by_its_closed_form():
    J = joints_of(RPR)
    dets = {yaw: rpr_type2(J, 0, 0, yaw) for yaw in (-30, -20, -10, 0)}
    assert abs(dets[-20]) < 1e-9 * abs(dets[-10]) and dets[-30] * dets[-10] < 0 and dets[-10] * dets[0] > 0
    # the mirror poses: yaw −30 and yaw −10 need the same leg lengths
    assert np.allclose(rpr_ik(J, 0, 0, -30), rpr_ik(J, 0, 0, -10), atol=1e-9)


def test_a_backward_solve_across_the_fold_is_not_solved_and_says_where_its_motors_go():
    code, data = solve_json("--ee", "x=0,y=0,yaw=-30")
    assert code == 1 and data["ok"] is False
    J = joints_of(RPR)
    motors = np.array([data["motors"][f"leg_{k}"] for k in "abc"])
    assert np.allclose(motors, rpr_ik(J, 0, 0, -30), atol=1e-6)  # the backward path's pose itself is right
    branch = data["branch"]
    assert branch["reason"] == "crossed" and branch["motors_give"]["yaw"] == pytest.approx(-10, abs=1e-6)
    assert branch["limit"]["kind"] == "workspace_boundary" and branch["limit"]["singularity"] == "forward"
    assert "crossed a forward singularity" in data["message"] and "check calls the target out of reach" in data["message"]
    # feeding the motors back through FK from rest, independently: the mirror pose, yaw −10
    args = ",".join(f"leg_{k}={float(m)!r}" for k, m in zip("abc", motors))
    code, fk = solve_json("--motors", args)
    assert code == 0 and fk["end_effector"]["yaw"] == pytest.approx(-10, abs=1e-6)
    # and check calls that target out of reach too, for the same reason (its own judgement, reused)
    r = runner.invoke(app, ["check", str(RPR), "--json"])
    target = [s for s in json.loads(r.stdout)["samples"]
              if np.allclose([s["target"][k] for k in ("x", "y", "yaw")], [0, 0, -30], atol=1e-9)]
    assert len(target) == 1 and target[0]["reach"] == "out-of-reach"
    assert target[0]["limit"]["kind"] == branch["limit"]["kind"] == "workspace_boundary"


def test_a_backward_solve_ending_on_the_singularity_is_not_solved():
    code, data = solve_json("--ee", "x=0,y=0,yaw=-20")
    assert code == 1 and data["ok"] is False
    assert data["branch"]["reason"] == "singular" and data["branch"]["kind"] == "forward"
    assert data["branch"]["sigma_min"] < 1e-9 and "the pose found is a forward singularity" in data["message"]


@pytest.mark.parametrize("yaw", [-10, 25])
def test_a_backward_solve_on_the_rest_branch_is_still_solved_and_its_motors_give_it(yaw):
    code, data = solve_json("--ee", f"x=0,y=0,yaw={yaw}")
    assert code == 0 and data["ok"] is True and "branch" not in data
    J = joints_of(RPR)
    assert np.allclose([data["motors"][f"leg_{k}"] for k in "abc"], rpr_ik(J, 0, 0, yaw), atol=1e-6)


def test_trace_refuses_a_row_beyond_the_fold():
    mech = load_mechanism(RPR)
    am = design_thresholds(mech, resolve_config(mech)).alpha_minus
    yaw = lambda *deg: np.array([[0.0, 0.0, np.radians(d)] for d in deg])  # noqa: E731  (x = y = 0; SI)
    res = trace_path(mech, yaw(0, -30), am)
    assert res.failure == "fold" and res.done == 1
    ok = trace_path(mech, yaw(0, -10, 20), am)
    assert ok.ok


@pytest.mark.parametrize("name", ["five_bar", "finger", "planar_3rrr"])
def test_solve_ee_agrees_with_check_on_every_target(name):
    """The shipped initial designs whose boxes cross a fold of the FK (five-bar 1, finger 3, 3-RRR 9 targets
    that solve --ee used to call solved): a backward solve is ok exactly where check does not call the
    target out of reach."""
    from linkopt.analysis import evaluate_design, judge_backward
    from linkopt.analysis.reach import diagnose_reach
    from linkopt.kinematics import rest_state, solve_backward_path

    mech = load_mechanism(ROOT / "mechanisms" / f"{name}.yaml")
    ev = evaluate_design(mech, resolve_config(mech))
    verdicts = diagnose_reach(mech, ev).diagnoses
    assert any(d.reach == "out-of-reach" for d in verdicts)
    for b, d in zip(ev.targets, verdicts):
        path = solve_backward_path(mech, b, rest_state(mech), limits=True)
        solved = path.success and judge_backward(mech, b, path.x, ev.thresholds).ok
        assert solved == (d.reach != "out-of-reach"), (b * mech.ee_scales(), d.reach, d.limit)
