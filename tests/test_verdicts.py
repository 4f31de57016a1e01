"""Verdicts that say why (issue 13, item 4): `check` tells a *singularity-limited* target (a pose
meets it, only with f_sing above α−) from an *out-of-reach* one, and names what stopped the latter
(a motor at its range bound, the workspace boundary). Each verdict is confirmed by a closed form:
the wrist's per-leg IK, the five-bar's per-leg IK and its forward-singular curve
(tests/reference/parallel_closed_forms.py, five_bar_closed_form.py)."""

import dataclasses
import json
import re
from pathlib import Path

import five_bar_closed_form as fb
import numpy as np
import parallel_closed_forms as cf
import pytest
from typer.testing import CliRunner

from linkopt.analysis import CheckContext, Thresholds, design_thresholds, evaluate_design
from linkopt.analysis.reach import diagnose_reach
from linkopt.analysis.samples import REACH_TOL
from linkopt.analysis.terms import ReachabilityTerm
from linkopt.usecases import check_design
from linkopt.cli import app
from linkopt.io import check_document, load_mechanism, parse_mechanism, resolve_config

ROOT = Path(__file__).resolve().parent.parent
WRIST = ROOT / "tests" / "reference" / "agile_eye_45.yaml"  # the ideal agile eye at ±45°
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
GEOM = fb.load_geometry(FIVE_BAR)
MM = 1e-3


def five_bar_text(x=(-30, 30), y=(50, 110), motor_l=None):
    """The shipped five-bar with another target box (as tests/test_check.py builds it) and, optionally,
    motor_l's range narrowed to ``motor_l`` (deg)."""
    text = FIVE_BAR.read_text()
    text, n1 = re.subn(r"coordinate: x, range: \[[^\]]*\]", f"coordinate: x, range: [{x[0]}, {x[1]}]", text)
    text, n2 = re.subn(r"coordinate: y, range: \[[^\]]*\]", f"coordinate: y, range: [{y[0]}, {y[1]}]", text)
    n3 = 1
    if motor_l is not None:
        text, n3 = re.subn(r"(motor_l: .*\n\s*motor: \{range: )\[[^\]]*\]", rf"\g<1>[{motor_l[0]}, {motor_l[1]}]", text)
    assert n1 == n2 == n3 == 1
    return text


class Checked:
    def __init__(self, mech):
        self.mech = mech
        cfg = resolve_config(mech, None)
        self.th = design_thresholds(mech, cfg)
        self.ev = evaluate_design(mech, cfg, thresholds=self.th)
        self.reach = diagnose_reach(mech, self.ev)
        self.report = check_document(check_design(mech, cfg, evaluation=self.ev))
        self.verdict = " ".join(self.report["verdict"])

    def targets(self, reach):
        return [(self.ev.targets[i] * self.mech.ee_scales(), self.reach.diagnoses[i]) for i in self.reach.of(reach)]


@pytest.fixture(scope="module")
def wrist():
    return Checked(load_mechanism(WRIST))


@pytest.fixture(scope="module")
def beyond():
    return Checked(parse_mechanism(five_bar_text(y=(80, 120)), "beyond.yaml"))


@pytest.fixture(scope="module")
def narrow():
    return Checked(parse_mechanism(five_bar_text(x=(-20, 20), y=(75, 92), motor_l=(-150, 20)), "narrow.yaml"))


def test_wrist_targets_at_the_box_edges_are_singularity_limited(wrist):
    """The 8 targets the IK sample misses (4 corners, 4 mid-edges at roll, yaw = ±45°) are met by a pose
    with f_sing above α−: the per-leg closed form gives the same motors; none is out of reach."""
    lim = wrist.targets("singularity-limited")
    assert len(lim) == 8 and wrist.reach.count("out-of-reach") == 0
    assert len(lim) + wrist.reach.count("reached") == 27 == len(wrist.ev.ik)
    J = cf.joints_of(WRIST)
    for t, d in lim:
        assert np.allclose(np.abs(t[[0, 2]]), 45)
        assert d.limit == "singularity" and d.closest.f_bk <= REACH_TOL
        assert d.f_sing > wrist.th.alpha_minus
        ref = cf.wrist_ik(J, *t)
        assert ref is not None
        np.testing.assert_allclose(d.closest.a * wrist.mech.motor_scales(), ref, atol=1e-4)
    assert "8 of 27 targets singularity-limited" in wrist.verdict and "out of reach" not in wrist.verdict
    assert "reachable only with f_sing above α− 10.55: 10.73 to 13.99 at the target" in wrist.verdict


def test_singularity_limited_at_most_alpha_minus_at_the_target_is_said_so(wrist):
    """Judged by a larger α− (12), the mid-edge targets' poses (f_sing ≈ 10.7-11.1) are within it:
    the verdict says that only the path to them crosses α−."""
    ev = dataclasses.replace(wrist.ev, thresholds=Thresholds.from_alpha_minus(12.0, 1.4))
    ctx = CheckContext(wrist.mech, ev, None, {"reachability": wrist.reach})
    (line,) = [v for v in ReachabilityTerm().verdict(ctx) if "singularity-limited" in v]
    assert "reachable across f_sing above α− 12: 10.73 to 13.99 at the target, 4 of them at most α− there" in line


