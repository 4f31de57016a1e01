"""The adversarial samples' compiled point (issue 25 item 5): F of eq. 5, its gradient and b from
`_kernels.local_k` equal the numpy formulas of `samples.adversarial_value` bit for bit, (G1) asked for at
construction equals (G1) on demand, and the leaner projected BFGS loop follows the loop it replaced
(`tests/reference/bfgs_reference.py`) bit for bit."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bfgs_reference import bfgs_loop
from linkopt.analysis import evaluate_design
from linkopt.analysis.local import LocalQuantities
from linkopt.analysis.local import adversarial_data
from linkopt.analysis.samples import AdversarialWeights, adversarial_value
from linkopt.analysis.terms.singularity import adversarial_weights
from linkopt.analysis.thresholds import Thresholds
from linkopt.io import load_mechanism, resolve_config
from linkopt.kinematics import homogenization, layout, retract
from linkopt.solvers.bfgs import _bfgs_loop

ROOT = Path(__file__).resolve().parent.parent


def _same(x, y) -> bool:
    return x is None and y is None or (x is not None and y is not None and np.array_equal(x, y))


@pytest.fixture(scope="module", params=["five_bar.yaml", "optimized/neck_3dof.yaml", "delta.yaml"])
def evaluated(request):
    mech = load_mechanism(ROOT / "mechanisms" / request.param)
    config = resolve_config(mech, None)
    ev = evaluate_design(mech, config, per_dimension=3)
    return mech, config, ev


def _points(mech, ev, rng):
    """The IK and adversarial samples' states, and states moved a little along random tangents (their motors
    read off them: FK-consistent pairs, not on the samples' exact arithmetic)."""
    from linkopt.kinematics import motor_values
    for ik, adv in zip(ev.ik, ev.adversarial):
        yield ik, ik.state, ik.a
        yield ik, adv.state, adv.a
        s = retract(mech, adv.state, 1e-4 * rng.standard_normal(adv.state.positions.size * 2))
        yield ik, s, motor_values(mech, s)


def test_compiled_adversarial_point_equals_the_numpy_formulas(evaluated):
    mech, config, ev = evaluated
    th = ev.thresholds
    v = homogenization(layout(mech, "fk"))
    rng = np.random.default_rng(3)
    weights = adversarial_weights(mech, config, ev.ik, 3)
    # a second weighting whose box barrier matters (bounds just around the samples), and a tighter α
    b0 = ev.ik[0].b
    width = mech.target_upper - mech.target_lower
    tight = AdversarialWeights(w1=1.0, w2=2.0, rho=weights.rho * 0.5, eps=0.03 * width,
                               lower=b0 - 0.3 * width, upper=b0 + 0.3 * width)
    thresholds = [th, Thresholds.from_alpha_minus(0.5 * th.alpha_minus, 1.4286)]
    n = 0
    for ik, s, a in _points(mech, ev, rng):
        for w in (weights, tight):
            for t in thresholds:
                loc = LocalQuantities(mech, s, a, objective=adversarial_data(mech, t, w, ik.a * v))
                F, g, b = loc.objective
                F0, g0, loc0, b0_ = adversarial_value(mech, s, a, ik.a, t, w)
                assert F == F0 or (math.isinf(F) and math.isinf(F0))
                assert np.array_equal(b, b0_)
                if math.isfinite(F0):
                    assert np.array_equal(g, g0)
                    n += 1
                assert np.array_equal(loc.dsdat, loc0.dsdat) and loc.sf == loc0.sf and loc.sb == loc0.sb
    assert n > 10


def test_gradients_at_construction_equal_gradients_on_demand(evaluated):
    mech, _, ev = evaluated
    for smp in ev.adversarial:
        eager = LocalQuantities(mech, smp.state, smp.a, gradients=True).sigma_gradients()
        lazy = LocalQuantities(mech, smp.state, smp.a).sigma_gradients()
        assert all(np.array_equal(x, y) for x, y in zip(eager, lazy))


def _problem(rng, n, kind):
    A = rng.standard_normal((n, n))
    Q = A @ A.T + 0.1 * np.eye(n)
    c = rng.standard_normal(n)

    def fun(x):
        if kind == "wall" and x[0] > 0.3:  # a point that cannot be evaluated: the line search backs off
            return math.inf, None
        if kind == "rosenbrock":
            f = sum(100.0 * (x[i + 1] - x[i] ** 2) ** 2 + (1 - x[i]) ** 2 for i in range(n - 1))
            g = np.zeros(n)
            for i in range(n - 1):
                g[i] += -400.0 * x[i] * (x[i + 1] - x[i] ** 2) - 2.0 * (1 - x[i])
                g[i + 1] += 200.0 * (x[i + 1] - x[i] ** 2)
            return float(f), g
        return float(0.5 * x @ Q @ x + c @ x), Q @ x + c
    return fun


@pytest.mark.parametrize("kind", ["quadratic", "wall", "rosenbrock"])
@pytest.mark.parametrize("seed", range(6))
def test_lean_bfgs_loop_follows_the_reference_bit_for_bit(kind, seed):
    rng = np.random.default_rng(seed)
    n = 2 + seed % 3
    fun = _problem(rng, n, kind)
    lo, hi = -0.5 * np.ones(n), rng.uniform(0.1, 1.0, n)  # some bounds become active
    x0 = np.clip(rng.uniform(-0.4, 0.2, n), lo, hi)
    f0, g0 = fun(x0)
    H0 = np.eye(n) if seed % 2 == 0 else np.diag(rng.uniform(0.5, 2.0, n))
    seen = ([], [])
    runs = []
    for loop, log in zip((_bfgs_loop, bfgs_loop), seen):
        with np.errstate(over="ignore", invalid="ignore"):
            runs.append(loop(fun, x0.copy(), f0, g0, lo, hi, 0.1, 40, 1e-9, 1e-12, lambda x, log=log: log.append(x.copy()),
                             1, H0.copy()))
    new, ref = runs
    assert np.array_equal(new.x, ref.x) and new.cost == ref.cost and new.nit == ref.nit and new.nfev == ref.nfev
    assert new.status == ref.status and new.message == ref.message and np.array_equal(new.hess_inv, ref.hess_inv)
    assert len(seen[0]) == len(seen[1]) and all(np.array_equal(p, q) for p, q in zip(*seen))
    assert new.nit > 1
