r"""Compiled kernels of the kinematics hot path (numba): constraints, retraction, LM, the
continuation step and the loops made of it. The Python functions of `constraints`, `state`,
`solve` and `continuation` are thin wrappers over these; the equations are theirs:

    β_k = f_k·g_k − c_k − τ_k t_{i_k},  f = R_F u,  g = γ(x_B − x_A) + R_B r^B − R_A r^A     (B1)
    angle rows  sign·atan2(y, x) − t wrapped to [−π, π),  x = √(x1² + x2²) where given      (P4)
    ∂β/∂x̃_B = Lγ f = −∂β/∂x̃_A,  ∂β/∂θ_B = G_B × f,  ∂β/∂θ_A = f × (G_A + [F = A] g)
    retract (T2): x ← x + L δx̃,  q ← normalize(exp(δθ) ⊗ q);  difference: its inverse
    LM (LM1): (JᵀJ + λI) δ = −Jᵀr, Nielsen's λ update (Nielsen 1999; its Python twin: `solvers.least_squares`)
    continuation step (K1-K5) and path / `Continuation` loops (K6), continuation.py

The kernels take a few tuples, each unpacked into named locals at the kernel's top (plain tuples:
numba types them by its fast fingerprint path, where a namedtuple argument costs a microsecond
more per call; one numba type each, so one compilation per kernel):

* ``system`` — a constraint system, `constraints.Layout.packed`: ``(ki, kf, ai, af, nd, L, nt)``:
  ``ki (K, 4)`` int64 ``[F, A, B, target]`` per base row (body index n = the ground, target index
  ``nt`` = none), ``kf (K, 12)`` ``[u, r^A, r^B, γ, c, τ]``, ``ai (na, 4)`` int64
  ``[y, x1, x2 (−1: none), target]`` base-row indices of the angle rows, ``af (na,)`` their signs,
  ``nd`` the number of direct rows, ``L`` the reference length, ``nt`` the number of targets;
* ``pose`` — a state, ``(pos (n, 3), quat (n, 4) [w, x, y, z])``; targets are ``tg (nt,)`` SI;
* ``rules`` — a continuation step's rules (`StepRules`): ``(β, κ, Δ_s, ℓ_max, ℓ_min, tol, iters)``,
  iters the corrector's budget; ``settings`` — a Levenberg–Marquardt solve's ``(tol, gtol, max_iter,
  λ0, max_step)``;
* ``tangent`` — how a step predicts (K1): ``(dsdv, use_dsdv, J, G)``, by ``dsdv`` if ``use_dsdv``,
  else by the normal equations of J, G; ``segment`` — the targets' straight line ``(start, end, step,
  length)``, step = end − start, length its homogenized length.
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit
from ..solvers import all_finite_k, sensitivity_k, sigma_min_k, solve_k, solve_spd_k

__all__ = [
    "constraints_k",
    "yes_k",
    "retract_k",
    "difference_k",
    "lm_k",
    "step_k",
    "walk_k",
    "continue_k",
]



@njit
def yes_k():
    """True as a plain bool: a literal True or False passed to a kernel from another would compile a
    second specialization of it (numba types a constant argument, and a function returning one, as a literal)."""
    return math.isfinite(0.0)


@njit
def _no():
    return not yes_k()


@njit(inline=True)
def _rotations(quat):
    """R(q) per body ``(n + 1, 3, 3)``, the ground's identity last."""
    n = quat.shape[0]
    R = np.zeros((n + 1, 3, 3))
    for i in range(n):
        w, x, y, z = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
        R[i, 0, 0] = w * w + x * x - y * y - z * z
        R[i, 0, 1] = 2.0 * (x * y - w * z)
        R[i, 0, 2] = 2.0 * (x * z + w * y)
        R[i, 1, 0] = 2.0 * (x * y + w * z)
        R[i, 1, 1] = w * w - x * x + y * y - z * z
        R[i, 1, 2] = 2.0 * (y * z - w * x)
        R[i, 2, 0] = 2.0 * (x * z - w * y)
        R[i, 2, 1] = 2.0 * (y * z + w * x)
        R[i, 2, 2] = w * w - x * x - y * y + z * z
    R[n, 0, 0] = R[n, 1, 1] = R[n, 2, 2] = 1.0
    return R


@njit(inline=True)
def _wrap(x):
    return (x + math.pi) % (2.0 * math.pi) - math.pi


