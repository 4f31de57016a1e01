"""Joint limits along paths (issue 13, the gaps after item 2): `solve` and `trace` stop where a path
crosses a passive joint's limit and say so, the box contour of the maps ends its rays there, and
`optimize` says how many targets its best design leaves unreached. The five-bar with elbow_l limited
to [-45°, 120°] (tests/test_joint_limits.py); every stop is confirmed by the closed form."""

import json
import re
from pathlib import Path

import numpy as np
import pytest
from test_joint_limits import LOWER, MM, elbow_angle, five_bar
from typer.testing import CliRunner

from linkopt.analysis import trace_path
from linkopt.cli import app
from linkopt.io import load_mechanism, parse_mechanism, resolve_config
from linkopt.kinematics import end_effector_values, joint_limit_values, rest_state, solve_backward_path
from linkopt.kinematics.limited import follow_within_limits
from linkopt.optimize import optimize_design
from linkopt.maps import trace_box

ROOT = Path(__file__).resolve().parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
OPTIMIZED = ROOT / "mechanisms" / "optimized" / "five_bar.yaml"
runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def mech():
    return parse_mechanism(five_bar(), "limited.yaml")


@pytest.fixture
def limited_file(tmp_path):
    f = tmp_path / "limited.yaml"
    f.write_text(five_bar())
    return f


# --------------------------------------------------------------------------- the paths (library)
def test_a_path_beyond_the_limit_stops_at_it(mech):
    s0 = rest_state(mech)
    v0, v1 = end_effector_values(mech, s0), np.array([-10.0, 55.0]) * MM
    assert elbow_angle(-10, 55) < LOWER - 20
    plain = solve_backward_path(mech, v1, s0)
    assert plain.success and np.degrees(joint_limit_values(mech, plain.x))[0] == pytest.approx(elbow_angle(-10, 55))
    res = solve_backward_path(mech, v1, s0, limits=True)
    assert not res.success and res.status == 3 and 0.3 < res.fraction < 0.9
    assert [(h.name, h.side, h.limit) for h in res.limits] == [("elbow_l", "lower", "range")]
    assert res.limits[0].value == pytest.approx(np.radians(LOWER)) and res.limits[0].reading < res.limits[0].value
    assert res.message == f"stopped by joint elbow_l at its limit -45° at {100 * res.fraction:.4g}% of the path"
    # the pose is on the line from rest, where the closed form puts the elbow at its limit
    b = end_effector_values(mech, res.x)
    assert b == pytest.approx(v0 + res.fraction * (v1 - v0), abs=1e-9)
    assert elbow_angle(*(b / MM)) == pytest.approx(LOWER, abs=1e-6)
    assert np.degrees(joint_limit_values(mech, res.x))[0] == pytest.approx(LOWER, abs=1e-6)


def test_a_limit_crossed_between_two_poses_inside_it_stops_the_path(mech):
    """(-30, 85) and (30, 50) mm are both inside the limit; the straight line between them is not."""
    a, b = np.array([-30.0, 85.0]), np.array([30.0, 50.0])
    assert elbow_angle(*a) > LOWER and elbow_angle(*b) > LOWER and elbow_angle(*(0.5 * (a + b))) < LOWER
    start = solve_backward_path(mech, a * MM, rest_state(mech), limits=True)
    assert start.success
    plain = solve_backward_path(mech, b * MM, start.x, a * MM)
    assert plain.success and joint_limit_values(mech, plain.x)[0] > np.radians(LOWER)  # the end alone is fine
    res = solve_backward_path(mech, b * MM, start.x, a * MM, limits=True)
    assert res.status == 3 and res.limits[0].name == "elbow_l" and 0 < res.fraction < 0.5
    stop = end_effector_values(mech, res.x) / MM
    assert stop == pytest.approx(a + res.fraction * (b - a), abs=1e-6)
    assert elbow_angle(*stop) == pytest.approx(LOWER, abs=1e-6)
    # the line up to just before the stop is inside the limit, just after it is not
    assert elbow_angle(*(a + 0.99 * res.fraction * (b - a))) > LOWER > elbow_angle(*(a + 1.01 * res.fraction * (b - a)))


