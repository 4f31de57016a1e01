r"""Constraint functions C_FK(a, s), C_BK(b, s) and their analytic Jacobians.

Paper §II-A/B. A joint between bodies A and B, at rest location r (also the
anchor's local coordinates on both bodies), contributes rows built from four
primitives (``R_X`` the rotation of body X, ``p_X = x_X + R_X r``):

    coincidence   (p_B − p_A) / L                                    3 rows  (P1)
    dot           (R_A v)·(R_B w) − c,  c = v·w                      1 row   (P2)
    slide         (R_A u)·(p_B − p_A) / L − t / L                    1 row   (P3)
    angle         sign·atan2(y, x) − t  (wrapped to [−π, π)),        1 row   (P4)
                  y, x dot products as in (P2) (x may be √(x1²+x2²))
    point         (x_B + R_B r)_k / L − t / L                        1 row   (P5)

Joint rows (format spec, table "Joints"; u, w ⟂ a with (u, w, a) right-handed):

    revolute     P1 + P2(u, a) + P2(w, a)                             5
    prismatic    P3(u) + P3(w) + P2(a, u) + P2(a, w) + P2(u, w)      5
    cylindrical  P3(u) + P3(w) + P2(u, a) + P2(w, a)                 4
    universal    P1 + P2(a0, a1)                                     4
    spherical    P1                                                  3
    fixed        P1 + P2(z, x) + P2(z, y) + P2(x, y)                 6

C_FK adds one row per motor (revolute: P4 of the joint angle, target a_k;
prismatic: P3 along the axis, target a_k); C_BK drops those rows (motors become
passive) and adds one row per end-effector variable (P5 for point coordinates,
P4 or P3 for joint angles and displacements, target b_k).

Angles of R = R_Aᵀ R_B (spec): revolute θ = atan2((R_A w)·(R_B u), (R_A u)·(R_B u));
universal R = Rot(a0, θ0) Rot(a1, θ1), n = a0 × a1:
θ0 = atan2((R_A n)·(R_B a1), (R_A a1)·(R_B a1)), θ1 = atan2((R_A a0)·(R_B n), (R_A a0)·(R_B a0));
spherical R = Rot(a0, θ0) Rot(a1, θ1) Rot(a2, θ2), with R'_ij = (R_A a_i)·(R_B a_j):
θ0 = atan2(−R'_12, R'_22), θ1 = atan2(R'_02, √(R'_00² + R'_01²)), θ2 = atan2(−R'_01, R'_00).

Homogenization (§III): rows measuring lengths are divided by the reference
length L and the Jacobian is taken with respect to the homogenized tangent
(state.py, T1): columns ``[δx/L, δθ]`` per body. With left perturbations,
δ(R v) = δθ × (R v), hence

    ∂P2/∂θ_A = (R_A v) × (R_B w),       ∂P2/∂θ_B = −(R_A v) × (R_B w),
    ∂P1/∂x̃_B = I,  ∂P1/∂θ_B = −[R_B r]× / L   (and the negatives for A),
    ∂P3/∂x̃_A = −R_A u,  ∂P3/∂x̃_B = R_A u,
    ∂P3/∂θ_A = (R_A u) × (p_B − x_A) / L,  ∂P3/∂θ_B = (R_B r) × (R_A u) / L,
    ∂P4 = (x ∂y − y ∂x) / (x² + y²),      ∂P5/∂θ_B = (R_B r) × e_k / L.

Shapes: C is (m,), J is (m, 6n) with n moving bodies. All rows of one
primitive are evaluated together on arrays; the Jacobian is filled by a single
scatter into a preallocated buffer whose constant entries are set once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import GROUND, Mechanism, joint_angle, joint_vector
from .state import State

__all__ = [
    "homogenization",
    "Layout",
    "layout",
    "evaluate",
    "measure",
    "motor_values",
    "end_effector_values",
    "target_jacobian",
    "angle_specs",
]


def _wrap(x: np.ndarray) -> np.ndarray:
    return (x + np.pi) % (2.0 * np.pi) - np.pi


def angle_specs(mech: Mechanism, joint_index: int, angle: int):
    """How to read angle ``angle`` of a joint: ``("atan2", (vy, wy, vx, wx, x2, sign))`` meaning (P4)
    ``sign · atan2((R_A vy)·(R_B wy), (R_A vx)·(R_B wx))`` (x2: see `linkopt.model.joint_angle`), or
    ``("slide", u)``, the displacement along u fixed in A (P3)."""
    return joint_angle(mech.joints[joint_index], angle)


@dataclass(eq=False)
class Layout:
    """Compiled constraint system of one mechanism (FK or BK): index arrays.

    Every *base row* k is the bilinear form (B1)

        β_k = f_k · g_k − c_k − τ_k t_{i_k},
        f_k = R_{F_k} u_k,   g_k = γ_k (x_{B_k} − x_{A_k}) + R_{B_k} r^B_k − R_{A_k} r^A_k,

    with F_k ∈ {A_k, ground}. P1, P3, P5 and P2 are all of this form (lengths
    pre-divided by L: γ = 1/L, r = at/L); angle rows (P4) combine two or three
    auxiliary base rows. Rows ``0 … n_direct−1`` of C are base rows, the rest
    are angle rows. Body index ``n_bodies`` stands for the ground (identity,
    origin); its Jacobian columns are computed and dropped.
    """

    kind: str
    m: int
    n: int
    L: float
    n_direct: int
    # base rows (K,)
    F: np.ndarray
    A: np.ndarray
    B: np.ndarray
    u: np.ndarray  # (K, 3)
    rA: np.ndarray
    rB: np.ndarray
    gamma: np.ndarray
    fA: np.ndarray  # 1.0 where F == A
    Lgamma: np.ndarray  # (K, 1): L γ
    c: np.ndarray
    bt: np.ndarray  # target index per base row or the dummy index
    btau: np.ndarray
    lin: np.ndarray  # (12K, 19n + 1): [f; g; G_B; G_A] = lin @ [q⊗q, x, 1]
    scatter: np.ndarray  # (K, 12) flat indices into the extended Jacobian
    ncols_ext: int
    # angle rows (P4)
    an_y: np.ndarray
    an_x: np.ndarray
    an_x2: np.ndarray  # index K (a zero row) when absent
    an_has2: np.ndarray  # True where x = √(x1² + x2²)
    any_has2: bool
    an_yx: np.ndarray  # [y; x1 (; x2)] row indices, for one gather
    zero_targets: np.ndarray
    an_sign: np.ndarray
    an_t: np.ndarray
    # targets
    target_rows: np.ndarray  # rows that carry a target, in target order
    target_scale: np.ndarray  # d(row)/d(target): −1 or −1/L
    target_is_angle: np.ndarray


class _Builder:
    def __init__(self, mech: Mechanism):
        self.mech = mech
        self.nb = mech.n_bodies
        self.L = mech.reference_length
        self.direct: list[tuple] = []
        self.aux: list[tuple] = []
        self.angles: list[tuple] = []  # (y, x, x2, sign, target); indices into aux
        self.targets: list[tuple] = []  # (kind, index, scale, is_angle)

    def _b(self, i: int) -> int:
        return self.nb if i == GROUND else i

    def base(self, F, A, B, u, rA, rB, gamma, c=0.0, target=-1, tau=0.0, aux=False):
        row = (self._b(F), self._b(A), self._b(B), np.asarray(u, float), np.asarray(rA, float),
               np.asarray(rB, float), float(gamma), float(c), int(target), float(tau))
        lst = self.aux if aux else self.direct
        lst.append(row)
        return len(lst) - 1

    def coincidence(self, A, B, r):
        for e in np.eye(3):
            self.base(GROUND, A, B, e, r / self.L, r / self.L, 1.0 / self.L)

    def dot_row(self, A, B, v, w, aux=False):
        return self.base(A, A, B, v, np.zeros(3), w, 0.0, 0.0 if aux else float(np.dot(v, w)), aux=aux)

    def slide_row(self, A, B, u, r, target=-1):
        return self.base(A, A, B, u, r / self.L, r / self.L, 1.0 / self.L, 0.0, target, 1.0 / self.L)

    def point_row(self, B, r, k, target):
        return self.base(GROUND, GROUND, B, np.eye(3)[k], np.zeros(3), r / self.L, 1.0 / self.L, 0.0, target,
                         1.0 / self.L)

    def angle_row(self, A, B, spec, target):
        vy, wy, vx, wx, x2, sign = spec
        iy = self.dot_row(A, B, vy, wy, aux=True)
        ix = self.dot_row(A, B, vx, wx, aux=True)
        ix2 = -1 if x2 is None else self.dot_row(A, B, x2[0], x2[1], aux=True)
        self.angles.append((iy, ix, ix2, sign, target))
        return len(self.angles) - 1

    def joint(self, j):
        """The joint's rows, in its type's order (`JointSpec.constraints`)."""
        A, B, r = j.body_a, j.body_b, j.at
        for term, *symbols in j.spec.constraints:
            v = [joint_vector(j, s) for s in symbols]
            if term == "coincide":
                self.coincidence(A, B, r)
            elif term == "slide":
                self.slide_row(A, B, v[0], r)
            else:
                self.dot_row(A, B, v[0], v[1])

    def joint_variable(self, ji: int, angle: int, target: int):
        j = self.mech.joints[ji]
        kind, data = angle_specs(self.mech, ji, angle)
        if kind == "slide":
            row = self.slide_row(j.body_a, j.body_b, data, j.at, target)
            self.targets.append(("direct", row, -1.0 / self.L, False))
        else:
            row = self.angle_row(j.body_a, j.body_b, data, target)
            self.targets.append(("angle", row, -1.0, True))


def _build(mech: Mechanism, kind: str) -> Layout:
    b = _Builder(mech)
    for j in mech.joints:
        b.joint(j)
    if kind == "fk":
        for t, mo in enumerate(mech.motors):
            b.joint_variable(mo.joint, 0, t)
    else:
        for t, v in enumerate(mech.end_effector):
            if v.kind == "point":
                r = v.at if v.at is not None else mech.joints[v.joint].at
                row = b.point_row(v.body, r, v.coordinate, t)
                b.targets.append(("direct", row, -1.0 / b.L, False))
            else:
                b.joint_variable(v.joint, v.angle, t)
    nb = b.nb
    nd, na = len(b.direct), len(b.angles)
    rows = b.direct + b.aux
    K = len(rows)
    n_t = len(b.targets)
    F = np.array([r[0] for r in rows], dtype=int)
    A = np.array([r[1] for r in rows], dtype=int)
    B = np.array([r[2] for r in rows], dtype=int)
    u = np.array([r[3] for r in rows], dtype=float).reshape(K, 3)
    rA = np.array([r[4] for r in rows], dtype=float).reshape(K, 3)
    rB = np.array([r[5] for r in rows], dtype=float).reshape(K, 3)
    bt = np.array([r[8] for r in rows], dtype=int)
    bt = np.where(bt < 0, n_t, bt)  # the dummy target (always 0) sits at index n_t
    ncols = 6 * (nb + 1)

    def cols(body, off):
        return 6 * body[:, None] + off + np.arange(3)[None, :]

    rix = np.arange(K)[:, None] * ncols
    scatter = np.concatenate([rix + cols(A, 0), rix + cols(B, 0), rix + cols(A, 3), rix + cols(B, 3)], axis=1)
    off = nd  # aux rows follow the direct rows
    an_y = np.array([off + a[0] for a in b.angles], dtype=int)
    an_x = np.array([off + a[1] for a in b.angles], dtype=int)
    an_x2 = np.array([K if a[2] < 0 else off + a[2] for a in b.angles], dtype=int)
    any_has2 = bool(any(a[2] >= 0 for a in b.angles))
    targets = b.targets
    target_rows = np.array([t[1] if t[0] == "direct" else nd + t[1] for t in targets], dtype=int)
    return Layout(
        kind=kind,
        m=nd + na,
        n=6 * nb,
        L=b.L,
        n_direct=nd,
        F=F, A=A, B=B, u=u, rA=rA, rB=rB,
        gamma=np.array([r[6] for r in rows], dtype=float),
        fA=(F == A).astype(float)[:, None],
        Lgamma=(b.L * np.array([r[6] for r in rows], dtype=float))[:, None],
        c=np.array([r[7] for r in rows], dtype=float),
        bt=bt,
        btau=np.array([r[9] for r in rows], dtype=float),
        lin=_linear_map(nb, F, A, B, u, rA, rB, np.array([r[6] for r in rows], dtype=float)),
        scatter=scatter,
        ncols_ext=ncols,
        an_y=an_y,
        an_x=an_x,
        an_x2=an_x2,
        any_has2=any_has2,
        an_yx=np.concatenate([an_y, an_x] + ([an_x2] if any_has2 else [])),
        zero_targets=np.zeros(n_t + 1),
        an_has2=np.array([a[2] >= 0 for a in b.angles], dtype=bool),
        an_sign=np.array([a[3] for a in b.angles], dtype=float),
        an_t=np.array([a[4] for a in b.angles], dtype=int),
        target_rows=target_rows,
        target_scale=np.array([t[2] for t in targets], dtype=float),
        target_is_angle=np.array([t[3] for t in targets], dtype=bool),
    )


def _linear_map(nb, F, A, B, u, rA, rB, gamma) -> np.ndarray:
    """The matrix M with [f; g; G_B; G_A] = M z, z = [q_i q_j per body (16n), x (3n), 1].

    For a unit quaternion, R(q) v is linear in the products q_i q_j (see _QQ),
    and g is linear in the positions, so every vector of (B1) is one row block
    of a single matrix-vector product.
    """
    K = len(F)
    ncol = 19 * nb + 1
    M = np.zeros((4, K, 3, ncol))
    QQ = _QQ.reshape(16, 3, 3)

    def rotated(block, body, v, sign=1.0):
        for k in range(K):
            if body[k] == nb:  # ground: the constant column
                M[block, k, :, -1] += sign * v[k]
            else:
                M[block, k, :, 16 * body[k] : 16 * body[k] + 16] += sign * (QQ @ v[k]).T

    rotated(0, F, u)
    rotated(2, B, rB)
    rotated(3, A, rA)
    M[1] = M[2] - M[3]
    for k in range(K):
        for body, sg in ((B[k], 1.0), (A[k], -1.0)):
            if body != nb:
                M[1, k, :, 16 * nb + 3 * body : 16 * nb + 3 * body + 3] += sg * gamma[k] * np.eye(3)
    return M.reshape(12 * K, ncol)


def layout(mech: Mechanism, kind: str) -> Layout:
    """The compiled FK (``"fk"``) or BK (``"bk"``) system of ``mech`` (cached on the model)."""
    return mech.derived(("layout", kind), lambda: _build(mech, kind))


# quaternion → rotation matrix as one linear map of the products q_i q_j (unit q)
_QQ = np.zeros((16, 9))
for (_i, _j, _c, _e) in [
    (0, 0, 1, 0), (1, 1, 1, 0), (2, 2, -1, 0), (3, 3, -1, 0),  # R00 = w²+x²−y²−z²
    (1, 2, 2, 1), (0, 3, -2, 1),  # R01 = 2(xy − wz)
    (1, 3, 2, 2), (0, 2, 2, 2),  # R02 = 2(xz + wy)
    (1, 2, 2, 3), (0, 3, 2, 3),  # R10 = 2(xy + wz)
    (0, 0, 1, 4), (1, 1, -1, 4), (2, 2, 1, 4), (3, 3, -1, 4),  # R11
    (2, 3, 2, 5), (0, 1, -2, 5),  # R12 = 2(yz − wx)
    (1, 3, 2, 6), (0, 2, -2, 6),  # R20 = 2(xz − wy)
    (2, 3, 2, 7), (0, 1, 2, 7),  # R21 = 2(yz + wx)
    (0, 0, 1, 8), (1, 1, -1, 8), (2, 2, -1, 8), (3, 3, 1, 8),  # R22
]:
    _QQ[4 * _i + _j, _e] += _c
_ONE = np.ones(1)
# (a ⊗ b).reshape(9) @ _EPS = a × b
_EPS = np.zeros((9, 3))
for (_i, _j, _k, _s) in [(1, 2, 0, 1), (2, 1, 0, -1), (2, 0, 1, 1), (0, 2, 1, -1), (0, 1, 2, 1), (1, 0, 2, -1)]:
    _EPS[3 * _i + _j, _k] = _s


def evaluate(lay: Layout, state: State, targets: np.ndarray | None = None, jac: bool = True):
    """``C (m,)`` and, if ``jac``, ``J = ∂C/∂δ (m, 6n)`` at ``state`` for targets (SI).

    ``targets`` are the motor values a (FK) or end-effector values b (BK), in
    SI units, in model order; ``None`` means zeros.

    Base rows (B1) and their derivatives, with f = R_F u, G_B = R_B r^B, G_A = R_A r^A:
    ∂β/∂x̃_B = L γ f = −∂β/∂x̃_A, ∂β/∂θ_B = G_B × f, ∂β/∂θ_A = f × (G_A + [F = A] g).
    Angle rows: ∂(atan2(y, x)) = (x ∂y − y ∂x)/(x² + y²), x = √(x1² + x2²) for spherical angle 1.
    """
    q = state.quaternions
    z = np.concatenate([(q[:, :, None] * q[:, None, :]).ravel(), state.positions.ravel(), _ONE])
    K = len(lay.F)
    f, g, GB, GA = (lay.lin @ z).reshape(4, K, 3)
    tg = lay.zero_targets if targets is None else np.append(targets, 0.0)
    beta = np.einsum("ij,ij->i", f, g) - lay.c - lay.btau * tg[lay.bt]
    nd = lay.n_direct
    na = len(lay.an_y)
    if na:
        yx = np.append(beta, 0.0)[lay.an_yx]
        y, x1 = yx[:na], yx[na : 2 * na]
        if lay.any_has2:
            x2 = yx[2 * na :]
            x = np.where(lay.an_has2, np.sqrt(x1 * x1 + x2 * x2), x1)
        else:
            x = x1
        C = np.concatenate([beta[:nd], _wrap(lay.an_sign * np.arctan2(y, x) - tg[lay.an_t])])
    else:
        C = beta[:nd]
    if not jac:
        return C, None
    t = lay.Lgamma * f
    P = np.concatenate([f, GB])
    Q = np.concatenate([GA + lay.fA * g, f])
    cr = ((P[:, :, None] * Q[:, None, :]).reshape(-1, 9) @ _EPS).reshape(2, K, 3)
    vals = np.concatenate([-t, t, cr[0], cr[1]], axis=1)
    Jx = np.zeros((K + 1) * lay.ncols_ext)
    Jx[lay.scatter] = vals
    Jx = Jx.reshape(K + 1, lay.ncols_ext)[:, : lay.n]
    if not na:
        return C, np.ascontiguousarray(Jx[:nd])
    den = lay.an_sign / (x * x + y * y)
    Jyx = Jx[lay.an_yx]
    if lay.any_has2:
        # ∂x = (x1 ∂x1 + x2 ∂x2)/x where x2 is present, else ∂x1
        sx = 1.0 / np.where(lay.an_has2 & (x != 0), x, 1.0)
        cx1 = -den * y * np.where(lay.an_has2, x1 * sx, 1.0)
        cx2 = -den * y * x2 * sx
        Ja = (den * x)[:, None] * Jyx[:na] + cx1[:, None] * Jyx[na : 2 * na] + cx2[:, None] * Jyx[2 * na :]
    else:
        Ja = (den * x)[:, None] * Jyx[:na] - (den * y)[:, None] * Jyx[na:]
    return C, np.concatenate([Jx[:nd], Ja])


def measure(lay: Layout, state: State) -> np.ndarray:
    """The current values of the target variables (motors for FK, b for BK), SI."""
    C, _ = evaluate(lay, state, None, jac=False)
    return C[lay.target_rows] / (-lay.target_scale)


def motor_values(mech: Mechanism, state: State) -> np.ndarray:
    """a(s): motor values read off a state (rad or m)."""
    return measure(layout(mech, "fk"), state)


def end_effector_values(mech: Mechanism, state: State) -> np.ndarray:
    """b(s): end-effector values read off a state (rad or m)."""
    return measure(layout(mech, "bk"), state)


def homogenization(lay: Layout) -> np.ndarray:
    """Homogenized units per SI unit of each target, ``(n_targets,)``: 1 for angles, 1/L for lengths."""
    return -lay.target_scale


def target_jacobian(lay: Layout) -> np.ndarray:
    """∂C/∂a (FK) or ∂C/∂b (BK), constant ``(m, n_targets)``: −1 (angles) or −1/L (lengths)."""
    G = np.zeros((lay.m, len(lay.target_rows)))
    G[lay.target_rows, np.arange(len(lay.target_rows))] = lay.target_scale
    return G