@njit
def constraints_k(system, pose, tg, want_jac):
    """(B1), (P4) of the ``system`` at the ``pose``: ``(C (m,), J (m, 6n))`` (J is ``(0, 6n)`` unless ``want_jac``)."""
    ki, kf, ai, af, nd, L, _ = system
    pos, quat = pose
    K, na, n = ki.shape[0], ai.shape[0], pos.shape[0]
    nt = tg.shape[0]
    R = _rotations(quat)
    X = np.zeros((n + 1, 3))
    for i in range(n):  # loops, not slice assignments: those compile a shape-formatting error message
        X[i, 0], X[i, 1], X[i, 2] = pos[i, 0], pos[i, 1], pos[i, 2]
    beta = np.empty(K)
    Jb = np.zeros((K if want_jac else 0, 6 * n))
    f, g, gA, gB = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    for k in range(K):
        F, A, B, t = ki[k, 0], ki[k, 1], ki[k, 2], ki[k, 3]
        gamma = kf[k, 9]
        for i in range(3):
            f[i] = R[F, i, 0] * kf[k, 0] + R[F, i, 1] * kf[k, 1] + R[F, i, 2] * kf[k, 2]
            gA[i] = R[A, i, 0] * kf[k, 3] + R[A, i, 1] * kf[k, 4] + R[A, i, 2] * kf[k, 5]
            gB[i] = R[B, i, 0] * kf[k, 6] + R[B, i, 1] * kf[k, 7] + R[B, i, 2] * kf[k, 8]
            g[i] = gamma * (X[B, i] - X[A, i]) + gB[i] - gA[i]
        tv = tg[t] if t < nt else 0.0
        beta[k] = f[0] * g[0] + f[1] * g[1] + f[2] * g[2] - kf[k, 10] - kf[k, 11] * tv
        if want_jac:
            lg = L * gamma
            fa = 1.0 if F == A else 0.0
            p0, p1, p2 = gA[0] + fa * g[0], gA[1] + fa * g[1], gA[2] + fa * g[2]
            if A < n:  # the ground's columns are dropped
                for i in range(3):
                    Jb[k, 6 * A + i] = -lg * f[i]
                Jb[k, 6 * A + 3] = f[1] * p2 - f[2] * p1
                Jb[k, 6 * A + 4] = f[2] * p0 - f[0] * p2
                Jb[k, 6 * A + 5] = f[0] * p1 - f[1] * p0
            if B < n:
                for i in range(3):
                    Jb[k, 6 * B + i] = lg * f[i]
                Jb[k, 6 * B + 3] = gB[1] * f[2] - gB[2] * f[1]
                Jb[k, 6 * B + 4] = gB[2] * f[0] - gB[0] * f[2]
                Jb[k, 6 * B + 5] = gB[0] * f[1] - gB[1] * f[0]
    C = np.empty(nd + na)
    for k in range(nd):
        C[k] = beta[k]
    J = np.empty((nd + na if want_jac else 0, 6 * n))
    if want_jac:
        for k in range(nd):
            for c in range(6 * n):
                J[k, c] = Jb[k, c]
    for a in range(na):
        y, x1 = beta[ai[a, 0]], beta[ai[a, 1]]
        has2 = ai[a, 2] >= 0
        x2 = beta[ai[a, 2]] if has2 else 0.0
        x = math.sqrt(x1 * x1 + x2 * x2) if has2 else x1
        C[nd + a] = _wrap(af[a] * math.atan2(y, x) - tg[ai[a, 3]])
        if want_jac:
            den = af[a] / (x * x + y * y)
            if has2:  # ∂x = (x1 ∂x1 + x2 ∂x2)/x
                sx = 1.0 / (x if x != 0.0 else 1.0)
                cy, c1, c2 = den * x, -den * y * (x1 * sx), -den * y * x2 * sx
                for c in range(6 * n):
                    J[nd + a, c] = cy * Jb[ai[a, 0], c] + c1 * Jb[ai[a, 1], c] + c2 * Jb[ai[a, 2], c]
            else:
                for c in range(6 * n):
                    J[nd + a, c] = (den * x) * Jb[ai[a, 0], c] - (den * y) * Jb[ai[a, 1], c]
    return C, J


@njit(inline=True)
def _hamilton(p0, p1, p2, p3, q0, q1, q2, q3):
    """p ⊗ q, its terms paired so that q ⊗ q̄ has an exactly zero vector part."""
    w = (p0 * q0 - p1 * q1) - (p2 * q2 + p3 * q3)
    x = (p1 * q0 + p0 * q1) + (p2 * q3 - p3 * q2)
    y = (p2 * q0 + p0 * q2) + (p3 * q1 - p1 * q3)
    z = (p3 * q0 + p0 * q3) + (p1 * q2 - p2 * q1)
    return w, x, y, z


