"""check, the certificate and optimize honour the clearance and effort terms (issue 22, items 2-5), each
confirmed by an independent computation (tests/reference/five_bar_physical.py: the closed-form five-bar's
positions, a plain segment distance and the closed-form Jacobian's torques; nothing of linkopt):

* ``check`` of the shipped five-bar in a frame fails (exit 1) naming the pair and the target, its smallest
  clearance over the box the closed form's; ``--dense`` counts the colliding cells the closed form counts;
* ``check`` of the shipped five-bar with a payload fails naming the motor, its effort the closed form's,
  and says the forward singularity near it;
* the certificate's copies fail by the same rules (their reasons name the pair);
* the optimizer ranks reach first, then clearance, then effort (never reach traded for clearance);
* the optimized designs (mechanisms/optimized/) pass ``check`` and the closed form confirms reach,
  clearance and efforts over a 41 × 41 grid of the box.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import five_bar_closed_form as cf
import five_bar_physical as fp
from linkopt.analysis import design_thresholds
from linkopt.cli import app
from linkopt.io import load_mechanism, resolve_config
from linkopt.optimize import DesignProblem
from linkopt.optimize.pso import better

ROOT = Path(__file__).resolve().parents[1]
FRAME = ROOT / "mechanisms" / "five_bar_frame.yaml"
PAYLOAD = ROOT / "mechanisms" / "five_bar_payload.yaml"
runner = CliRunner()


def _check(*args):
    r = runner.invoke(app, ["check", *map(str, args), "--json"])
    return r.exit_code, json.loads(r.stdout)


def _closed_form_clearance(path, x, y):
    ref = fp.load(path)
    bk = cf.backward(ref["g"], x, y)
    return fp.clearance_at(ref["doc"], ref["g"], float(bk["motor_l"]), float(bk["motor_r"]))


@pytest.mark.slow
def test_check_fails_naming_the_pair_and_target_and_the_closed_form_agrees():
    code, rep = _check(FRAME)
    assert code == 1 and not rep["ok"]
    line = next(v for v in rep["verdict"] if "clearance.min is 2 mm" in v)
    assert line.startswith("crank_l and ground overlap by 6.34 mm at x=-30, y=50;"), line
    worst = rep["clearance_check"]
    assert worst["bodies"] == ["crank_l", "ground"] and worst["target"] == {"x": -30.0, "y": 50.0}
    # every target's value is at most the closed form's at the target (the adversarial sample may find worse),
    # and equal where the IK sample was the worse
    for smp in rep["samples"]:
        c, pair = _closed_form_clearance(FRAME, smp["target"]["x"], smp["target"]["y"])
        got = smp["clearance"]
        assert got["min"] <= c + 1e-6
        if got["source"] == "ik":
            assert got["min"] == pytest.approx(c, abs=1e-6)
            if smp["target"]["x"] != 0:  # on the axis of symmetry both cranks tie
                assert set(got["bodies"]) == pair
    assert rep["clearance"] > 0 and rep["f_design"] == pytest.approx(
        rep["reachability"] + rep["singularity"] + rep["clearance"], rel=1e-14)
    survey = fp.box_survey(FRAME, n=13)
    assert worst["min"] == pytest.approx(survey["clearance"][0], abs=1e-6)


@pytest.mark.slow
def test_check_dense_counts_the_colliding_cells_the_closed_form_counts():
    n = 15
    code, rep = _check(FRAME, "--dense", n)
    assert code == 1
    dense = rep["clearance_check"]["dense"]
    survey = fp.box_survey(FRAME, n=n)  # the same n × n grid of the box (np.linspace of each range)
    assert survey["unreached"] == 0 and rep["dense"]["unreachable"] == 0
    assert dense["failing_cells"] == survey["colliding"] > 0
    assert dense["min"] == pytest.approx(survey["clearance"][0], abs=1e-6)
    assert any(v.startswith(f"dense check ({n}^2 cells): {survey['colliding']} cells closer than clearance.min 2 mm")
               for v in rep["verdict"]), rep["verdict"]


def test_check_fails_naming_the_overloaded_motor_and_the_forward_singularity():
    code, rep = _check(PAYLOAD)
    assert code == 1
    line = next(v for v in rep["verdict"] if "effort limit" in v)
    assert line.startswith("motor_l needs 2.13 N·m to hold the load at x=0, y=50, 1.42 × its effort limit 1.5 N·m")
    assert "near a forward singularity" in line
    worst = rep["effort_check"]
    assert worst["motor"] == "motor_l" and worst["near_singularity"] == "forward"
    g = fp.load(PAYLOAD)["g"]
    bk = cf.backward(g, worst["at"]["x"], worst["at"]["y"])
    tau = cf.static_torques(g, float(bk["motor_l"]), float(bk["motor_r"]), [0.0, -20.0]) / 1000.0  # N·m
    assert worst["effort"] == pytest.approx(abs(tau[0]), rel=1e-6)
    assert worst["ratio"] == pytest.approx(abs(tau[0]) / 1.5, rel=1e-6)
    assert "clearance_check" not in rep  # no solid parts: the clearance term does not apply


def test_the_certificates_copies_are_judged_by_clearance_too(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("robustness: {trials: 3, margin_steps: 0}\n")
    r = runner.invoke(app, ["check", str(FRAME), "-c", str(cfg), "--tolerance", "--workers", "1", "--json"])
    rob = json.loads(r.stdout)["robustness"]
    assert r.exit_code == 1 and rob["passed"] == 0
    hits = [x for x in rob["reasons"] if x["reason"] == "collision"]
    assert {tuple(sorted(x["bodies"])) for x in hits} == {("crank_l", "ground"), ("crank_r", "ground")}
    assert all(x["copies"] == 3 for x in hits) and "closer than clearance.min 2 mm" in hits[0]["text"]


def test_the_optimizer_ranks_reach_first_then_clearance_then_effort(tmp_path):
    both = FRAME.read_text().replace("motor: {range: [-150, 150]}}", "motor: {range: [-150, 150], effort: 1.5}}")
    path = tmp_path / "both.yaml"
    path.write_text(both + "load: {force: [0, -20, 0]}\n")
    mech = load_mechanism(path)
    cfg = resolve_config(mech)
    problem = DesignProblem(mech, cfg, design_thresholds(mech, cfg))
    assert [t.name for t in problem.terms] == ["reachability", "singularity", "clearance", "effort"]
    assert [t.violation for t in problem.ranking] == ["unreached", "clearance_violation", "effort_violation"]
    # a design that reaches every target but collides beats one that misses a target and does not collide,
    # whatever their objectives; of two that collide the one that collides less ranks first
    assert better(np.array([9.0]), np.array([False]), np.array([0.1]), np.array([False]),
                  np.array([[0, 5.0, 0]]), np.array([[1, 0.0, 0]]))[0]
    assert better(np.array([9.0]), np.array([False]), np.array([0.1]), np.array([False]),
                  np.array([[0, 1.0, 3.0]]), np.array([[0, 2.0, 0.0]]))[0]
    r = problem.evaluate(mech.parameter_values)
    assert r.violation[0] == 0 and r.violation[1] > 0 and r.violation[2] > 0 and not r.passes


@pytest.mark.slow
@pytest.mark.parametrize("name, what", [("five_bar_frame", "clearance"), ("five_bar_payload", "effort")])
def test_the_optimized_examples_pass_and_the_closed_form_confirms_them_over_the_box(name, what):
    path = ROOT / "mechanisms" / "optimized" / f"{name}.yaml"
    code, rep = _check(path)
    assert code == 0 and rep["ok"], rep["verdict"]
    initial = load_mechanism(ROOT / "mechanisms" / f"{name}.yaml")
    assert rep["alpha_minus"] == pytest.approx(design_thresholds(initial, resolve_config(initial)).alpha_minus)
    before, after = fp.box_survey(ROOT / "mechanisms" / f"{name}.yaml", n=41), fp.box_survey(path, n=41)
    assert after["reached"] and after["unreached"] == 0  # every cell of the box, on the rest branch
    if what == "clearance":
        assert before["colliding"] > 0 and after["colliding"] == 0 and after["clearance"][0] >= 2.0
        assert rep["clearance_check"]["min"] >= 2.0
    else:
        assert before["overloaded"] > 0 and after["overloaded"] == 0 and after["ratio"][0] <= 1.0
        assert rep["effort_check"]["ratio"] <= 1.0


@pytest.mark.slow
def test_the_plot_marks_the_cells_the_closed_form_finds_colliding(tmp_path):
    """The end-effector map's cells (12 × 12 over the box): the colliding ones are those where the closed form's
    clearance is below clearance.min; the figure is written with them crossed out."""
    from linkopt.maps import compute_rasters, ee_spec
    from linkopt.viz.maps import LEGEND, draw_map  # noqa: F401  (the legend names the marks)

    mech = load_mechanism(FRAME)
    r = compute_rasters(mech, [ee_spec(mech, 12, margin=0.0)])[0]
    assert r.clearance is not None and r.clearance_min == pytest.approx(0.002)
    assert "collision" in LEGEND
    want = np.zeros_like(r.colliding)
    for i, y in enumerate(r.y * 1000):
        for j, x in enumerate(r.x * 1000):
            if r.feasible[i, j]:
                c, _ = _closed_form_clearance(FRAME, x, y)
                assert r.clearance[i, j] * 1000 == pytest.approx(c, abs=1e-6)
                want[i, j] = c < 2.0
    assert want.any() and (r.colliding == want).all()
    out = tmp_path / "frame.png"
    res = runner.invoke(app, ["plot", str(FRAME), "-o", str(out), "--resolution", "20"])
    assert res.exit_code == 0 and out.stat().st_size > 10_000, res.output


@pytest.mark.slow
def test_bench_physical_reports_medians_and_ratios():
    """What `linkopt bench --only physical` prints: three medians and their two ratios (the cost itself is a
    benchmark's figure, not asserted here)."""
    from linkopt.bench import physical_benchmark

    pb = physical_benchmark(repeat=3)
    assert pb["terms"]["present"] == ["reachability", "singularity", "clearance", "effort"]
    assert pb["terms"]["absent"] == pb["terms"]["paper_terms"] == ["reachability", "singularity"]
    assert pb["f_design"]["absent"] == pb["f_design"]["paper_terms"]  # absent, the terms change nothing
    assert pb["f_design"]["present"] > pb["f_design"]["absent"]
    assert pb["ratio_of_medians"]["present_over_absent"] == pytest.approx(pb["seconds"]["present"] / pb["seconds"]["absent"])
    assert pb["present_over_absent"] > 0 and pb["absent_over_paper_terms"] > 0
    r = runner.invoke(app, ["bench", "--only", "physical", "--json"])
    assert r.exit_code == 0 and json.loads(r.stdout)["physical"]["targets"] == 9


def test_the_effort_verdict_says_which_singularity_is_near():
    """Near a forward singularity the efforts grow without bound (test_physical_measures shows it by the closed
    form); near a backward one they stay bounded: the sentence says which kind the worst pose is near."""
    from linkopt.analysis import TERMS, evaluate_design
    from linkopt.analysis.singularity import SingularityMeasure
    from linkopt.usecases import check_design

    mech = load_mechanism(PAYLOAD)
    cfg = resolve_config(mech)
    rep = check_design(mech, cfg, evaluation=evaluate_design(mech, cfg))
    term, ctx = TERMS["effort"], rep.context
    assert ctx.details["effort"]["near"] == "fk"
    ctx.details["effort"] = {"near": "bk", "measure": SingularityMeasure(25.0, 0.5, 0.04)}
    line = next(v for v in term.verdict(ctx) if "effort limit" in v)
    assert "near a backward singularity (σ_min BK 0.04, f_sing 25" in line and "efforts stay bounded" in line
    ctx.details["effort"] = {"near": None, "measure": None}
    assert "singularity" not in next(v for v in term.verdict(ctx) if "effort limit" in v)
