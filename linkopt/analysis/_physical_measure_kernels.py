r"""Compiled kernels of the physical measures (numba; issue 22; equations in `clearance` and `efforts`):
segment–segment distances of the capsule pairs at a state and their derivatives in the state, the motor
efforts of a load and their derivatives along ds/dã (compiled as a part of their own: `physical_kernels`).
The capsules come as a ``caps`` tuple ``(body, p0, p1, radius)``, the load as a ``load`` tuple
``(B, torque?, vector, r)``.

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
from ..kinematics import constraints_k, yes_k
from ..solvers import sensitivity_k
from ._kernels import tangent_step_k

__all__ = ["segment_distance_k", "clearances_k", "efforts_k", "effort_jacobian_k"]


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
        h, moved = tangent_step_k(pose, np.ascontiguousarray(Dt[:, i]), L)
        if h == 0.0:
            continue
        J = constraints_k(fk, moved, zero, yes_k())[1]  # yes_k: a literal True would be a second specialization
        col = (efforts_k(moved, sensitivity_k(J, G), load, L) - tau) / h
        for j in range(col.shape[0]):
            out[j, i] = col[j]
    return out