@njit
def retract_k(pose, delta, L):
    """(T2) for a homogenized tangent step ``delta (6n,)``: the new ``pose``."""
    pos, quat = pose
    n = pos.shape[0]
    P = np.empty((n, 3))
    Q = np.empty((n, 4))
    for i in range(n):
        for j in range(3):
            P[i, j] = pos[i, j] + L * delta[6 * i + j]
        d0, d1, d2 = delta[6 * i + 3], delta[6 * i + 4], delta[6 * i + 5]
        th2 = d0 * d0 + d1 * d1 + d2 * d2
        th = math.sqrt(th2)
        k = 0.5 - th2 / 48.0 if th < 1e-6 else math.sin(0.5 * th) / th
        p0, p1, p2, p3 = math.cos(0.5 * th), k * d0, k * d1, k * d2
        q0, q1, q2, q3 = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
        w, x, y, z = _hamilton(p0, p1, p2, p3, q0, q1, q2, q3)
        nq = math.sqrt(w * w + x * x + y * y + z * z)
        Q[i, 0], Q[i, 1], Q[i, 2], Q[i, 3] = w / nq, x / nq, y / nq, z / nq
    return P, Q


@njit
def difference_k(pose1, pose0, L):
    """The homogenized δ ``(6n,)`` with retract(pose0, δ) = pose1 (shortest rotations)."""
    (pos1, quat1), (pos0, quat0) = pose1, pose0
    n = pos1.shape[0]
    out = np.empty(6 * n)
    for i in range(n):
        for j in range(3):
            out[6 * i + j] = (pos1[i, j] - pos0[i, j]) / L
        p0, p1, p2, p3 = quat1[i, 0], quat1[i, 1], quat1[i, 2], quat1[i, 3]
        q0, q1, q2, q3 = quat0[i, 0], -quat0[i, 1], -quat0[i, 2], -quat0[i, 3]
        w, x, y, z = _hamilton(p0, p1, p2, p3, q0, q1, q2, q3)
        if w < 0:
            w, x, y, z = -w, -x, -y, -z
        vn = math.sqrt(x * x + y * y + z * z)
        k = 2.0 * math.atan2(vn, w) / vn if vn > 1e-300 else 2.0
        out[6 * i + 3], out[6 * i + 4], out[6 * i + 5] = x * k, y * k, z * k
    return out


@njit(inline=True)
def _amax(v):
    m = 0.0
    for x in v.ravel():
        if abs(x) > m or x != x:
            m = abs(x)
    return m


@njit
def lm_k(system, pose, tg, settings):
    """Levenberg–Marquardt (LM1) on C(tg, s) = 0 from ``pose``, by ``settings`` (``max_step ≤ 0``: no cap).
    Returns ``(pose, status, residual, cost, nit, nfev, r, J)`` (status: `linkopt.solvers.STATUS`)."""
    tol, gtol, max_iter, lam0, max_step = settings
    L = system[5]
    r, J = constraints_k(system, pose, tg, yes_k())
    nfev = 1
    if not all_finite_k(r):
        return pose, 4, np.inf, np.inf, 0, nfev, r, J
    cost = 0.5 * np.dot(r, r)
    lam, nu, it, status = -1.0, 2.0, 0, 1
    n = J.shape[1]
    while True:
        res = _amax(r)
        if res <= tol:
            status = 0
            break
        if it >= max_iter:
            status = 1
            break
        Jt = np.ascontiguousarray(J.T)
        g = Jt @ r
        gmax = _amax(g)
        if gmax <= gtol * res:
            status = 2
            break
        A = Jt @ J
        dmax = 0.0
        for i in range(n):
            dmax = max(dmax, A[i, i])
        if lam < 0:
            lam = lam0 * max(1.0, dmax)
        it += 1
        while True:
            M = A.copy()
            for i in range(n):
                M[i, i] += lam
            delta, ok = solve_spd_k(M, -g)
            rho = -1.0
            if ok:
                big = _amax(delta)
                if max_step > 0 and big > max_step:
                    delta *= max_step / big
                new = retract_k(pose, delta, L)
                r_new, J_new = constraints_k(system, new, tg, yes_k())
                nfev += 1
                cost_new = 0.5 * np.dot(r_new, r_new) if all_finite_k(r_new) else np.inf
                pred = -np.dot(g, delta) - 0.5 * np.dot(delta, A @ delta)
                rho = (cost - cost_new) / pred if pred > 0 else -1.0
            if rho > 0:
                pose, cost, r, J = new, cost_new, r_new, J_new
                lam *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
                nu = 2.0
                break
            lam *= nu
            nu *= 2.0
            if lam > 1e16 * max(1.0, dmax):
                status = 2 if gmax <= 1e-8 else 3
                return pose, status, res, cost, it, nfev, r, J
    return pose, status, _amax(r), cost, it, nfev, r, J


