"""The projected BFGS of `linkopt.solvers` on cases the samplers meet near singularities."""

import warnings

import numpy as np

from linkopt.solvers import minimize_bfgs


def test_huge_gradients_neither_overflow_nor_warn():
    """Near a singularity ψ(f_sing) and its gradient reach 1e200 and more: no overflow
    warnings, and the steps (capped at max_step) still walk to the minimum."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = minimize_bfgs(lambda x: (float(1e200 * x @ x), 2e200 * x), np.array([1.0, -0.5]), max_step=0.1)
    assert np.abs(r.x).max() < 1e-12 and r.nit >= 10  # ‖x0‖∞ = 1 at ≤ 0.1 a step


def test_bounds_walls_and_a_non_finite_start():
    target = np.array([0.3, 2.0, -1.0])
    fun = lambda x: (float((x - target) @ (x - target)), 2 * (x - target))  # noqa: E731
    r = minimize_bfgs(fun, np.zeros(3), lower=np.full(3, -0.5), upper=np.full(3, 0.5))
    np.testing.assert_allclose(r.x, [0.3, 0.5, -0.5], atol=1e-8)  # the box's faces hold two coordinates

    def walled(x):  # f = inf beyond x > 0.2: a wall the line search backs away from
        return (np.inf, None) if x[0] > 0.2 else fun(x)

    r = minimize_bfgs(walled, np.zeros(3), max_step=0.1)
    assert r.x[0] <= 0.2 and r.x[0] > 0.1 and r.cost < fun(np.zeros(3))[0]
    bad = minimize_bfgs(lambda x: (1.0, np.array([np.nan])), np.zeros(1))
    assert not bad.success and bad.status == 4 and "cannot be evaluated" in bad.message
