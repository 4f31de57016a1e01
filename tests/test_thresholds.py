"""Thresholds and warped metrics (paper Appendix A-B): φ / f_c (eq. 7), ψ (eq. 8), barriers (eq. 9-10)."""

from pathlib import Path

import numpy as np
import pytest

from linkopt.analysis import Thresholds, design_thresholds, f_sing
from linkopt.analysis.thresholds import barrier, barrier_grad
from linkopt.io import DEFAULT_CONFIG, load_mechanism, parse_mechanism
from linkopt.kinematics import rest_state

ROOT = Path(__file__).resolve().parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"

TH = Thresholds.from_alpha_minus(31.1, 1.4286)


def one_sided(fn, x, side, h=1e-7):
    """fn just left (side=-1) or right (+1) of x."""
    return float(fn(x + side * h))


def d(fn, x, h=1e-5):
    """Central difference."""
    return (float(fn(x + h)) - float(fn(x - h))) / (2 * h)


def test_alpha_plus_and_alpha_t():
    assert TH.alpha_plus == pytest.approx(1.4286 * 31.1)
    assert TH.alpha_t == pytest.approx(0.5 * (TH.alpha_minus + TH.alpha_plus))


@pytest.mark.parametrize("name", ["phi", "culled"])
def test_culled_is_c2_at_both_joins(name):
    f = getattr(TH, name)
    df = TH.dphi if name == "phi" else TH.dculled
    d2f = TH.d2phi if name == "phi" else TH.d2culled
    for x in (TH.alpha_minus, TH.alpha_plus):
        for g in (f, df, d2f):  # value, first and second derivative agree from both sides
            left, right = one_sided(g, x, -1), one_sided(g, x, +1)
            assert left == pytest.approx(right, abs=1e-4 * max(1.0, abs(right)))
    # and the outer pieces are what eq. 7 says: 0 below α−, x (φ = 1) above α+
    assert float(f(TH.alpha_minus - 1)) == 0.0
    assert float(TH.phi(TH.alpha_plus + 1)) == 1.0
    if name == "culled":
        assert float(f(TH.alpha_plus + 1)) == pytest.approx(TH.alpha_plus + 1)
        assert float(df(TH.alpha_plus)) == pytest.approx(1.0)
    for x in (TH.alpha_minus, TH.alpha_plus):  # the step's derivatives vanish at both joins
        assert float(d2f(x)) == pytest.approx(0.0, abs=1e-12)
    assert float(df(TH.alpha_minus)) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("x", [29.0, 31.5, 35.0, 38.0, 41.0, 44.0, 50.0])
def test_culled_derivatives_are_derivatives(x):
    assert float(TH.dphi(x)) == pytest.approx(d(TH.phi, x), rel=1e-6, abs=1e-9)
    assert float(TH.d2phi(x)) == pytest.approx(d(TH.dphi, x), rel=1e-5, abs=1e-9)
    assert float(TH.dculled(x)) == pytest.approx(d(TH.culled, x), rel=1e-6, abs=1e-9)
    assert float(TH.d2culled(x)) == pytest.approx(d(TH.dculled, x), rel=1e-5, abs=1e-8)
    assert TH.culled3(x) == pytest.approx((float(TH.culled(x)), float(TH.dculled(x)), float(TH.d2culled(x))),
                                          rel=1e-12, abs=1e-14)


def test_psi_is_c2_at_alpha_plus_and_minimal_at_alpha_t():
    ap, at = TH.alpha_plus, TH.alpha_t
    for g in (TH.psi, TH.dpsi, TH.d2psi):
        assert one_sided(g, ap, -1) == pytest.approx(one_sided(g, ap, +1), abs=1e-4)
    assert float(TH.psi(ap)) == pytest.approx(ap)
    assert float(TH.dpsi(ap)) == pytest.approx(1.0)
    assert float(TH.d2psi(ap)) == pytest.approx(0.0, abs=1e-12)
    # local minimum at α_t: ψ' = 0, ψ'' > 0, smaller than its neighbours
    assert float(TH.dpsi(at)) == pytest.approx(0.0, abs=1e-12)
    assert float(TH.d2psi(at)) > 0
    x = np.linspace(at - 3, at + 3, 601)
    assert x[np.argmin(TH.psi(x))] == pytest.approx(at, abs=0.011)
    # ψ decreases towards α_t from far away (it attracts adversarial samples), then increases
    assert float(TH.psi(5.0)) > float(TH.psi(20.0)) > float(TH.psi(at))
    assert float(TH.psi(at)) < float(TH.psi(ap)) < float(TH.psi(ap + 10))


