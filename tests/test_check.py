"""`evaluate_design`, `dense_check` and `linkopt check` against known truth.

Five-bar: the closed form (tests/reference/five_bar_closed_form.py) says, for any tip
position, whether it is reachable (both legs on their rest backward branch) and on which
side of the forward-singular curve it lies; the target boxes below are the shipped one
(its bottom edge y = 50 mm lies below the curve, y ≈ 57.7 mm at x = 0; its top edge is out
of reach), one partly beyond the workspace, one well inside the safe region.
Neck: a box reaching past the workspace (pitch down to −70°), and a safe one (pitch ±25°, roll ±20°).
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

HERE = Path(__file__).resolve().parent

import five_bar_closed_form as cf  # noqa: E402

from linkopt.analysis import (  # noqa: E402
    dense_check,  # noqa: E402
    design_thresholds,
    evaluate_design,
)
from linkopt.cli import app  # noqa: E402
from linkopt.io import (  # noqa: E402
    check_document,  # noqa: E402
    load_mechanism,
    parse_mechanism,
    resolve_config,
)
from linkopt.analysis.samples import REACH_TOL  # noqa: E402
from linkopt.analysis.terms import locate_singularities  # noqa: E402
from linkopt.usecases import check_design  # noqa: E402

ROOT = HERE.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
NECK = ROOT / "mechanisms" / "neck_2dof.yaml"
MM = 1e-3
DENSE = 20  # cells per variable of the dense checks here
GEOM = cf.load_geometry(FIVE_BAR)
CURVE = cf.forward_singular_points(GEOM, (-60, 60), (20, 130), n_lines=241)  # mm
REST_SIDE = np.sign(cf.forward_singularity_measure(GEOM, GEOM.T0, GEOM.E_l0, GEOM.E_r0))
runner = CliRunner()


def five_bar_text(x=(-30, 30), y=(50, 110), extra=""):
    text = FIVE_BAR.read_text()
    text, n1 = re.subn(r"coordinate: x, range: \[[^\]]*\]", f"coordinate: x, range: [{x[0]}, {x[1]}]", text)
    text, n2 = re.subn(r"coordinate: y, range: \[[^\]]*\]", f"coordinate: y, range: [{y[0]}, {y[1]}]", text)
    assert n1 == n2 == 1
    return text + extra


def neck_text(pitch, roll):
    text = NECK.read_text()
    text, n1 = re.subn(r"pitch: \{joint: neck, angle: 0, range: \[[^\]]*\]\}",
                       f"pitch: {{joint: neck, angle: 0, range: [{pitch[0]}, {pitch[1]}]}}", text)
    text, n2 = re.subn(r"roll:  \{joint: neck, angle: 1, range: \[[^\]]*\]\}",
                       f"roll:  {{joint: neck, angle: 1, range: [{roll[0]}, {roll[1]}]}}", text)
    assert n1 == n2 == 1
    return text


def cf_reachable(p_mm) -> bool:
    return cf.backward(GEOM, float(p_mm[0]), float(p_mm[1])) is not None


def cf_side(p_mm) -> float:
    bk = cf.backward(GEOM, float(p_mm[0]), float(p_mm[1]))
    return np.sign(cf.forward_singularity_measure(GEOM, np.asarray(p_mm, float), bk["elbow_l"], bk["elbow_r"]))


def dist_to_curve(p_mm) -> float:
    return float(np.min(np.linalg.norm(CURVE - np.asarray(p_mm)[:2], axis=1)))


def clear_of(p_mm, h, prop) -> bool:
    """``prop`` is the same at p and at its 8 neighbours h away (the cell is not at a border)."""
    here = prop(p_mm)
    return all(prop(np.asarray(p_mm) + h * np.array([i, j])) == here for i in (-1, 0, 1) for j in (-1, 0, 1))


class Case:
    def __init__(self, text, name, dense=DENSE):
        self.mech = parse_mechanism(text, name)
        self.cfg = resolve_config(self.mech, None)
        self.th = design_thresholds(self.mech, self.cfg)
        self.ev = evaluate_design(self.mech, self.cfg, thresholds=self.th)
        self.dense = dense_check(self.mech, self.th.alpha_minus, dense) if dense else None
        self.report = check_document(check_design(self.mech, self.cfg, dense=self.dense, evaluation=self.ev))


@pytest.fixture(scope="module")
def crossing():
    return Case(five_bar_text(), "crossing.yaml")


@pytest.fixture(scope="module")
def beyond():
    return Case(five_bar_text(y=(80, 120)), "beyond.yaml")


@pytest.fixture(scope="module")
def safe():
    return Case(five_bar_text(x=(-20, 20), y=(75, 92)), "safe.yaml")


# --------------------------------------------------------------------------- five-bar, sparse samples
def test_crossing_box_fails_with_adversarial_samples_at_the_forward_curve():
    """With α− at the paper's largest factor (4 × f_sing at rest) the adversarial samples, which
    settle where f_sing = α_t, come within a few percent of the box from the singular curve."""
    case = Case(five_bar_text(extra="config: {sampling: {alpha_factor: 4}}\n"), "crossing4.yaml", dense=None)
    ev = case.ev
    assert not ev.passes and ev.parts["singularity"] > 0
    forward = [s for s in ev.adversarial if s.f_sing_culled > 0 and s.measure.kind == "fk"]
    assert len(forward) >= 4
    diag = float(np.hypot(60.0, 60.0))
    nearest = min(dist_to_curve(s.b / MM) for s in forward)
    assert nearest < 0.05 * diag
    for s in forward:  # flagged forward: σ_min FK is the small one, f_sing near α_t
        assert s.measure.sigma_min_fk < s.measure.sigma_min_bk
        assert s.measure.f_sing == pytest.approx(case.th.alpha_t, rel=0.05)
        assert dist_to_curve(s.b / MM) < 0.06 * diag
        assert cf_side(s.b / MM) == REST_SIDE  # found from the rest side, not crossed
    assert any("forward singularity" in line for line in case.report["verdict"])


def test_crossing_box_default_thresholds(crossing):
    ev = crossing.ev
    assert not ev.passes
    assert ev.parts["singularity"] > 0 and ev.parts["reachability"] > 0
    for t, ik, adv in zip(ev.targets, ev.ik, ev.adversarial):
        if adv.f_sing_culled > 0 and adv.measure.kind == "fk":
            # the adversarial sample moved towards the singularity, inside the box, on the rest side
            assert dist_to_curve(adv.b / MM) < dist_to_curve(ik.b / MM) or dist_to_curve(ik.b / MM) < 1.0
            assert dist_to_curve(adv.b / MM) < 0.1 * np.hypot(60, 60)
            assert cf_side(adv.b / MM) == REST_SIDE
    # the top edge (y = 110) is out of reach; targets below or near the curve are blocked by it;
    # those well clear of both are reached
    for t, ik in zip(ev.targets, ev.ik):
        p = t / MM
        if not cf_reachable(p) or cf_side(p) != REST_SIDE:
            assert ik.f_bk > 1e-6
        elif dist_to_curve(p) > 15.0 and clear_of(p, 10.0, cf_reachable):
            assert ik.f_bk <= REACH_TOL
    assert sum(ik.f_bk <= REACH_TOL for ik in ev.ik) == 3  # (−30, 80), (0, 80), (30, 80)


def test_located_forward_singularity_is_on_the_closed_form_curve(crossing):
    """From the worst forward-flagged adversarial sample (default α−, some 7 mm off the curve),
    locate_singularity walks by BK onto the curve: the closed form's forward-singularity measure
    vanishes there (to 1e-6 of its value at the sample) and the point is on the sampled curve."""
    pts = locate_singularities(crossing.mech, crossing.ev)
    fwd = [p for p in pts if p.kind == "fk"]
    assert len(fwd) == 1 and fwd[0].success and fwd[0].nit <= 10
    worst = max((a for a in crossing.ev.adversarial if a.f_sing_culled > 0 and a.measure.kind == "fk"),
                key=lambda a: a.measure.f_sing)

    def cf_measure(p_mm):
        bk = cf.backward(GEOM, float(p_mm[0]), float(p_mm[1]))
        return cf.forward_singularity_measure(GEOM, np.asarray(p_mm, float), bk["elbow_l"], bk["elbow_r"])

    p = fwd[0].b / MM
    assert abs(cf_measure(p)) < 1e-6 * abs(cf_measure(worst.b / MM))
    assert dist_to_curve(p) < 0.01 * np.hypot(60, 60)  # the sampled curve's own spacing is ~1 mm
    assert dist_to_curve(worst.b / MM) > dist_to_curve(p)
    assert np.all(p >= [-30 - 1e-9, 50 - 1e-9]) and np.all(p <= [30 + 1e-9, 110 + 1e-9])
    # and check reports it, in the verdict and the JSON
    rep = check_document(check_design(crossing.mech, crossing.cfg, evaluation=crossing.ev))
    assert any("singular at" in line and "forward" in line for line in rep["verdict"])
    sp = [q for q in rep["singular_points"] if q["kind"] == "forward"][0]
    assert sp["located"] and sp["end_effector"]["x"] == pytest.approx(p[0])


def test_locate_backward_singularity_and_a_box_edge(crossing):
    """Five-bar, backward (a leg stretched straight, at the workspace's edge): located in motor
    space, σ_min BK falls by 1e-6 while σ_min FK stays. Neck: the forward singularity lies beyond
    the box's corner, so the search stops there, not located, with σ_min FK lower than at the sample."""
    from linkopt.kinematics import evaluate, layout
    from linkopt.solvers import sigma_min

    bwd = [p for p in locate_singularities(crossing.mech, crossing.ev) if p.kind == "bk"]
    assert len(bwd) == 1 and bwd[0].success, bwd[0].message
    p = bwd[0]
    assert sigma_min(evaluate(layout(crossing.mech, "bk"), p.state, None)[1]) <= 1e-6 * p.sigma_start
    assert sigma_min(evaluate(layout(crossing.mech, "fk"), p.state, None)[1]) > 1e-2
    # the closed form agrees: one leg is stretched straight (or folded) there
    gap = min(abs(np.linalg.norm(p.b / MM - M) - ln)
              for M, l1, l2 in ((GEOM.M_l, GEOM.l1_l, GEOM.l2_l), (GEOM.M_r, GEOM.l1_r, GEOM.l2_r))
              for ln in (l1 + l2, abs(l1 - l2)))
    assert gap < 1e-6

    neck = Case(neck_text((-20, 45), (-20, 20)), "neck.yaml", dense=None)
    (q,) = locate_singularities(neck.mech, neck.ev)
    assert q.kind == "fk" and not q.success and q.sigma < q.sigma_start
    # a box corner: the neck is mirror-symmetric in roll, so samples at (45, ±20) tie to ~1e-11 in f_sing
    # and rounding picks the worst of the two
    assert np.allclose(np.abs(np.degrees(q.b)), [45, 20])


def test_box_beyond_the_workspace_fails_on_reachability_exactly_where_unreachable(beyond):
    ev = beyond.ev
    assert not ev.passes and ev.parts["reachability"] > 0
    unreachable = [bool(not cf_reachable(t / MM)) for t in ev.targets]
    assert 0 < sum(unreachable) < len(unreachable)
    for t, ik, out in zip(ev.targets, ev.ik, unreachable):
        res = np.linalg.norm(ik.residual) / MM
        if out:
            assert ik.f_bk > 1e-6 and res > 0.1  # mm
        else:
            assert ik.f_bk <= REACH_TOL and res < 1e-4
    # the verdict names exactly those targets
    verdict = " ".join(beyond.report["verdict"])
    assert f"{sum(unreachable)} of 9 targets out of reach" in verdict
    for t, out in zip(ev.targets, unreachable):
        name = f"(x={t[0] / MM:.4g}, y={t[1] / MM:.4g})"
        assert (name in verdict) == out


def test_safe_box_passes(safe):
    ev = safe.ev
    assert ev.passes and safe.report["ok"]
    assert ev.parts["singularity"] == 0.0 and ev.parts["reachability"] < 1e-10
    assert all(s.measure.f_sing < safe.th.alpha_minus for s in ev.adversarial)
    assert all(s.f_bk <= REACH_TOL for s in ev.ik)
    assert safe.report["verdict"] == []
    # R2 keeps the adversarial samples in the box (the barrier is soft: up to ε outside)
    lo, hi = safe.mech.target_lower, safe.mech.target_upper
    eps = 0.03 * (hi - lo)
    for s in ev.adversarial:
        assert np.all(s.b >= lo - eps) and np.all(s.b <= hi + eps)


# --------------------------------------------------------------------------- five-bar, dense check
@pytest.mark.parametrize("name", ["crossing", "beyond", "safe"])
def test_dense_unreachable_cells_are_the_closed_form_ones(request, name):
    case = request.getfixturevalue(name)
    d = case.dense
    assert d.cells == DENSE**2
    h = float(np.max((case.mech.target_upper - case.mech.target_lower) / (DENSE - 1))) / MM
    P = d.sweep.points / MM
    truth = np.array([cf_reachable(p) for p in P])
    assert d.unreachable == int((~d.sweep.reached).sum())
    for p, got, want in zip(P, d.sweep.reached, truth):
        if got != want:  # only at the border of the workspace, up to the grid
            assert not clear_of(p, h, cf_reachable), (name, p)
    clear = np.array([clear_of(p, h, cf_reachable) for p in P])
    assert np.array_equal(d.sweep.reached[clear], truth[clear])
    assert (d.unreachable > 0) == (not truth.all())


def test_dense_crossing_box_sees_the_forward_curve(crossing):
    d, th = crossing.dense, crossing.th
    assert not d.passes and d.over_alpha > 0 and d.two_way_failures > 0
    sw = d.sweep
    P = sw.points / MM
    h = 60.0 / (DENSE - 1)
    for p, reached, f, fs, bs in zip(P, sw.reached, sw.f_sing, sw.sigma_fk, sw.sigma_bk):
        if not reached:
            continue
        if dist_to_curve(p) < 0.5 * h:  # f_sing is large right at the curve
            assert f > th.alpha_minus and fs < bs
        if f > 3 * th.alpha_minus:  # and very large only near the curve or the workspace border
            assert dist_to_curve(p) < 2 * h or not clear_of(p, 2 * h, cf_reachable)
    # cells beyond the curve are reached by BK on the other assembly mode: FK of their motors,
    # continued from the rest side, does not come back to them
    tw = sw.reached & ~(d.two_way_error <= 1e-6 * crossing.mech.reference_length)
    assert tw.sum() == d.two_way_failures
    for p, reached, fail in zip(P, sw.reached, tw):
        if reached and clear_of(p, h, cf_reachable) and clear_of(p, h, lambda q: cf_reachable(q) and cf_side(q)):
            assert fail == (cf_side(p) != REST_SIDE), p
    assert crossing.report["dense"]["two_way_failures"] == d.two_way_failures


def test_dense_beyond_and_safe(beyond, safe):
    assert not beyond.dense.passes and beyond.dense.unreachable > 0
    assert beyond.dense.two_way_failures == 0  # nothing beyond the forward curve there
    d = safe.dense
    assert d.passes and d.unreachable == 0 and d.over_alpha == 0 and d.two_way_failures == 0
    assert d.max_f_sing < safe.th.alpha_minus
    assert d.max_two_way_error < 1e-9


# --------------------------------------------------------------------------- neck
def test_neck_box_past_the_workspace_fails():
    case = Case(neck_text((-70, -10), (-10, 10)), "neck_past.yaml", dense=10)
    ev = case.ev
    assert not ev.passes and ev.parts["reachability"] > 0
    pitch = np.degrees(ev.targets[:, 0])
    reached = np.array([s.reached for s in ev.ik])
    assert not reached[pitch < -60].any() and reached[pitch > -50].all()
    assert "3 of 9 targets out of reach" in " ".join(case.report["verdict"])
    d = case.dense
    assert not d.passes and d.unreachable > 0
    P = np.degrees(d.sweep.points)
    assert not d.sweep.reached[P[:, 0] < -62].any() and d.sweep.reached[P[:, 0] > -45].all()


def test_neck_safe_box_passes():
    mech = parse_mechanism(neck_text((-25, 25), (-20, 20)), "neck_safe.yaml")
    cfg = resolve_config(mech, None)
    th = design_thresholds(mech, cfg)
    ev = evaluate_design(mech, cfg, thresholds=th)
    assert ev.passes and ev.parts["singularity"] == 0.0
    d = dense_check(mech, th.alpha_minus, 10)
    assert d.passes and d.max_f_sing < th.alpha_minus


# --------------------------------------------------------------------------- the command line
@pytest.fixture(scope="module")
def files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("check")
    out = {"safe": tmp / "safe.yaml", "crossing": tmp / "crossing.yaml", "bad": tmp / "bad.yaml"}
    out["safe"].write_text(five_bar_text(x=(-20, 20), y=(75, 92)))
    out["crossing"].write_text(five_bar_text())
    out["bad"].write_text(five_bar_text().replace("bodies: [crank_l, rod_l]", "bodies: [crank_l, nope]"))
    return {k: str(v) for k, v in out.items()}


def test_cli_check_json_dense_and_verdict(files):
    r = runner.invoke(app, ["check", files["crossing"], "--json", "--dense", "15"])
    assert r.exit_code == 1, r.output
    data = json.loads(r.stdout)
    for key in ("ok", "f_design", "reachability", "singularity", "alpha_minus", "reference_length", "samples"):
        assert key in data
    assert data["ok"] is False
    assert data["reference_length"] == pytest.approx(load_mechanism(FIVE_BAR).reference_length / MM)
    assert len(data["samples"]) == 9
    smp = data["samples"][0]
    assert set(smp["target"]) == {"x", "y"} and smp["target"] == {"x": -30.0, "y": 50.0}  # file units
    assert {"motors", "end_effector", "residual", "f_sing"} <= set(smp["ik"])
    assert {"motors", "end_effector", "f_sing", "f_sing_culled"} <= set(smp["adversarial"])
    assert set(smp["ik"]["motors"]) == {"motor_l", "motor_r"}
    for s in data["samples"]:  # the residual is in mm: |b_IK − target|
        ik_b = np.array([s["ik"]["end_effector"]["x"], s["ik"]["end_effector"]["y"]])
        tgt = np.array([s["target"]["x"], s["target"]["y"]])
        assert s["ik"]["residual"] == pytest.approx(np.linalg.norm(ik_b - tgt), abs=1e-6)
    assert data["dense"]["cells"] == 225 and data["dense"]["ok"] is False
    verdict = " ".join(data["verdict"])
    assert "out of reach" in verdict and "(x=-30, y=110)" in verdict
    assert "forward" in verdict and "backward" in verdict and "σ_min FK" in verdict
    assert "dense check (15^2 cells)" in verdict


def test_cli_check_exit_codes_and_summary(files):
    r = runner.invoke(app, ["check", files["safe"]])
    assert r.exit_code == 0, r.output
    assert "PASS" in r.stdout
    r = runner.invoke(app, ["check", files["safe"], files["crossing"], "--samples", "2", "--dense", "12"])
    assert r.exit_code == 1, r.output
    assert "summary" in r.stdout and "FAIL" in r.stdout and "pass" in r.stdout
    assert "4 samples" in r.stdout  # --samples 2: 2^2 targets
    assert "144 cells in" in r.stdout
    assert "out of reach" in r.stdout and "forward" in r.stdout
    r = runner.invoke(app, ["check", files["safe"], files["bad"]])
    assert r.exit_code == 2
    assert "bad.yaml" in r.stderr and "joints.elbow_l.bodies[1]" in r.stderr
    assert "PASS" in r.stdout  # the good file is still checked
