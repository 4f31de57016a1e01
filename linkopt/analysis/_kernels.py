r"""Compiled kernels of the samplers (numba): the local quantities at a state (`local`), the
derivatives of σ_min (G1), the adversarial objective at a trial point (eq. 5), and the minimizer of
the IK sample's model (eq. 4', T1).

    J_F = ∂C_FK/∂s, J_B = ∂C_BK/∂s,  ds/da = −(J_FᵀJ_F)⁻¹ J_Fᵀ G (eq. 2),  σ_F, σ_B = σ_min  (LQ)
    ∂σ/∂t_i = uᵀ (J(s ⊕ h D_i) − J) w / h,   h = 10⁻⁷ / ‖D_i‖∞                         (G1)
    m(δ) = ½‖C + J_r δ‖² + f_c(F(δ)),  F(δ) = 1/√(σ_F² + c_F·δ) + 1/(σ_B + g_B·δ)          (4')
    c_F = 2σ_F ∂σ_F/∂ã;  f_c the culled metric (eq. 7) between α− and α+

`local_k`: (LQ), (G1) on request and, at an adversarial trial point, F of eq. 5 and ∂F/∂ã in the same call
(`samples.adversarial_value`'s operations in its order: its bits). `minimize_ik_model_k` is (TR1) of `solvers.trust_region` (projected Newton with backtracking) on that
model, the model being `samples._IKModel` (without the singular term when ``full`` is False).
The FK and BK systems come as the kinematics kernels' ``system`` tuples and the state as a ``pose``
(`linkopt.kinematics` ``_kernels`` docstring); a Jacobian with σ_min's singular vectors as a ``singular``
tuple ``(J, u, w)`` (u, w empty: none), the model of eq. 4' as a ``model`` tuple ``(C, J_r, full, σ_F,
σ_B, c_F, g_B, α−, α+)`` (``full``: the singular term is in). Each is unpacked into named locals at
the kernel's top. Shapes: C (m,), J_r (m, k), δ (k,) homogenized motors, D (6n, k).

The physical measures' kernels (issue 22; equations in `clearance` and `efforts`): segment–segment
distances of the capsule pairs at a state and their derivatives in the state, the motor efforts of a
load and their derivatives along ds/dã. The capsules come as a ``caps`` tuple ``(body, p0, p1, radius)``,
the load as a ``load`` tuple ``(B, torque?, vector, r)``.

Capsule k of body B_k has rest end points p0_k, p1_k (also its local coordinates, `linkopt.model.geometry`);
at a state its end points are P = x_B + R_B p (the ground's stay). For two segments
S1(s) = P0 + s (P1 − P0), S2(t) = Q0 + t (Q1 − Q0), s, t ∈ [0, 1]:

    d = min_{s,t} ‖S1(s) − S2(t)‖                                                       (CL1)

the minimum of a convex quadratic over the unit square: either its unconstrained minimizer, when
that lies inside (the lines' common perpendicular, solved only where the segments are not near
parallel: a e − b² > 10⁻¹² a e), or on an edge of the square, i.e. one segment's end point against the
other segment (the point's projection, clamped). The kernel takes the smallest of those five
candidates, which is exact for parallel and degenerate (point) segments too. The pair's clearance
is c = d − r1 − r2.

Derivative (envelope theorem: the optimal s, t do not move d to first order), with n = (c1 −
c2)/d the unit vector between the closest points c1 = S1(s*), c2 = S2(t*), in the homogenized
tangent δ = [δx/L, δθ] of body A (c1's) and B (c2's):

    ∂d/∂x̃_A = L n,   ∂d/∂θ_A = (c1 − x_A) × n,   ∂d/∂x̃_B = −L n,   ∂d/∂θ_B = −(c2 − x_B) × n   (CL2)

(δc = L δx̃ + δθ × (c − x) for a point c on a body turned by δθ); zero where d = 0.
Efforts (`efforts` (EF1)): with D = ds/da (6n × n_m) and the load on body B,
τ = −D_θᵀ T (a torque) or τ = −(L D_x − [R_B r]× D_θ)ᵀ F (a force at local point r); their
derivative along column i of ds/dã by a forward difference of τ(s) (J, and so ds/da, recomputed
at s ⊕ h D̃_i, h = 10⁻⁷/‖D̃_i‖∞).

Shapes: ``body`` (K,), ``p0, p1`` (K, 3), ``radius`` (K,), ``pairs`` (P, 2), ``pos`` (n, 3),
``quat`` (n, 4) [w, x, y, z]; out: clearances (P,), closest points (P, 2, 3), ∂c/∂δ (P, 6n).
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit
from ..kinematics import constraints_k, retract_k, yes_k
from ..solvers import eigh_k, min_singular_triplet_k, sensitivity_k

__all__ = ["local_k", "sigma_gradients_k", "culled3_k", "ik_model_k", "minimize_ik_model_k", "segment_distance_k",
           "clearances_k", "efforts_k", "effort_jacobian_k"]


_FD_STEP = 1e-7  # tangent step of the forward differences of J in (G1)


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
        d = np.ascontiguousarray(D[:, i])
        nd = 0.0
        for x in d:
            nd = max(nd, abs(x))
        if nd == 0.0:
            continue
        h = _FD_STEP / nd
        moved = retract_k(pose, h * d, L)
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
        if step <= 1e-12 * max(1e-3, np.max(hi - lo)):
            break
    return x, f0 - f


@njit(inline=True)
def _clamp01(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@njit(inline=True)
def _point_segment(p, a, b):
    """(squared distance, parameter u) from point p to segment [a, b]."""
    ab0, ab1, ab2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    den = ab0 * ab0 + ab1 * ab1 + ab2 * ab2
    u = 0.0
    if den > 0.0:
        u = _clamp01(((p[0] - a[0]) * ab0 + (p[1] - a[1]) * ab1 + (p[2] - a[2]) * ab2) / den)
    d0, d1, d2 = a[0] + u * ab0 - p[0], a[1] + u * ab1 - p[1], a[2] + u * ab2 - p[2]
    return d0 * d0 + d1 * d1 + d2 * d2, u


@njit(inline=True)
def segment_distance_k(P0, P1, Q0, Q1):
    """(CL1): ``(d, s*, t*)`` for segments [P0, P1] and [Q0, Q1] (each (3,))."""
    best, bs, bt = np.inf, 0.0, 0.0
    d1 = P1 - P0
    d2 = Q1 - Q0
    r = P0 - Q0
    a, e = float(d1 @ d1), float(d2 @ d2)
    b, c, f = float(d1 @ d2), float(d1 @ r), float(d2 @ r)
    den = a * e - b * b
    if a > 0.0 and e > 0.0 and den > 1e-12 * a * e:
        s = (b * f - c * e) / den
        t = (a * f - b * c) / den
        if 0.0 <= s <= 1.0 and 0.0 <= t <= 1.0:
            w = r + s * d1 - t * d2
            best, bs, bt = float(w @ w), s, t
    for end in range(4):  # the square's edges: an end point against the other segment
        if end < 2:
            q2, u = _point_segment(P0 if end == 0 else P1, Q0, Q1)
            s, t = float(end), u
        else:
            q2, u = _point_segment(Q0 if end == 2 else Q1, P0, P1)
            s, t = u, float(end - 2)
        if q2 < best:
            best, bs, bt = q2, s, t
    return math.sqrt(best), bs, bt


@njit(inline=True)
def _rotation(q):
    w, x, y, z = q[0], q[1], q[2], q[3]
    R = np.empty((3, 3))
    R[0, 0] = 1 - 2 * (y * y + z * z)
    R[0, 1] = 2 * (x * y - w * z)
    R[0, 2] = 2 * (x * z + w * y)
    R[1, 0] = 2 * (x * y + w * z)
    R[1, 1] = 1 - 2 * (x * x + z * z)
    R[1, 2] = 2 * (y * z - w * x)
    R[2, 0] = 2 * (x * z - w * y)
    R[2, 1] = 2 * (y * z + w * x)
    R[2, 2] = 1 - 2 * (x * x + y * y)
    return R


@njit(inline=True)
def _world(body, p0, p1, pos, quat):
    K = body.shape[0]
    w0, w1 = p0.copy(), p1.copy()
    for k in range(K):  # element loops, not slice assignments (those compile a shape-formatting error message)
        B = body[k]
        if B >= 0:
            R = _rotation(quat[B])
            a, b = R @ p0[k], R @ p1[k]
            for j in range(3):
                w0[k, j] = pos[B, j] + a[j]
                w1[k, j] = pos[B, j] + b[j]
    return w0, w1


@njit(inline=True)
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@njit
def clearances_k(caps, pairs, pose, L, want_grad):
    """Every checked pair's clearance c = d − r1 − r2 (CL1) of the ``caps`` ``(body, p0, p1, radius)``, its
    closest points and, if ``want_grad``, ∂c/∂δ (CL2) ``(P, 6n)`` (else an empty (P, 0))."""
    body, p0, p1, radius = caps
    pos, quat = pose
    w0, w1 = _world(body, p0, p1, pos, quat)
    P = pairs.shape[0]
    n = pos.shape[0]
    c = np.empty(P)
    pts = np.empty((P, 2, 3))
    G = np.zeros((P, 6 * n if want_grad else 0))
    for i in range(P):
        a, b = pairs[i, 0], pairs[i, 1]
        d, s, t = segment_distance_k(w0[a], w1[a], w0[b], w1[b])
        c1 = w0[a] + s * (w1[a] - w0[a])
        c2 = w0[b] + t * (w1[b] - w0[b])
        c[i] = d - radius[a] - radius[b]
        for j in range(3):  # element loops, as in `_world`
            pts[i, 0, j], pts[i, 1, j] = c1[j], c2[j]
        if want_grad and d > 0.0:
            nv = (c1 - c2) / d
            A, B = body[a], body[b]
            if A >= 0:
                tA = _cross(c1 - pos[A], nv)
                for j in range(3):
                    G[i, 6 * A + j] += L * nv[j]
                    G[i, 6 * A + 3 + j] += tA[j]
            if B >= 0:
                tB = _cross(c2 - pos[B], nv)
                for j in range(3):
                    G[i, 6 * B + j] -= L * nv[j]
                    G[i, 6 * B + 3 + j] -= tB[j]
    return c, pts, G


@njit
def efforts_k(pose, D, load, L):
    """τ (n_m,) of the ``load`` ``(B, torque, vec, r)``: ``vec`` on body B (a torque if ``torque``, else a force
    at local point r)."""
    pos, quat = pose
    B, torque, vec, r = load
    Dx = D[6 * B:6 * B + 3]
    Dt = D[6 * B + 3:6 * B + 6]
    if torque:
        return -(np.ascontiguousarray(Dt.T) @ vec)
    rr = _rotation(quat[B]) @ r
    k = D.shape[1]
    tau = np.empty(k)
    for i in range(k):
        dp = L * Dx[:, i] - _cross(rr, np.ascontiguousarray(Dt[:, i]))
        tau[i] = -(dp @ vec)
    return tau


@njit
def effort_jacobian_k(fk, pose, G, Dt, load, tau, zero):
    """∂τ/∂ã (n_m, n_m): forward differences of τ along each column of ds/dã ``Dt`` (module docstring), on the
    FK ``system`` ``fk``."""
    L = fk[5]
    k = Dt.shape[1]
    out = np.zeros((tau.shape[0], k))
    for i in range(k):
        d = np.ascontiguousarray(Dt[:, i])
        nd_ = 0.0
        for x in d:
            nd_ = max(nd_, abs(x))
        if nd_ == 0.0:
            continue
        h = 1e-7 / nd_
        moved = retract_k(pose, h * d, L)
        J = constraints_k(fk, moved, zero, yes_k())[1]  # yes_k: a literal True would be a second specialization
        col = (efforts_k(moved, sensitivity_k(J, G), load, L) - tau) / h
        for j in range(col.shape[0]):
            out[j, i] = col[j]
    return out
