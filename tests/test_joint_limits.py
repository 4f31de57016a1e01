"""Joint limits on passive joints (issue 13, item 2): the format (`range`, `ranges`, `cone`), its
pointed errors and round trip, the readings and margins (`joint_limit_margins`), and feasibility:
the samplers and `check` (a target needing a joint beyond its limit is out of reach, stopped by
that joint), the dense sweep (such a cell is unreachable) and the maps (hatched). Confirmed by the
five-bar's closed form (tests/reference/five_bar_closed_form.py) and, for a ball joint's cone, by
the angle between the shank axes computed from the bodies' quaternions."""

import re
from pathlib import Path

import five_bar_closed_form as fb
import numpy as np
import pytest
from typer.testing import CliRunner

from linkopt.analysis import dense_check, design_thresholds, evaluate_design
from linkopt.analysis.samples import FKContinuation
from linkopt.analysis.reach import diagnose_reach
from linkopt.cli import app
from linkopt.errors import MechanismError
from linkopt.io import check_document, dump_mechanism, info_report, load_mechanism, parse_mechanism, resolve_config
from linkopt.usecases import check_design
from linkopt.kinematics import (
    Continuation,
    end_effector_values,
    joint_limit_margins,
    joint_limit_values,
    rest_state,
    solve_backward_path,
)
from linkopt.model import quat_to_matrix
from linkopt.maps import ee_map
from linkopt.viz import beyond_limits

ROOT = Path(__file__).resolve().parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
STEWART = ROOT / "mechanisms" / "stewart.yaml"
GEOM = fb.load_geometry(FIVE_BAR)
MM = 1e-3
ELBOW = "elbow_l: {type: revolute, bodies: [crank_l, rod_l], at: [-40, 60, 0], axis: [0, 0, 1]}"
LOWER = -45.0  # elbow_l's lower limit (deg) in the limited five-bar


def five_bar(limit: str | None = "range: [-45, 120]", x=(-20, 20), y=(60, 92)) -> str:
    text = FIVE_BAR.read_text()
    text = re.sub(r"coordinate: x, range: \[[^\]]*\]", f"coordinate: x, range: [{x[0]}, {x[1]}]", text)
    text = re.sub(r"coordinate: y, range: \[[^\]]*\]", f"coordinate: y, range: [{y[0]}, {y[1]}]", text)
    assert ELBOW in text
    return text if limit is None else text.replace(ELBOW, ELBOW[:-1] + f", {limit}}}")


def elbow_angle(x_mm, y_mm) -> float:
    """elbow_l's angle (deg) at tip (x, y) by the closed form: the rod's rotation minus the crank's."""
    r = fb.backward(GEOM, x_mm, y_mm)
    if r is None:
        return np.nan
    T, E = np.array([x_mm, y_mm]), r["elbow_l"]
    rod = np.degrees(np.arctan2(*(T - E)[::-1]) - np.arctan2(*(GEOM.T0 - GEOM.E_l0)[::-1]))
    return float((rod - r["motor_l"] + 180) % 360 - 180)


# --------------------------------------------------------------------------- format
@pytest.mark.parametrize("limit, message", [
    ("range: [30, -10]", "elbow_l.range: expected lo < hi, got [30, -10]"),
    ("range: [10, 120]", "elbow_l.range: the rest pose (0) must be inside the range, got [10, 120]"),
    ("range: [-200, 90]", "elbow_l.range: expected an angle range within [-180, 180] deg"),
    ("ranges: [[-10, 10]]", "elbow_l.ranges: ranges is for cylindrical or universal joints; a revolute joint is "
                            "limited by range"),
    ("cone: 30", "cone is for spherical joints; a revolute joint is limited by range"),
])
def test_loader_refuses_bad_limits_with_file_line_and_path(limit, message):
    with pytest.raises(MechanismError) as e:
        parse_mechanism(five_bar(limit), "lim.yaml")
    text = str(e.value)
    assert re.match(r"lim\.yaml:\d+: joints\.elbow_l", text), text
    assert message.split(": ", 1)[-1] in text, text


@pytest.mark.parametrize("edit, message", [
    (("top_0: {type: spherical, bodies: [upper_0, platform], at: [42.426406871, -42.426406871, 150]}", "cone: 0"),
     "joints.top_0.cone: expected a cone half-angle in (0, 180) deg, got 0"),
    (("top_0: {type: spherical, bodies: [upper_0, platform], at: [42.426406871, -42.426406871, 150]}", "cone: 180"),
     "joints.top_0.cone: expected a cone half-angle in (0, 180) deg, got 180"),
    (("leg_0: {type: prismatic, bodies: [lower_0, upper_0], at: [69.50949475, -34.154155691, 75], axis: "
      "[-0.337828748, -0.103186323, 0.935534243], motor: {range: [-45, 45]}}", "range: [-5, 5]"),
     "joints.leg_0.range: a motor joint is limited by its motor's range"),
    (("base_0: {type: universal, bodies: [ground, lower_0], at: [96.592582629, -25.88190451, 0], axes: "
      "[[0.292117224, -0.956382522, 0], [0.894728598, 0.273285666, 0.353236012]]}", "ranges: [[-5, 5]]"),
     "joints.base_0.ranges: expected 2 ranges [[lo0, hi0], [lo1, hi1]] (null: no limit)"),
])
def test_loader_refuses_bad_cones_motor_limits_and_range_counts(edit, message):
    old, key = edit
    text = STEWART.read_text()
    assert old in text
    with pytest.raises(MechanismError) as e:
        parse_mechanism(text.replace(old, old[:-1] + f", {key}}}"), "st.yaml")
    assert re.match(r"st\.yaml:\d+: ", str(e.value)) and message in str(e.value), str(e.value)


