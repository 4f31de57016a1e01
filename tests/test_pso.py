"""The generic PSO (linkopt.pso) on standard functions, and its reproducibility."""

import json
from pathlib import Path

import numpy as np
import pytest

from linkopt.io import load_mechanism, resolve_config
from linkopt.optimize import PSO, PSOConfig, minimize
from linkopt.optimize.driver import _pso_config


def sphere(x):
    return float(np.sum((x - 0.3) ** 2))


def sphere_grad(x):
    return 2.0 * (x - 0.3)


def rastrigin(x):
    return float(10 * len(x) + np.sum(x**2 - 10 * np.cos(2 * np.pi * x)))


def rastrigin_grad(x):
    return 2 * x + 20 * np.pi * np.sin(2 * np.pi * x)


LO, HI = -5.12 * np.ones(3), 5.12 * np.ones(3)


@pytest.mark.parametrize("gp", [0.0, 0.5])
def test_sphere_converges(gp):
    cfg = PSOConfig(particles=20, iterations=100, gradient_probability=gp, init_spread=0.5)
    x, f, pso = minimize(sphere, LO, HI, np.full(3, 3.0), cfg, seed=1, grad=sphere_grad)
    assert f < 1e-6
    np.testing.assert_allclose(x, 0.3, atol=2e-3)
    assert pso.evaluations == 20 * 100


def test_rastrigin_finds_a_low_basin():
    cfg = PSOConfig(particles=30, iterations=150, init_spread=0.5, gradient_probability=0.5)
    x, f, _ = minimize(rastrigin, LO, HI, np.full(3, 2.5), cfg, seed=3, grad=rastrigin_grad)
    # the start (2.5, 2.5, 2.5) has F = 3·(6.25 + 10) ≈ 48.8; a good basin is near 0
    assert f < 3.0
    assert np.all(np.abs(x) < 1.2)


def test_gradient_steps_help_on_the_sphere():
    cfg0 = PSOConfig(particles=6, iterations=15, gradient_probability=0.0, init_spread=0.3)
    cfg1 = PSOConfig(particles=6, iterations=15, gradient_probability=1.0, init_spread=0.3, gradient_step=0.2)
    _, f0, _ = minimize(sphere, LO, HI, np.full(3, 3.0), cfg0, seed=0, grad=sphere_grad)
    _, f1, _ = minimize(sphere, LO, HI, np.full(3, 3.0), cfg1, seed=0, grad=sphere_grad)
    assert f1 < f0


def test_bounds_respected_and_first_particle_at_x0():
    cfg = PSOConfig(particles=8, iterations=30, init_spread=1.0, learning_rate=1.0)
    lo, hi = np.array([0.0, -1.0]), np.array([1.0, 1.0])
    pso = PSO(lo, hi, np.array([0.9, 0.0]), cfg, 0)
    X, _ = pso.ask()
    np.testing.assert_allclose(X[0], [0.9, 0.0])
    for _ in range(cfg.iterations):
        X, _ = pso.ask()
        assert np.all(X >= lo) and np.all(X <= hi)
        pso.tell([float(np.sum((x - 2.0) ** 2)) for x in X])  # optimum outside the box
    x, _ = pso.global_best
    np.testing.assert_allclose(x, [1.0, 1.0], atol=1e-9)


def test_inertia_decreases_linearly():
    cfg = PSOConfig(particles=2, iterations=5, inertia=(0.9, 0.4), inertia_iterations=100)
    pso = PSO(np.zeros(1), np.ones(1), np.array([0.5]), cfg, 0)
    assert pso.inertia() == pytest.approx(0.9)
    pso.iteration = 50
    assert pso.inertia() == pytest.approx(0.65)
    pso.iteration = 200
    assert pso.inertia() == pytest.approx(0.4)


def test_same_seed_same_run_and_checkpoint_resume_is_exact():
    cfg = PSOConfig(particles=5, iterations=12, gradient_probability=0.5)

    def run(stop_after=None, state=None):
        pso = PSO.from_state_dict(state) if state else PSO(LO, HI, np.full(3, 1.0), cfg, 7)
        while pso.iteration < cfg.iterations:
            X, want = pso.ask()
            G = np.array([sphere_grad(x) if w else np.full(3, np.nan) for x, w in zip(X, want)])
            pso.tell([sphere(x) for x in X], G)
            if stop_after is not None and pso.iteration == stop_after:
                return json.loads(json.dumps(pso.state_dict()))  # through JSON, as a checkpoint
        return pso

    a, b = run(), run()
    np.testing.assert_array_equal(a.best_f, b.best_f)
    resumed = run(state=run(stop_after=5))
    np.testing.assert_array_equal(resumed.best_f, a.best_f)
    np.testing.assert_array_equal(resumed.u, a.u)
    assert resumed.evaluations == a.evaluations


def test_another_seed_starts_elsewhere():
    cfg = PSOConfig(particles=4, iterations=1)
    a = PSO(LO, HI, np.zeros(3), cfg, 1).ask()[0]
    b = PSO(LO, HI, np.zeros(3), cfg, 2).ask()[0]
    np.testing.assert_array_equal(a[0], b[0])  # particle 0 is x0 for every seed
    assert not np.array_equal(a[1:], b[1:])


def test_feasibility_first_finds_the_constrained_minimum():
    """min x² subject to x ≥ 0.6 (scaled box [0, 1]): feasible points beat infeasible ones,
    whatever their values (Deb's rule), so the swarm ends at the constraint, not at 0."""
    cfg = PSOConfig(particles=12, iterations=60, gradient_probability=0.0)
    pso = PSO([-1.0], [1.0], [-0.5], cfg, 3)
    for _ in range(cfg.iterations):
        X, _ = pso.ask()
        pso.tell((X[:, 0] ** 2), None, X[:, 0] >= 0.6)
    x, f = pso.global_best
    assert pso.best_feasible[pso.best_index()]
    assert 0.6 <= x[0] < 0.62 and f == pytest.approx(x[0] ** 2)
    # and the state round-trips with the flags
    again = PSO.from_state_dict(pso.state_dict())
    np.testing.assert_array_equal(again.best_feasible, pso.best_feasible)


def test_init_spread_of_the_configuration_places_the_starting_swarm():
    """`optimizer.init_spread`: the swarm starts within ± that fraction of the bounds around the
    initial design (particle 0 at it); 0.5 spreads it over the whole of a parameter's bounds."""
    mech = load_mechanism(Path(__file__).parent.parent / "mechanisms" / "five_bar.yaml")
    assert _pso_config(resolve_config(mech, None), None).init_spread == 0.1  # the default
    cfg = resolve_config(mech, None, {"optimizer": {"init_spread": 0.5, "particles": 200}})
    pc = _pso_config(cfg, None)
    lo, hi = mech.parameter_bounds.T
    x0 = mech.parameter_values
    narrow, wide = (PSO(lo, hi, x0, PSOConfig(particles=200, init_spread=s), 0) for s in (0.1, pc.init_spread))
    u0 = (x0 - lo) / (hi - lo)
    np.testing.assert_allclose(narrow.u[0], u0)
    np.testing.assert_allclose(wide.u[0], u0)
    assert np.all(np.abs(narrow.u - u0) <= 0.1 + 1e-12)
    assert np.abs(wide.u - u0).max() > 0.4 and np.all(np.abs(wide.u - u0) <= 0.5 + 1e-12)