def test_wrist_json_and_exit_status(wrist, tmp_path):
    rep = wrist.report
    assert rep["reach"]["singularity_limited"] == 8 and rep["reach"]["out_of_reach"] == 0
    assert rep["reach"]["reached"] == 19 and rep["reach"]["seconds"] >= 0
    for s in rep["samples"]:
        assert s["reach"] in ("reached", "singularity-limited")
        assert (s["limit"] is None) == (s["reach"] == "reached") == s["reached"]
        if s["limit"] is not None:
            lim = s["limit"]
            assert lim["kind"] == "singularity" and lim["motors"] == [] and lim["joints"] == []
            assert lim["pose"]["f_sing"] > rep["alpha_minus"] and lim["pose"]["residual"] < 1e-3  # deg (f_BK ≤ REACH_TOL)
            assert set(lim["pose"]["end_effector"]) == {"roll", "pitch", "yaw"}
    # the CLI: JSON carries the same fields, and a design that cannot serve its box within α− fails (exit 1)
    res = CliRunner().invoke(app, ["check", str(WRIST), "--json"])
    assert res.exit_code == 1, res.output
    cli = json.loads(res.stdout)
    assert [s["reach"] for s in cli["samples"]] == [s["reach"] for s in rep["samples"]]
    assert cli["verdict"][0].startswith("8 of 27 targets singularity-limited")


def test_five_bar_beyond_the_workspace_is_out_of_reach_at_the_workspace_boundary(beyond):
    """Exactly the targets the closed form cannot reach are out of reach, stopped by the workspace
    boundary: at the closest pose one leg is stretched straight (a backward singularity)."""
    far = beyond.targets("out-of-reach")
    unreachable = [fb.backward(GEOM, *(t / MM)) is None for t in beyond.ev.targets]
    assert sorted(beyond.reach.of("out-of-reach")) == [i for i, u in enumerate(unreachable) if u]
    assert len(far) == 5 and beyond.reach.count("singularity-limited") == 0
    for t, d in far:
        assert d.limit == "workspace_boundary" and d.singularity == "bk" and d.motors == ()
        tip = d.closest.b / MM
        gap = min(abs(np.linalg.norm(tip - M) - (l1 + l2))
                  for M, l1, l2 in ((GEOM.M_l, GEOM.l1_l, GEOM.l2_l), (GEOM.M_r, GEOM.l1_r, GEOM.l2_r)))
        assert gap < 1e-4  # mm
    assert "5 of 9 targets out of reach: stopped by the workspace boundary (a backward singularity" in beyond.verdict
    lims = [s["limit"] for s in beyond.report["samples"] if s["reach"] == "out-of-reach"]
    assert all(x["kind"] == "workspace_boundary" and x["singularity"] == "backward" for x in lims)


def test_narrowed_motor_range_names_the_motor_and_its_bound(narrow):
    """motor_l limited to 20°: the targets at x = −20 mm need motor_l beyond it (closed form), the
    others within it; the verdict names motor_l and its bound."""
    ms = narrow.mech.motor_scales()
    need = [fb.backward(GEOM, *(t / MM))["motor_l"] for t in narrow.ev.targets]
    beyond_range = [i for i, m in enumerate(need) if m > 20]
    assert len(beyond_range) == 3 and sorted(narrow.reach.of("out-of-reach")) == beyond_range
    for t, d in narrow.targets("out-of-reach"):
        assert d.limit == "motor_range" and [h.name for h in d.motors] == ["motor_l"]
        assert d.motors[0].side == "upper" and d.closest.a[0] * ms[0] == pytest.approx(20)
    assert "3 of 9 targets out of reach: stopped by motor_l at its range bound 20° at (x=-20," in narrow.verdict
    lims = [s["limit"] for s in narrow.report["samples"] if s["reach"] == "out-of-reach"]
    assert all(x["kind"] == "motor_range" and x["motors"] == [{"name": "motor_l", "bound": "upper", "value": 20.0}]
               for x in lims)


def test_shipped_five_bar_splits_singularity_limited_from_beyond_the_forward_curve():
    """The shipped box: its bottom corners are met with f_sing above α− on the rest side of the
    forward-singular curve (closed form); (0, 50) lies across the curve, where the FK folds."""
    c = Checked(load_mechanism(FIVE_BAR))
    rest_side = np.sign(fb.forward_singularity_measure(GEOM, GEOM.T0, GEOM.E_l0, GEOM.E_r0))

    def side(p):
        bk = fb.backward(GEOM, *p)
        return np.sign(fb.forward_singularity_measure(GEOM, np.asarray(p, float), bk["elbow_l"], bk["elbow_r"]))

    lim = c.targets("singularity-limited")
    assert sorted(tuple(t) for t, _ in lim) == [(-30, 50), (30, 50)]
    assert all(side(t) == rest_side and d.f_sing > c.th.alpha_minus for t, d in lim)
    far = {tuple(t): d for t, d in c.targets("out-of-reach")}
    assert side((0, 50)) != rest_side and far[(0, 50)].limit == "workspace_boundary"
    assert far[(0, 50)].singularity == "fk"
    assert all(far[(x, 110)].singularity == "bk" and fb.backward(GEOM, x, 110) is None for x in (-30, 0, 30))
    assert "2 of 9 targets singularity-limited" in c.verdict and "4 of 9 targets out of reach" in c.verdict
    assert "a forward singularity (the FK folds" in c.verdict
