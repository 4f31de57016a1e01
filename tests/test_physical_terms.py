"""The clearance and effort terms over the target box (issue 22): registered terms of f_design whose samples
find what an independent reference finds on a grid of the box, and whose partial gradient with frozen sample
motors matches central differences of the term through FK."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import five_bar_physical as fp
from linkopt.analysis import TERMS, evaluate_design
from linkopt.analysis.objective import FrozenDesign
from linkopt.analysis.worst_pose import pose_sensitivity
from linkopt.io import load_mechanism, resolve_config
from linkopt.kinematics import solve_forward

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = {"five_bar_frame": "clearance", "five_bar_payload": "effort"}


def _measured(name):
    mech = load_mechanism(ROOT / "mechanisms" / f"{name}.yaml")
    ev = evaluate_design(mech, resolve_config(mech))
    assert list(ev.terms) == ["reachability", "singularity", EXAMPLES[name]]  # the other one does not apply
    term = TERMS[EXAMPLES[name]]
    return mech, ev, term, ev.terms[term.name]


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_partial_gradient_matches_central_differences_through_fk(name):
    mech, ev, term, r = _measured(name)
    me = r.measure
    assert not r.passes and r.value > 0 and r.violation > 0 and r.value == me.value
    assert ev.f_design == pytest.approx(sum(ev.parts.values()), rel=1e-15)
    n, p0 = len(mech.design), mech.parameter_values
    grad = sum(term.partial_gradient(FrozenDesign(mech, ev.thresholds), r))

    def value(p):  # the term with every sample's motors frozen, its state solved on design p
        mp, total = mech.with_parameters(p), 0.0
        for s in me.samples:
            if s is None:
                continue
            x = solve_forward(mp, s.a, start=s.state, tol=1e-14).x
            v = max(0.0, me.limit - term.pose.at(mp, x, pose_sensitivity(mp, s.a, x), False).value)
            total += (v / me.unit) ** 2
        return total / len(me.samples)

    assert value(p0) == pytest.approx(me.value, rel=1e-9)
    h = 1e-4
    fd = np.array([(value(p0 + h * e) - value(p0 - h * e)) / (2 * h) for e in np.eye(n)])
    np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_the_samples_find_the_violation_a_grid_of_the_box_finds(name):
    mech, ev, term, r = _measured(name)
    survey = fp.box_survey(ROOT / "mechanisms" / f"{name}.yaml", n=13)
    i, worst = r.measure.worst()
    if term.name == "clearance":
        c, pair, where = survey["clearance"]
        assert c < 2.0 and worst.value * 1000 < 2.0  # both say: the cranks hit the uprights
        assert {mech.body_name(b) for b in worst.detail} == pair == {"crank_l", "ground"}
        assert worst.value * 1000 == pytest.approx(c, abs=1e-6)  # both at the corner (-30, 50)
    else:
        ratio, motor, where = survey["ratio"]
        assert ratio > 1.4 and -worst.value > 1.4
        assert -worst.value == pytest.approx(ratio, rel=0.01)  # the grid's worst cell is 5 mm from the sample's
