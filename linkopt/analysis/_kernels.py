r"""Compiled kernels of the samplers (numba): the local quantities at a state (`local`), the
derivatives of σ_min (G1), the adversarial objective at a trial point (eq. 5), and the minimizer of
the IK sample's model (eq. 4', T1).

    J_F = ∂C_FK/∂s, J_B = ∂C_BK/∂s,  ds/da = −(J_FᵀJ_F)⁻¹ J_Fᵀ G (eq. 2),  σ_F, σ_B = σ_min  (LQ)
    ∂σ/∂t_i = uᵀ (J(s ⊕ h D_i) − J) w / h,   h = 10⁻⁷ / ‖D_i‖∞                         (G1)
    m(δ) = ½‖C + J_r δ‖² + f_c(F(δ)),  F(δ) = 1/√(σ_F² + c_F·δ) + 1/(σ_B + g_B·δ)          (4')
    c_F = 2σ_F ∂σ_F/∂ã;  f_c the culled metric (eq. 7) between α− and α+

`local_k`: (LQ), (G1) on request and, at an adversarial trial point, F of eq. 5 and ∂F/∂ã in the same call
(`samples.adversarial_value`'s operations in its order: its bits). `minimize_ik_model_k` is (TR1) of
`solvers.trust_region` (projected Newton with backtracking) on `samples._IKModel` (``full`` False: no singular term).
The FK and BK systems come as the kinematics kernels' ``system`` tuples and the state as a ``pose``
(`linkopt.kinematics` ``_kernels`` docstring); a Jacobian with σ_min's singular vectors as a ``singular``
tuple ``(J, u, w)`` (u, w empty: none), the model of eq. 4' as a ``model`` tuple ``(C, J_r, full, σ_F,
σ_B, c_F, g_B, α−, α+)`` (``full``: the singular term is in). Each is unpacked into named locals at
the kernel's top. Shapes: C (m,), J_r (m, k), δ (k,) homogenized motors, D (6n, k).

The physical measures' kernels (clearances and efforts, issue 22) are in `_physical_measure_kernels`.
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit
from ..kinematics import constraints_k, retract_k, yes_k
from ..solvers import eigh_k, min_singular_triplet_k, sensitivity_k

__all__ = ["local_k", "sigma_gradients_k", "culled3_k", "ik_model_k", "minimize_ik_model_k", "tangent_step_k"]

_FD_STEP = 1e-7  # tangent step of the forward differences of J in (G1) and of the efforts (EF1)


@njit
def local_k(fk, bk, pose, a, G, Jf, Jb, v, grad, adv):
    """(LQ) at ``pose``, motors ``a``, homogenization ``v``: ``(Jf, Jb, ds/da, ds/dã, (σ_F, u_F, w_F), (σ_B, u_B,
    w_B), (∂σ_F/∂ã, ∂σ_B/∂ã), (F, ∂F/∂ã, b))``, σ_min's vectors empty where J has fewer rows than columns (σ = 0);
    a Jacobian given (with rows) is used as it is. (G1) if ``grad``, and eq. 5 if ``adv`` is on (else empty)."""
    on = adv[0]
    if Jf.shape[0] == 0:
        Jf = constraints_k(fk, pose, a, yes_k())[1]
    C = np.zeros(0)
    if Jb.shape[0] == 0:
        C, Jb = constraints_k(bk, pose, np.zeros(bk[6]), yes_k())
    elif on:
        C = constraints_k(bk, pose, np.zeros(bk[6]), not yes_k())[0]
    dsda = sensitivity_k(Jf, G)
    dsdat = dsda / v
    tf, tb, E = _triplet(Jf), _triplet(Jb), np.zeros(0)
    gf, gb = sigma_gradients_k(fk, bk, pose, dsdat, (Jf, tf[1], tf[2]), (Jb, tb[1], tb[2])) if grad or on else (E, E)
    F, gF, b = _adversarial_k(adv, a, v, tf[0], tb[0], gf, gb, C, Jb, dsdat) if on else (math.inf, E, E)
    return Jf, Jb, dsda, dsdat, tf, tb, (gf, gb), (F, gF, b)


@njit(inline=True)
def _triplet(J):
    if J.shape[0] < J.shape[1]:
        return 0.0, np.zeros(0), np.zeros(0)
    return min_singular_triplet_k(J)


@njit(inline=True)
def _adversarial_k(adv, a, v, sf, sb, gf, gb, C, Jb, dsdat):
    """F of eq. 5, ∂F/∂ã and b at ``a`` from σ's, (G1), the BK C and J (R2 summed in numpy's order below 8
    entries: an end effector has at most 6; σ ** two, two = 2.0 at run time: CPython's σ**2 is libm's pow, not
    always σ·σ, and a constant exponent would be folded into σ·σ)."""
    on, x_ik, rho, lower, upper, kb, M, w1, w2, at, ap, D2, two, rows, scale = adv
    n, d, m = a.shape[0], rows.shape[0], Jb.shape[1]
    f = (1.0 / sf if sf > 0 else math.inf) + (1.0 / sb if sb > 0 else math.inf)
    e = f - ap
    p0, p1 = (f, 1.0) if f >= ap else (ap + e - e * e * e / (3.0 * D2), 1.0 - e * e / D2)
    b, bg, dv, sel, bar = np.empty(d), np.empty(d), np.empty(n), np.empty((d, m)), 0.0
    for i in range(d):
        b[i] = C[rows[i]] / -scale[i]
        e1, e2 = math.exp(kb[i] * (b[i] - lower[i])), math.exp(kb[i] * (upper[i] - b[i]))
        bar += M * e1 + M * e2
        bg[i] = M * kb[i] * e1 - M * kb[i] * e2
        for j in range(m):
            sel[i, j] = Jb[rows[i], j] / -scale[i]
    for i in range(n):  # (ã − ã_IK)/ρ
        dv[i] = (a[i] * v[i] - x_ik[i]) / rho[i]
    F = p0 + w1 * at * 0.5 * np.dot(dv, dv) + w2 * at / M * bar
    g = np.zeros(0)
    if math.isfinite(F):  # then σ_F, σ_B > 0
        bdb = bg @ (sel @ dsdat)  # BLAS, as numpy's
        g = np.empty(n)
        for j in range(n):
            df = -(gf[j] / sf ** two) - gb[j] / sb ** two
            g[j] = p1 * df + w1 * at * dv[j] / rho[j] + w2 * at / M * bdb[j]
    return F, g, b


@njit(inline=True)
def tangent_step_k(pose, d, L):
    """A forward difference's step along the tangent ``d`` (6n,): ``(h, pose ⊕ h d)``, h = 10⁻⁷/‖d‖∞;
    ``(0, pose)`` for d = 0 (no derivative to take along it)."""
    nd = 0.0
    for x in d:
        nd = max(nd, abs(x))
    if nd == 0.0:
        return 0.0, pose
    h = _FD_STEP / nd
    return h, retract_k(pose, h * d, L)


@njit(inline=True)
def sigma_gradients_k(fk, bk, pose, D, f, b):
    """(G1) of σ_F and σ_B along each column of D ``(6n, k)``, given their ``singular`` tuples ``f``, ``b``:
    ``(∂σ_F/∂t, ∂σ_B/∂t)`` (a zero derivative where the vectors are empty)."""
    k = D.shape[1]
    gf, gb = np.zeros(k), np.zeros(k)
    Jf, uf, wf = f
    Jb, ub, wb = b
    okf, okb = uf.shape[0] > 0, ub.shape[0] > 0
    nf_zero, nb_zero, L = np.zeros(fk[6]), np.zeros(bk[6]), fk[5]
    for i in range(k):
        h, moved = tangent_step_k(pose, np.ascontiguousarray(D[:, i]), L)
        if h == 0.0:
            continue
        if okf:
            Jp = constraints_k(fk, moved, nf_zero, yes_k())[1]
            gf[i] = np.dot(uf, (Jp - Jf) @ wf) / h
        if okb:
            Jp = constraints_k(bk, moved, nb_zero, yes_k())[1]
            gb[i] = np.dot(ub, (Jp - Jb) @ wb) / h
    return gf, gb


@njit(inline=True)
def culled3_k(x, am, ap):
    """(f_c, f_c', f_c'') of eq. 7 at a scalar x, for α− = ``am``, α+ = ``ap`` (∞ gives (∞, 0, 0));
    `Thresholds.culled3` calls it too."""
    if x <= am:
        return 0.0, 0.0, 0.0
    if not math.isfinite(x):
        return math.inf, 0.0, 0.0
    w = ap - am
    X = (x - am) / w
    if X >= 1.0:
        return x, 1.0, 0.0
    p = X * X * X * (10.0 + X * (-15.0 + 6.0 * X))
    dp = 30.0 * X * X * (1.0 - X) ** 2 / w
    d2p = 60.0 * X * (1.0 - X) * (1.0 - 2.0 * X) / (w * w)
    return x * p, p + x * dp, 2.0 * dp + x * d2p


@njit
def ik_model_k(d, model, JtJ):
    """m(δ) of eq. 4' for the ``model`` (J_rᵀJ_r given) with its gradient and Hessian (value ∞ where a
    modelled σ reaches 0)."""
    C, Jr, full, sf, sb, cf, gb, am, ap = model
    r = C + Jr @ d
    g = np.ascontiguousarray(Jr.T) @ r
    if not full:
        return 0.5 * np.dot(r, r), g, JtJ.copy(), True
    qf = sf * sf + np.dot(cf, d)
    lb = sb + np.dot(gb, d)
    if qf <= 0.0 or lb <= 0.0:
        return math.inf, g, JtJ.copy(), False
    rf = 1.0 / math.sqrt(qf)
    F = rf + 1.0 / lb
    dF = -0.5 * rf / qf * cf - gb / (lb * lb)
    fc, fc1, fc2 = culled3_k(F, am, ap)
    H = JtJ.copy()
    if fc1 != 0.0 or fc2 != 0.0:
        g = g + fc1 * dF
        s2, q25, l3 = max(fc2, 0.0), qf ** 2.5, lb ** 3
        n = H.shape[0]
        for i in range(n):  # the outer products written out (np.outer compiles slowly), in the same order
            for j in range(n):
                H[i, j] = H[i, j] + s2 * (dF[i] * dF[j]) + fc1 * (0.75 * (cf[i] * cf[j]) / q25
                                                                 + 2.0 * (gb[i] * gb[j]) / l3)
    return 0.5 * np.dot(r, r) + fc, g, H, True


@njit
def minimize_ik_model_k(model, lo, hi, max_iter):
    """(TR1), projected Newton with backtracking, on the ``model`` over [lo, hi] ∋ 0: ``(δ, m(0) − m(δ))``."""
    n = lo.size
    Jr = model[1]
    JtJ = np.ascontiguousarray(Jr.T) @ Jr
    x = np.zeros(n)
    f0, g, H, _ = ik_model_k(x, model, JtJ)
    f = f0
    width = 0.0  # max(hi − lo), by a loop: np.max links numba's numpy-reductions module (see solvers)
    for i in range(n):
        width = max(width, hi[i] - lo[i])
    for _ in range(max_iter):
        free = np.empty(n, dtype=np.bool_)
        nfree = 0
        gmax = 0.0
        for i in range(n):
            free[i] = not ((x[i] <= lo[i] and g[i] > 0) or (x[i] >= hi[i] and g[i] < 0))
            if free[i]:
                nfree += 1
                gmax = max(gmax, abs(g[i]))
        if nfree == 0 or gmax == 0.0:
            break
        idx = np.nonzero(free)[0]
        Hf = np.empty((nfree, nfree))
        gf = np.empty(nfree)
        for a in range(nfree):
            gf[a] = g[idx[a]]
            for b in range(nfree):
                Hf[a, b] = H[idx[a], idx[b]]
        ev, V, _ = eigh_k(Hf)
        emax = 0.0
        for e in ev:
            emax = max(emax, abs(e))
        ev = np.maximum(np.abs(ev), 1e-12 * max(1.0, emax))
        pf = -(V @ ((np.ascontiguousarray(V.T) @ gf) / ev))
        p = np.zeros(n)
        for a in range(nfree):
            p[idx[a]] = pf[a]
        slope = np.dot(g, p)
        if slope >= 0.0:
            for i in range(n):
                p[i] = -g[i] if free[i] else 0.0
        t = 1.0
        accepted = False
        for _ in range(40):
            xn = np.minimum(np.maximum(x + t * p, lo), hi)
            fn, gn, Hn, ok = ik_model_k(xn, model, JtJ)
            if ok and fn <= f + 1e-4 * np.dot(g, xn - x) and fn < math.inf:
                accepted = True
                break
            t *= 0.5
        if not accepted:
            break
        step = 0.0
        for i in range(n):
            step = max(step, abs(xn[i] - x[i]))
        x, f, g, H = xn, fn, gn, Hn
        if step <= 1e-12 * max(1e-3, width):
            break
    return x, f0 - f
