"""The compiled kernels (issue 11) against independent numpy references, on random poses of every
shipped mechanism: the constraints and their Jacobian (tests/reference/constraints_reference.py), the
retraction against the quaternion algebra of `model.spatial`, Levenberg–Marquardt against the generic
Python solver (`solvers.levenberg_marquardt`, the same algorithm written separately), σ_min and its vectors
against LAPACK's SVD, the SPD solve against numpy, and the IK model's minimizer against a numpy
minimizer (tests/reference/model_minimizer_reference.py) on a numpy model written from eq. 4'. Also: where numba caches."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from linkopt.analysis._kernels import minimize_ik_model_k
from linkopt.io import load_mechanism
from linkopt.jit import cache_dir
from constraints_reference import evaluate_reference
from linkopt.kinematics import (
    State,
    difference,
    evaluate,
    layout,
    retract,
    solve_forward,
    solve_forward_path,
)
from linkopt.model.spatial import quat_exp, quat_multiply
from linkopt.solvers import (
    levenberg_marquardt,
    min_singular_triplet_k,
    sigma_min_k,
    solve_spd_k,
)
from model_minimizer_reference import minimize_model

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted((ROOT / "mechanisms").glob("*.yaml")) + sorted((ROOT / "mechanisms" / "optimized").glob("*.yaml"))


def _random_state(rng, n, spread=0.05):
    q = rng.normal(size=(n, 4))
    return State(rng.normal(size=(n, 3)) * spread, q / np.linalg.norm(q, axis=1, keepdims=True))


@pytest.mark.parametrize("path", FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_compiled_constraints_equal_the_numpy_reference(path):
    mech = load_mechanism(path)
    rng = np.random.default_rng(11)
    for kind in ("fk", "bk"):
        lay = layout(mech, kind)
        for _ in range(5):
            s = _random_state(rng, mech.n_bodies)
            targets = rng.normal(size=len(lay.target_rows))
            C, J = evaluate(lay, s, targets)
            Cr, Jr = evaluate_reference(lay, s, targets)
            assert C.shape == (lay.m,) and J.shape == (lay.m, lay.n)
            np.testing.assert_allclose(C, Cr, rtol=0, atol=1e-13)
            np.testing.assert_allclose(J, Jr, rtol=0, atol=1e-12)
            C0, none = evaluate(lay, s, None, jac=False)
            assert none is None
            np.testing.assert_allclose(C0, evaluate_reference(lay, s, None)[0], rtol=0, atol=1e-13)


def test_compiled_retraction_is_the_exponential_map():
    mech = load_mechanism(ROOT / "mechanisms" / "neck_3dof.yaml")
    rng = np.random.default_rng(5)
    for scale in (1e-9, 1e-3, 0.5, 2.0):
        s = _random_state(rng, mech.n_bodies)
        d = rng.normal(size=6 * mech.n_bodies) * scale
        r = retract(mech, s, d)
        dth = d.reshape(-1, 6)[:, 3:]
        q = quat_multiply(quat_exp(dth), s.quaternions)
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        np.testing.assert_allclose(r.positions, s.positions + mech.reference_length * d.reshape(-1, 6)[:, :3],
                                   atol=1e-15)
        np.testing.assert_allclose(r.quaternions, q, atol=1e-15)
        if scale < 1:  # within π of each other: the difference inverts the step
            np.testing.assert_allclose(difference(mech, r, s), d, atol=1e-12 * max(1.0, scale))


@pytest.mark.parametrize("name", ["five_bar.yaml", "neck_2dof.yaml", "neck_3dof.yaml", "jansen_2motor.yaml"])
def test_compiled_levenberg_marquardt_follows_the_python_solver(name):
    mech = load_mechanism(ROOT / "mechanisms" / name)
    lay = layout(mech, "fk")
    scale = 1.0 / mech.motor_scales()
    a0 = np.full(mech.n_motors, 5.0) * scale
    s0 = solve_forward_path(mech, a0).x
    rng = np.random.default_rng(2)
    for _ in range(4):
        a1 = a0 + rng.uniform(-3, 3, mech.n_motors) * scale
        res = solve_forward(mech, a1, start=s0)
        ref = levenberg_marquardt(lambda x, jac: evaluate_reference(lay, x, a1), lambda x, d: retract(mech, x, d), s0)
        assert res.success and ref.success
        assert (res.status, res.nit, res.nfev) == (ref.status, ref.nit, ref.nfev)
        assert np.abs(difference(mech, res.x, ref.x)).max() < 1e-11
        assert res.residual <= 1e-12


def test_sigma_min_and_its_vectors_against_the_svd():
    rng = np.random.default_rng(7)
    for ratio in (1.0, 1e-2, 1e-4, 1e-6, 0.0):
        U, _ = np.linalg.qr(rng.normal(size=(27, 24)))
        V, _ = np.linalg.qr(rng.normal(size=(24, 24)))
        s = np.sort(rng.uniform(0.5, 3.0, 24))[::-1]
        s[-1] = ratio * s[0]
        J = (U * s) @ V.T
        ref = np.linalg.svd(J, compute_uv=False)[-1]
        sig, u, v = min_singular_triplet_k(J)
        assert sigma_min_k(J) == sig
        assert abs(sig - ref) <= 1e-11 * max(ref, 1e-300) + 1e-14  # ‖Jv‖, not √λ: no squared condition number
        np.testing.assert_allclose(J @ v, sig * u, atol=1e-12)
        np.testing.assert_allclose(J.T @ u, sig * v, atol=1e-9 * s[0])
        assert abs(np.linalg.norm(v) - 1.0) < 1e-12
    assert sigma_min_k(rng.normal(size=(3, 5))) == 0.0  # fewer rows than columns: rank-deficient


def test_spd_solve_equals_numpy_and_refuses_an_indefinite_matrix():
    rng = np.random.default_rng(3)
    for n in (1, 6, 24, 42):
        J = rng.normal(size=(n + 3, n))
        A = J.T @ J + 1e-3 * np.eye(n)
        b = rng.normal(size=n)
        x, ok = solve_spd_k(A, b)
        assert ok
        np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-10, atol=1e-12)
    x, ok = solve_spd_k(np.diag([1.0, -1.0]), np.ones(2))
    assert not ok and np.all(x == 0)


def test_lapack_kernels_equal_numpy_and_flag_failures():
    """dgesv, dgelsd, dgesdd and dsyevd called by symbol (no numba np.linalg): numpy's results, and a flag (never
    an exception) for a singular or non-finite system."""
    from linkopt.solvers._kernels import eigh_k, lstsq_k, solve_k, solve_matrix_k, svd_k

    rng = np.random.default_rng(5)
    for m, n in ((3, 3), (9, 6), (42, 42), (50, 42)):
        A = rng.normal(size=(m, n))
        B = rng.normal(size=(m, 4))
        x, ok = lstsq_k(A, B, 1e-15 * max(m, n))
        assert ok and x.shape == (n, 4) and x.flags.c_contiguous
        np.testing.assert_allclose(x, np.linalg.lstsq(A, B, rcond=1e-15 * max(m, n))[0], rtol=1e-9, atol=1e-12)
        U, S, Vt, ok = svd_k(A)
        U0, S0, Vt0 = np.linalg.svd(A, full_matrices=False)
        assert ok and U.shape == U0.shape and Vt.shape == Vt0.shape
        np.testing.assert_allclose(S, S0, rtol=1e-12)
        np.testing.assert_allclose(U * S @ Vt, A, atol=1e-12 * S0[0])
        M = A.T @ A
        w, V, ok = eigh_k(M)
        assert ok and V.flags.f_contiguous
        np.testing.assert_allclose(w, np.linalg.eigvalsh(M), rtol=1e-9, atol=1e-12 * w[-1])
        np.testing.assert_allclose(M @ V, V * w, atol=1e-10 * w[-1])
        X, ok = solve_matrix_k(M + np.eye(n), A.T @ B)
        assert ok and X.flags.f_contiguous
        np.testing.assert_allclose(X, np.linalg.solve(M + np.eye(n), A.T @ B), rtol=1e-9, atol=1e-12)
        x1, ok = solve_k(M + np.eye(n), B[:n, 0].copy())
        assert ok
        np.testing.assert_allclose(x1, np.linalg.solve(M + np.eye(n), B[:n, 0]), rtol=1e-9, atol=1e-12)
    singular = np.array([[1.0, 2.0], [2.0, 4.0]])
    assert not solve_k(singular, np.ones(2))[1] and not solve_matrix_k(singular, np.ones((2, 1)))[1]
    bad = np.array([[1.0, np.nan], [0.0, 1.0]])
    x, ok = solve_k(bad, np.ones(2))
    assert not ok and np.all(x == 0)


@pytest.mark.parametrize("path", FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_sparse_gram_and_inverse_iteration_against_the_svd(path):
    """(SP1) JᵀJ from the nonzeros equals the dense product; (SP2) from the singular vector of a pose one step
    away gives σ_min of the SVD and eq. 2 in use, on every shipped mechanism's FK Jacobian at random poses."""
    from linkopt.solvers import gram_sparse_k, sensitivity_k, sensitivity_sigma_k

    mech = load_mechanism(path)
    lay = layout(mech, "fk")
    rng = np.random.default_rng(11)
    G = np.ascontiguousarray(lay.G)
    for _ in range(3):
        s = _random_state(rng, mech.n_bodies)
        a = rng.uniform(-0.3, 0.3, mech.n_motors)
        J = evaluate(lay, s, a)[1]
        assert np.abs(gram_sparse_k(J) - J.T @ J).max() <= 1e-14 * np.abs(J.T @ J).max()
        if J.shape[0] < J.shape[1]:
            continue
        sv = np.linalg.svd(J, compute_uv=False)
        if sv[-1] < 1e-6 * sv[0]:
            continue
        J0 = evaluate(lay, retract(mech, s, 1e-3 * rng.normal(size=6 * mech.n_bodies)), a)[1]
        v0 = min_singular_triplet_k(J0)[2]
        dsdv, sig, u, v, iters, ok = sensitivity_sigma_k(J, G, v0, 60, 1e-13)
        assert ok, (iters, sv[-2:])
        assert sig == pytest.approx(sv[-1], rel=1e-11) and np.allclose(J @ v, sig * u, atol=1e-12 * sv[0])
        ref = sensitivity_k(J, G)  # both solve the normal equations: they agree to their conditioning, ε κ²
        assert np.abs(dsdv - ref).max() <= 100 * np.finfo(float).eps * (sv[0] / sv[-1]) ** 2 * np.abs(ref).max()