def test_psi_coefficients_are_the_papers():
    ap, at = TH.alpha_plus, TH.alpha_t
    D2 = (ap - at) ** 2
    a, b, c, dd = -1 / (3 * D2), ap / D2, 1 - ap**2 / D2, ap**3 / (3 * D2)
    x = np.linspace(0.0, ap - 1e-9, 50)
    assert TH.psi(x) == pytest.approx(((a * x + b) * x + c) * x + dd, rel=1e-10)
    for xx in (3.0, 30.0, at, 44.0, 60.0):
        assert TH.psi3(xx) == pytest.approx((float(TH.psi(xx)), float(TH.dpsi(xx)), float(TH.d2psi(xx))), rel=1e-9)
        assert float(TH.dpsi(xx)) == pytest.approx(d(TH.psi, xx), rel=1e-6, abs=1e-8)
        assert float(TH.d2psi(xx)) == pytest.approx(d(TH.dpsi, xx), rel=1e-5, abs=1e-8)


def test_barrier_values_of_eq_10():
    m, M, eps = 0.1, 5.0, 0.03
    lo, hi = np.array([0.0]), np.array([1.0])  # wide: the other side's term is ~M·(m/M)^33
    assert barrier([0.0], lo, hi, eps, m, M) == pytest.approx(M, rel=1e-12)
    assert barrier([eps], lo, hi, eps, m, M) == pytest.approx(m, rel=1e-12)
    assert barrier([1.0], lo, hi, eps, m, M) == pytest.approx(M, rel=1e-12)
    assert barrier([1.0 - eps], lo, hi, eps, m, M) == pytest.approx(m, rel=1e-12)
    # R2 (eq. 9) sums both barriers over the variables
    x = np.array([0.02, 0.97])
    two = barrier(x, np.zeros(2), np.ones(2), eps, m, M)
    assert two == pytest.approx(sum(barrier([xi], lo, hi, eps, m, M) for xi in x), rel=1e-12)
    g = barrier_grad(x, np.zeros(2), np.ones(2), eps, m, M)
    h = 1e-7
    for i in range(2):
        e = np.eye(2)[i] * h
        fd = (barrier(x + e, np.zeros(2), np.ones(2), eps, m, M) - barrier(x - e, np.zeros(2), np.ones(2), eps, m, M)) / (2 * h)
        assert g[i] == pytest.approx(fd, rel=1e-6)


def test_alpha_minus_from_alpha_factor_times_rest_fsing():
    mech = load_mechanism(FIVE_BAR)
    f0 = f_sing(mech, rest_state(mech))
    for factor in (2.0, 3.5):
        cfg = DEFAULT_CONFIG.merged({"sampling": {"alpha_factor": factor, "alpha_plus_ratio": 1.5}})
        th = design_thresholds(mech, cfg)
        assert th.alpha_minus == pytest.approx(factor * f0, rel=1e-12)
        assert th.alpha_plus == pytest.approx(1.5 * factor * f0, rel=1e-12)
    # a candidate design is judged by the reference (initial) design's yardstick
    other = mech.with_parameters(mech.parameter_values + np.array([5.0, 0.0, 0.0]))
    th = design_thresholds(other, DEFAULT_CONFIG, reference=mech)
    assert th.alpha_minus == pytest.approx(2.0 * f0, rel=1e-12)
    assert design_thresholds(other, DEFAULT_CONFIG).alpha_minus != pytest.approx(2.0 * f0, rel=1e-6)


def test_alpha_minus_from_the_file_wins():
    text = FIVE_BAR.read_text().replace("design:\n", "singularity: {alpha_minus: 12.5}\ndesign:\n", 1)
    mech = parse_mechanism(text, "five_bar_alpha.yaml")
    for factor in (2.0, 4.0):
        cfg = DEFAULT_CONFIG.merged({"sampling": {"alpha_factor": factor}})
        th = design_thresholds(mech, cfg)
        assert th.alpha_minus == 12.5
        assert th.alpha_plus == pytest.approx(12.5 * 1.4286)