def test_limit_on_a_fixed_joint_is_refused_and_the_cli_exits_2(tmp_path):
    text = five_bar(None).replace(ELBOW, ELBOW.replace("revolute", "fixed").replace(", axis: [0, 0, 1]", "")[:-1]
                                  + ", range: [-10, 10]}")
    with pytest.raises(MechanismError, match=r"joints\.elbow_l\.range: range is for revolute or prismatic joints; "
                                             r"a fixed joint has no motion to limit"):
        parse_mechanism(text, "fixed.yaml")
    f = tmp_path / "bad.yaml"
    f.write_text(five_bar("range: [5, -5]"))
    res = CliRunner().invoke(app, ["info", str(f)])
    assert res.exit_code == 2 and "joints.elbow_l.range: expected lo < hi" in res.output


def test_limits_round_trip_through_the_writer():
    text = STEWART.read_text()
    edits = {"top_0: {type: spherical, bodies: [upper_0, platform], at: [42.426406871, -42.426406871, 150]}":
             "cone: 25",
             "base_1: {type: universal, bodies: [ground, lower_1], at: [96.592582629, 25.88190451, 0], axes: "
             "[[-0.292117224, -0.956382522, 0], [0.894728598, -0.273285666, 0.353236012]]}": "ranges: [null, [-30, 40]]"}
    for old, key in edits.items():
        assert old in text
        text = text.replace(old, old[:-1] + f", {key}}}")
    m1 = parse_mechanism(text, "st.yaml")
    m2 = parse_mechanism(dump_mechanism(m1), "again.yaml")
    lims = [(i, lim.kind, lim.angle, lim.lower, lim.upper, lim.is_length) for i, lim in m1.joint_limits]
    assert lims == [(i, lim.kind, lim.angle, lim.lower, lim.upper, lim.is_length) for i, lim in m2.joint_limits]
    assert [(m1.joints[i].name, k) for i, k, *_ in lims] == [("top_0", "cone"), ("base_1", "range")]
    assert lims[0][4] == pytest.approx(np.radians(25)) and lims[1][2:5] == (1, pytest.approx(np.radians(-30)),
                                                                              pytest.approx(np.radians(40)))
    m3 = parse_mechanism(dump_mechanism(parse_mechanism(five_bar(), "f.yaml")), "f2.yaml")
    assert m3.joint_limits[0][1].lower == pytest.approx(np.radians(LOWER))


# --------------------------------------------------------------------------- readings
def test_cone_reading_is_the_tilt_of_the_shank_axis_and_ignores_the_spin():
    """Stewart top_0 (a2 = world z, default axes) with a 12° cone: at BK poses, the reading equals
    ∠(R_upper0 z, R_platform z) from the bodies' quaternions; a pose with a larger tilt is a wall."""
    text = STEWART.read_text()
    old = "top_0: {type: spherical, bodies: [upper_0, platform], at: [42.426406871, -42.426406871, 150]}"
    mech = parse_mechanism(text.replace(old, old[:-1] + ", cone: 12}"), "st.yaml")
    s0 = rest_state(mech)
    b0 = end_effector_values(mech, s0)
    up, pl = mech.bodies.index("upper_0"), mech.bodies.index("platform")
    tilts = []
    for db in ([0, 0, 0, 0, 0, 0], [0.02, 0, 0, 0, 0, 0.2], [0, 0.01, 0.01, 0.15, -0.1, 0.2], [0, 0, 0, 0.3, 0, 0]):
        path = solve_backward_path(mech, b0 + np.array(db), s0)
        assert path.success
        s = path.x
        za = quat_to_matrix(s.quaternions[up])[:, 2]
        zb = quat_to_matrix(s.quaternions[pl])[:, 2]
        tilt = float(np.arccos(np.clip(za @ zb, -1, 1)))
        assert joint_limit_values(mech, s) == pytest.approx([tilt], abs=1e-9)
        assert joint_limit_margins(mech, s) == pytest.approx([np.radians(12) - tilt], abs=1e-9)
        tilts.append(tilt)
        got = Continuation(mech, "bk", b0, s0, limits=True).solve(b0 + np.array(db))
        assert (got is not None) == (tilt <= np.radians(12))
    assert tilts[0] == pytest.approx(0, abs=1e-7) and tilts[-1] > np.radians(12) > tilts[1]


