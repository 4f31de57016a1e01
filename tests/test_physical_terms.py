"""The clearance and effort measures over the target box (issue 22): their samples find what an
independent reference finds on a grid of the box, and their partial gradient with frozen sample motors
matches central differences of the term through FK."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import five_bar_physical as fp
from linkopt.analysis import design_thresholds, evaluate_design, evaluate_measure, measure_gradient, physical_measures
from linkopt.analysis.design import _weights
from linkopt.analysis.worst_pose import pose_sensitivity
from linkopt.io import load_mechanism, resolve_config
from linkopt.kinematics import solve_forward

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = {"five_bar_frame": "clearance", "five_bar_payload": "effort"}


def _measured(name):
    mech = load_mechanism(ROOT / "mechanisms" / f"{name}.yaml")
    cfg = resolve_config(mech)
    th = design_thresholds(mech, cfg)
    ev = evaluate_design(mech, cfg, thresholds=th)
    (pm,) = physical_measures(mech)
    assert pm.name == EXAMPLES[name]
    return mech, pm, evaluate_measure(mech, pm, ev.ik, th, _weights(mech, cfg, ev.ik, 3))


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_partial_gradient_matches_central_differences_through_fk(name):
    mech, pm, me = _measured(name)
    assert not me.passes and me.value > 0
    n = len(mech.design)
    p0 = mech.parameter_values
    hs = 1e-6 * np.diff(mech.parameter_bounds, axis=1)[:, 0]
    plus = [mech.with_parameters(p0 + hs[i] * np.eye(n)[i]) for i in range(n)]
    minus = [mech.with_parameters(p0 - hs[i] * np.eye(n)[i]) for i in range(n)]
    grad = measure_gradient(mech, pm, me, plus, minus, hs)

    def term(p):  # the term with every sample's motors frozen, its state solved on design p
        mp, total = mech.with_parameters(p), 0.0
        for s in me.samples:
            if s is None:
                continue
            x = solve_forward(mp, s.a, start=s.state).x
            v = max(0.0, me.limit - pm.at(mp, x, pose_sensitivity(mp, s.a, x), False).value)
            total += (v / me.unit) ** 2
        return total / len(me.samples)

    assert term(p0) == pytest.approx(me.value, rel=1e-12)
    h = 1e-4
    fd = np.array([(term(p0 + h * e) - term(p0 - h * e)) / (2 * h) for e in np.eye(n)])
    np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_the_samples_find_the_violation_a_grid_of_the_box_finds(name):
    mech, pm, me = _measured(name)
    survey = fp.box_survey(ROOT / "mechanisms" / f"{name}.yaml", n=13)
    i, worst = me.worst()
    if pm.name == "clearance":
        c, pair, where = survey["clearance"]
        assert c < 2.0 and worst.value * 1000 < 2.0  # both say: the cranks hit the uprights
        assert {mech.body_name(b) for b in worst.detail} == pair == {"crank_l", "ground"}
        assert worst.value * 1000 == pytest.approx(c, abs=1e-6)  # both at the corner (-30, 50)
    else:
        ratio, motor, where = survey["ratio"]
        assert ratio > 1.4 and -worst.value > 1.4
        assert -worst.value == pytest.approx(ratio, rel=0.01)  # the grid's worst cell is 5 mm from the sample's