def test_inverse_iteration_refuses_a_singular_jacobian():
    from linkopt.solvers import sensitivity_sigma_k

    J = np.eye(4)[:, [0, 1, 2, 2]]  # two equal columns: JᵀJ singular, no Cholesky factor
    assert not sensitivity_sigma_k(J, np.ones((4, 1)), np.ones(4), 10, 1e-13)[5]


def _numpy_ik_model(C, Jr, full, sf, sb, cf, gb, am, ap):
    """m(δ) of eq. 4' written out in numpy (the culled metric f_c of eq. 7 by its definition)."""

    def fc3(x):
        if x <= am:
            return 0.0, 0.0, 0.0
        X = (x - am) / (ap - am)
        if X >= 1:
            return x, 1.0, 0.0
        p = 10 * X**3 - 15 * X**4 + 6 * X**5
        dp = (30 * X**2 - 60 * X**3 + 30 * X**4) / (ap - am)
        d2p = (60 * X - 180 * X**2 + 120 * X**3) / (ap - am) ** 2
        return x * p, p + x * dp, 2 * dp + x * d2p

    def model(d):
        r = C + Jr @ d
        val, g, H = 0.5 * r @ r, Jr.T @ r, Jr.T @ Jr
        if not full:
            return val, g, H
        qf, lb = sf * sf + cf @ d, sb + gb @ d
        if qf <= 0 or lb <= 0:
            return math.inf, None, None
        F = qf**-0.5 + 1 / lb
        dF = -0.5 * qf**-1.5 * cf - gb / lb**2
        d2F = 0.75 * qf**-2.5 * np.outer(cf, cf) + 2 * np.outer(gb, gb) / lb**3
        f0, f1, f2 = fc3(F)
        return val + f0, g + f1 * dF, H + max(f2, 0.0) * np.outer(dF, dF) + f1 * d2F

    return model