def test_no_limits_cost_nothing():
    """The shipped five-bar has no limits: the samplers' continuation checks nothing, margins are empty."""
    mech = load_mechanism(FIVE_BAR)
    assert mech.joint_limits == () and joint_limit_margins(mech, rest_state(mech)).shape == (0,)
    assert not FKContinuation(mech, np.zeros(2), rest_state(mech)).limited
    assert FKContinuation(parse_mechanism(five_bar(), "f.yaml"), np.zeros(2),
                          rest_state(parse_mechanism(five_bar(), "f.yaml"))).limited


# --------------------------------------------------------------------------- feasibility
class Checked:
    def __init__(self, mech):
        self.mech = mech
        cfg = resolve_config(mech, None)
        self.ev = evaluate_design(mech, cfg, thresholds=design_thresholds(mech, cfg))
        self.reach = diagnose_reach(mech, self.ev)
        self.report = check_document(check_design(mech, cfg, evaluation=self.ev))
        self.verdict = " ".join(self.report["verdict"])


@pytest.fixture(scope="module")
def limited():
    return Checked(parse_mechanism(five_bar(), "limited.yaml"))


@pytest.fixture(scope="module")
def free():
    return Checked(parse_mechanism(five_bar(None), "free.yaml"))


def test_check_names_the_elbow_where_the_closed_form_needs_it_beyond_its_range(limited, free):
    need = [elbow_angle(*(t / MM)) for t in limited.ev.targets]
    beyond = [i for i, e in enumerate(need) if e < LOWER]
    assert len(beyond) == 3 and all(abs(e - LOWER) > 3 for e in need)
    assert sorted(limited.reach.of("out-of-reach")) == beyond
    for i in beyond:
        d = limited.reach.diagnoses[i]
        assert d.limit == "joint_limit" and [(h.name, h.side) for h in d.joints] == [("elbow_l", "lower")]
        assert joint_limit_values(limited.mech, d.closest.state)[0] == pytest.approx(np.radians(LOWER), abs=1e-3)
        sample = limited.report["samples"][i]
        assert sample["limit"]["kind"] == "joint_limit"
        assert sample["limit"]["joints"] == [{"name": "elbow_l", "limit": "range", "angle": 0, "bound": "lower",
                                              "value": pytest.approx(LOWER)}]
    assert "3 of 9 targets out of reach: stopped by joint elbow_l at its limit -45° at" in limited.verdict
    # the other targets: as without the limit, and every pose of theirs within it
    for i in set(range(9)) - set(beyond):
        assert limited.reach.diagnoses[i].reach == free.reach.diagnoses[i].reach != "out-of-reach"
        assert joint_limit_margins(limited.mech, limited.ev.ik[i].state)[0] >= 0
    # no sample, IK or adversarial, goes beyond the limit
    for s in (*limited.ev.ik, *limited.ev.adversarial):
        assert joint_limit_margins(limited.mech, s.state)[0] >= -1e-10
    assert free.reach.count("out-of-reach") == 0


@pytest.fixture(scope="module")
def box_mech():
    return parse_mechanism(five_bar(x=(-25, 25), y=(55, 95)), "dense.yaml")


def test_dense_sweep_counts_cells_beyond_the_limit_as_unreachable(box_mech):
    d = dense_check(box_mech, 1e9, 7)
    need = np.array([elbow_angle(*(p / MM)) for p in d.sweep.points])
    near = np.abs(need - LOWER) < 0.5
    assert not near.any() and np.isfinite(need).all()
    assert np.array_equal(~d.sweep.reached, need < LOWER) and d.unreachable == int((need < LOWER).sum()) > 0
    free = dense_check(parse_mechanism(five_bar(None, x=(-25, 25), y=(55, 95)), "free.yaml"), 1e9, 7)
    assert free.unreachable == 0


def test_maps_hatch_cells_beyond_the_limit(box_mech):
    r = ee_map(box_mech, (13, 11), margin=0.0)
    motors, joints = beyond_limits(r)
    ys, xs = np.meshgrid(r.y, r.x, indexing="ij")
    need = np.vectorize(elbow_angle)(xs / MM, ys / MM)
    clear = r.feasible & (np.abs(need - LOWER) > 0.5)
    assert joints.any() and not motors.any()
    assert np.array_equal(joints[clear], (need < LOWER)[clear])


def test_info_lists_the_limits_as_in_the_file():
    mech = parse_mechanism(five_bar(), "limited.yaml")
    joints = {j["name"]: j for j in info_report(mech, resolve_config(mech, None))["joints"]}
    assert joints["elbow_l"]["range"] == [pytest.approx(-45), pytest.approx(120)]
    assert all(k not in joints["tip"] for k in ("range", "ranges", "cone"))