def test_paths_inside_the_limits_and_mechanisms_without_limits_are_unchanged(mech):
    s0 = rest_state(mech)
    target = np.array([0.0, 90.0]) * MM
    plain, lim = solve_backward_path(mech, target, s0), solve_backward_path(mech, target, s0, limits=True)
    assert lim.success and lim.status == 0 and lim.limits == () and lim.fraction == 1.0
    assert np.allclose(lim.x.positions, plain.x.positions, atol=1e-12)
    free = load_mechanism(FIVE_BAR)
    s0 = rest_state(free)
    for tgt in ([-10.0, 55.0], [0.0, 150.0]):  # solved; out of reach
        a = solve_backward_path(free, np.array(tgt) * MM, s0)
        b = follow_within_limits(free, "bk", np.array(tgt) * MM, s0, None)
        assert (a.success, a.fraction, a.steps, a.message) == (b.success, b.fraction, b.steps, b.message)
        assert np.array_equal(a.x.positions, b.x.positions)


def test_a_ball_joints_cone_stops_a_path_at_its_tilt_and_a_start_beyond_stops_at_once():
    """Stewart top_0 with a 12° cone: the path to a pose tilting it further stops where it tilts 12°."""
    old = "top_0: {type: spherical, bodies: [upper_0, platform], at: [42.426406871, -42.426406871, 150]}"
    text = (ROOT / "mechanisms" / "stewart.yaml").read_text()
    st = parse_mechanism(text.replace(old, old[:-1] + ", cone: 12}"), "st.yaml")
    s0 = rest_state(st)
    b0 = end_effector_values(st, s0)
    b1 = b0 + np.array([0, 0, 0, 0.3, 0, 0])
    assert solve_backward_path(st, b1, s0).success
    res = solve_backward_path(st, b1, s0, limits=True)
    assert res.status == 3 and [(h.name, h.limit, h.side) for h in res.limits] == [("top_0", "cone", "upper")]
    assert res.message.startswith("stopped by joint top_0 at its cone 12° at ") and 0 < res.fraction < 1
    assert np.degrees(joint_limit_values(st, res.x)) == pytest.approx([12.0], abs=1e-6)
    assert end_effector_values(st, res.x) == pytest.approx(b0 + res.fraction * (b1 - b0), abs=1e-9)
    beyond = solve_backward_path(st, b1, s0).x  # a start beyond the cone: stopped there, nothing followed
    again = follow_within_limits(st, "bk", b0, beyond, b1)
    assert again.status == 3 and again.fraction == 0.0 and again.steps == 0 and again.x is beyond


# --------------------------------------------------------------------------- linkopt solve
def test_solve_beyond_a_limit_is_not_solved_and_names_the_joint(limited_file):
    r = run("solve", limited_file, "--ee", "x=-10,y=55", "--json")
    assert r.exit_code == 1, r.output
    data = json.loads(r.stdout)
    assert data["ok"] is False and 0 < data["fraction"] < 1
    assert data["message"].startswith("stopped by joint elbow_l at its limit -45° at ")
    assert data["limit"] == {"kind": "joint_limit", "joints": [
        {"name": "elbow_l", "limit": "range", "angle": 0, "bound": "lower", "value": pytest.approx(LOWER)}]}
    assert elbow_angle(data["end_effector"]["x"], data["end_effector"]["y"]) == pytest.approx(LOWER, abs=1e-6)
    text = run("solve", limited_file, "--ee", "x=-10,y=55")
    assert text.exit_code == 1
    assert "not solved: stopped by joint elbow_l at its limit -45° at" in text.stdout
    assert "on the way to x=-10, y=55 (the pose shown is the one at the limit)" in text.stdout
    fk = run("solve", limited_file, "--motors", "motor_l=60", "--json")  # FK: motors in range, elbow beyond
    assert fk.exit_code == 1, fk.output
    fk = json.loads(fk.stdout)
    assert fk["limit"]["joints"][0]["name"] == "elbow_l" and fk["target"] == pytest.approx({"motor_l": 60.0, "motor_r": 0.0})
    assert elbow_angle(fk["end_effector"]["x"], fk["end_effector"]["y"]) == pytest.approx(LOWER, abs=1e-6)
    ok = run("solve", limited_file, "--ee", "x=0,y=90", "--json")
    assert ok.exit_code == 0 and "limit" not in json.loads(ok.stdout)


# --------------------------------------------------------------------------- linkopt trace
def test_trace_refuses_the_row_whose_path_crosses_a_limit(tmp_path, limited_file):
    rows = [(0, 100), (0, 90), (-5, 80), (-10, 70), (-10, 60)]
    csv = tmp_path / "line.csv"
    csv.write_text("t,x,y\n" + "".join(f"{i},{x},{y}\n" for i, (x, y) in enumerate(rows)))
    need = [elbow_angle(x, y) for x, y in rows]
    assert all(n > LOWER for n in need[:3]) and need[3] < LOWER
    r = run("trace", limited_file, "--ee", csv, "--partial")
    assert r.exit_code == 1
    msg = r.stderr.strip()
    assert len(msg.splitlines()) == 1 and "row 4 (" in msg and "line.csv:5, t=3)" in msg, msg
    assert "lies beyond a joint limit: the path from the previous row is stopped by joint elbow_l at its limit -45°" \
        in msg and "(joints.elbow_l.range;" in msg and "the rows before it went through" in msg
    assert len(r.stdout.splitlines()) == 1 + 3  # --partial: the header and the rows before it