@njit
def step_k(system, pose, dv, tg, rules, tangent, tol, exempt):
    """One continuation step (K1-K5) by ``dv`` to the targets ``tg``: predicted by the ``tangent`` (``dsdv @ dv``
    if ``use_dsdv``, else the normal equations of J, G). Returns ``(accepted, corrected, pose, status,
    residual, cost, nit, nfev, J)`` (``corrected``: the corrector ran; the pose is its result)."""
    beta, kappa, max_state_step, max_step, min_step, rule_tol, iters = rules
    dsdv, use_dsdv, J, G = tangent
    L = system[5]
    if use_dsdv:
        pred = dsdv @ dv
    else:
        Jt = np.ascontiguousarray(J.T)
        pred, ok = solve_k(Jt @ J, Jt @ (G @ dv))
        if ok:
            pred = -pred
        else:
            pred[:] = np.inf
    pred_norm = _amax(pred)
    if not (pred_norm <= max_state_step or exempt):
        return False, False, pose, 1, np.inf, np.inf, 0, 0, J
    guess = retract_k(pose, pred, L)
    new, status, res, cost, nit, nfev, r, J1 = lm_k(system, guess, tg, (tol, 1e-10, iters, 1e-8, max_state_step))
    if status != 0:
        return False, True, new, status, res, cost, nit, nfev, J1
    corr = _amax(difference_k(new, guess, L))
    moved = _amax(difference_k(new, pose, L))
    ok = corr <= max(kappa * pred_norm, 1e-9) and moved <= 1.5 * max_state_step
    return ok, True, new, status, res, cost, nit, nfev, J1


@njit
def walk_k(system, pose, J, sig, segment, G, rules, max_steps, min_sigma):
    """The path loop of `continuation.follow_path` (K6, step halving and doubling) from an assembled
    ``pose`` with Jacobian J and σ_min ``sig`` at the ``segment``'s start, along start + t step.
    Returns ``(pose, J, sig, t, status, reason, steps, rejected, nit, nfev)``; reason 0 done, 1 below the
    σ floor, 2 step budget, 3 at a singular configuration, 4 could not continue."""
    beta, kappa, max_state_step, max_step, lmin, tol, iters = rules
    start, end, step, total = segment
    h = h_max = min(1.0, max_step / total)
    t, steps, rejected, nit, nfev, status, reason = 0.0, 0, 0, 0, 0, 0, 0
    dummy = np.zeros((1, 1))
    while t < 1.0:
        if sig < min_sigma:
            status, reason = 1, 1
            break
        if steps + rejected >= max_steps:
            status, reason = 2, 2
            break
        t1 = min(1.0, t + h)
        if h * total > beta * sig * (1.0 + 1e-9):
            if beta * sig < lmin:
                status, reason = 1, 3
                break
            h = beta * sig / total
            continue
        ok, ran, new, st, rs, cs, it, nf, J1 = step_k(system, pose, (t1 - t) * step, start + t1 * step, rules,
                                                      (dummy, _no(), J, G), tol, h * total <= lmin)
        nit += it
        nfev += nf
        if ok:
            pose, J, t = new, J1, t1
            sig = sigma_min_k(J)
            steps += 1
            if it <= 3:
                h = min(2.0 * h, h_max)
            continue
        rejected += 1
        h *= 0.5
        if h * total < lmin:
            status, reason = 1, 4
            break
    return pose, J, sig, t, status, reason, steps, rejected, nit, nfev


@njit
def continue_k(system, pose, sig, dsdv, segment, G, rules, carry_tol, fast_steps):
    """The reusing steps of `Continuation` from the accepted (start, pose) towards the ``segment``'s end,
    reusing σ_min and ds/dv. Returns ``(t, pose, done, J)``: ``done`` when the end was reached (J there)."""
    beta, kappa, max_state_step, max_step, min_step, tol, iters = rules
    start, end, step, total = segment
    t = 0.0
    J = np.zeros((0, 6 * pose[0].shape[0]))
    for _ in range(fast_steps):
        if beta * sig < min_step:
            break
        h = min(1.0 - t, beta * sig / total, max_step / total)
        t1 = 1.0 if t + h >= 1.0 - 1e-12 else t + h
        target = end if t1 == 1.0 else start + t1 * step
        ok, ran, new, st, rs, cs, it, nf, J1 = step_k(system, pose, (t1 - t) * step, target, rules, (dsdv, yes_k(), J, G),
                                                      tol if t1 == 1.0 else carry_tol, _no())
        if not ok:
            break
        pose, t = new, t1
        if t1 == 1.0:
            return t, pose, True, J1
        sig = sigma_min_k(J1)
        dsdv = sensitivity_k(J1, G)
    return t, pose, False, J