def test_compiled_ik_model_minimizer_equals_minimize_model():
    rng = np.random.default_rng(9)
    for trial in range(30):
        k = 2 + trial % 2
        C, Jr = rng.normal(size=8), rng.normal(size=(8, k))
        full = trial % 3 != 0
        sf, sb = rng.uniform(0.05, 0.3, 2)
        cf, gb = rng.normal(size=k) * 0.05, rng.normal(size=k) * 0.1
        am = 1.0 / sf + 1.0 / sb - rng.uniform(-2, 4)  # around f_sing at δ = 0: the barrier active or not
        ap = am + 5.0
        lo, hi = -rng.uniform(0.01, 0.2, k), rng.uniform(0.01, 0.2, k)
        d, pred = minimize_ik_model_k((C, Jr, full, float(sf), float(sb), cf, gb, float(am), float(ap)), lo, hi, 30)
        dr, pr = minimize_model(_numpy_ik_model(C, Jr, full, sf, sb, cf, gb, am, ap), lo, hi)
        # the same iterates up to rounding: where the minimum is flat, where the iteration stops
        # differs by ~1e-10 (of a box of ~0.1) while the decrease agrees to 1e-14
        np.testing.assert_allclose(d, dr, rtol=0, atol=1e-9)
        assert pred == pytest.approx(pr, rel=1e-12, abs=1e-15)
        assert np.all(d >= lo) and np.all(d <= hi) and pred >= 0


def test_numba_caches_in_the_user_cache_folder(tmp_path):
    import numba

    assert cache_dir() is not None and Path(numba.config.CACHE_DIR) == cache_dir()
    env = dict(os.environ, LINKOPT_CACHE_DIR=str(tmp_path / "kernels"))
    env.pop("NUMBA_CACHE_DIR", None)
    code = ("import numba, linkopt.jit as j; print(j.cache_dir()); print(numba.config.CACHE_DIR); "
            "print(j.kernels_ready()); j.mark_kernels_ready(); print(j.kernels_ready())")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    lines = out.stdout.split()
    assert lines[:2] == [str(tmp_path / "kernels")] * 2
    assert lines[2:] == ["False", "True"]  # the stamp that spares the next run its compile message