def test_trace_path_stops_where_a_limit_is_passed_between_two_rows(mech):
    rows = np.array([[-30.0, 85.0], [30.0, 50.0]])  # both inside the limit, the line between them is not
    res = trace_path(mech, rows * MM, 1e9)
    assert res.failure == "joint_limit" and res.done == 1 and [h.name for h in res.joints] == ["elbow_l"]
    assert 0 < res.fraction < 0.5 and res.message.startswith("stopped by joint elbow_l at its limit -45°")
    assert np.isfinite(res.outputs[0]).all() and np.isnan(res.outputs[1]).all()
    assert trace_path(mech, rows * MM, 1e9, joint_limits=False).ok  # the limits ignored: it goes through
    assert trace_path(load_mechanism(FIVE_BAR), rows * MM, 1e9).ok  # no limit: it goes through


# --------------------------------------------------------------------------- the box contour
def test_the_box_contour_stops_its_rays_at_the_limit():
    lim = trace_box(parse_mechanism(five_bar(x=(-25, 25), y=(55, 95)), "dense.yaml"), None, n_points=64)
    need = np.array([elbow_angle(*(p / MM)) for p in lim.box])
    assert np.abs(need - LOWER).min() > 0.4 and (need < LOWER).sum() > 10
    assert np.array_equal(lim.at_limit, need < LOWER) and np.array_equal(lim.reached, need >= LOWER)
    got = np.array([elbow_angle(*(p / MM)) for p in lim.end_effector[lim.at_limit]])
    assert got == pytest.approx(np.full(len(got), LOWER), abs=1e-6)
    free = trace_box(parse_mechanism(five_bar(None, x=(-25, 25), y=(55, 95)), "free.yaml"), None, n_points=64)
    assert free.reached.all() and not free.at_limit.any()


# --------------------------------------------------------------------------- optimize's progress
def _tiny(tmp_path, src, certify=True):
    """``src`` in tmp_path (without its tolerance unless ``certify``) and one iteration of 2 particles on 2² targets."""
    text = src.read_text()
    (tmp_path / "design.yaml").write_text(text if certify else re.sub(r"(?m)^tolerance:.*$", "", text))
    (tmp_path / "tiny.yaml").write_text("sampling: {per_dimension: 2}\n"
                                        "optimizer: {particles: 2, iterations: 1, seed: 3, workers: 1}\n")
    return tmp_path / "design.yaml", tmp_path / "tiny.yaml"


def test_optimize_lines_count_the_unreached_targets_of_the_best_design(tmp_path):
    file, cfg = _tiny(tmp_path, FIVE_BAR)  # the initial five-bar misses the top corners of its box
    r = run("optimize", file, "-c", cfg, "--json", "--verbose")
    assert r.exit_code == 1, r.output
    line = next(ln for ln in r.stderr.splitlines() if ln.startswith("iteration 1/1"))
    assert line.startswith("iteration 1/1: best fails: 2/4 targets unreached, objective "), line
    good_dir = tmp_path / "good"
    good_dir.mkdir()
    file, cfg = _tiny(good_dir, OPTIMIZED, certify=False)  # reaches every target and passes
    r = run("optimize", file, "-c", cfg, "--json", "--verbose")
    line = next(ln for ln in r.stderr.splitlines() if ln.startswith("iteration 1/1"))
    assert r.exit_code == 0 and "unreached" not in line and "best passes, objective" in line, line


def test_the_callback_info_carries_the_best_designs_unreached_count(tmp_path):
    mech = load_mechanism(FIVE_BAR)
    cfg = {"sampling": {"per_dimension": 2}, "optimizer": {"particles": 2, "iterations": 2, "seed": 3, "workers": 1}}
    seen = []
    res = optimize_design(mech, resolve_config(mech, None, cfg), workers=1, callback=seen.append)
    assert [i["targets"] for i in seen] == [4, 4]
    assert [i["best_unreached"] for i in seen] == [row["best_unreached"] for row in res.history]
    assert seen[-1]["best_unreached"] == res.best["unreached"] == 2
