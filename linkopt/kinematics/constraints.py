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
P4 or P3 for joint angles and displacements, P4 between the ground and the body for
a body's roll, pitch or yaw, `linkopt.model.spatial` (S2); target b_k).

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

Shapes: C is (m,), J is (m, 6n) with n moving bodies. The rows are evaluated by
one compiled kernel (`_kernels.constraints_k`) over the packed index arrays of `Layout`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import GROUND, Mechanism, body_rotation_reading, joint_vector
from ._kernels import constraints_k
from .state import State, pose_of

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


def angle_specs(mech: Mechanism, joint_index: int, angle: int):
    """How to read angle ``angle`` of a joint: ``("atan2", (vy, wy, vx, wx, x2, sign))`` meaning (P4)
    ``sign · atan2((R_A vy)·(R_B wy), (R_A vx)·(R_B wx))`` (x2: see `linkopt.model.joints.joint_angle`), or
    ``("slide", u)``, the displacement along u fixed in A (P3)."""
    return mech.joints[joint_index].angle_reading(angle)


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
    origin). ``packed`` is what the compiled kernels take (their ``system``, `_kernels` docstring).
    """

    kind: str
    m: int
    n: int
    L: float
    n_direct: int
    packed: tuple  # (ki (K, 4), kf (K, 12), ai (na, 4), af (na,), n_direct, L, n_targets)
    no_targets: np.ndarray  # zeros (n_targets,)
    # targets
    target_rows: np.ndarray  # rows that carry a target, in target order
    target_scale: np.ndarray  # d(row)/d(target): −1 or −1/L
    target_is_angle: np.ndarray
    G: np.ndarray  # ∂C/∂(targets) (m, n_targets), constant (`target_jacobian`)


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
    for j in mech.joints if kind != "limits" else ():
        b.joint(j)
    if kind == "limits":  # the limited joints' readings only (`limits`): targets are the readings
        for t, (ji, lim) in enumerate(mech.joint_limits):
            if lim.kind == "cone":
                j = mech.joints[ji]
                b.targets.append(("angle", b.angle_row(j.body_a, j.body_b, j.cone_reading(), t), -1.0, True))
            else:
                b.joint_variable(ji, lim.angle, t)
    elif kind == "fk":
        for t, mo in enumerate(mech.motors):
            b.joint_variable(mo.joint, 0, t)
    else:
        for t, v in enumerate(mech.end_effector):
            if v.kind == "point":
                r = v.at if v.at is not None else mech.joints[v.joint].at
                row = b.point_row(v.body, r, v.coordinate, t)
                b.targets.append(("direct", row, -1.0 / b.L, False))
            elif v.kind == "rotation":
                row = b.angle_row(GROUND, v.body, body_rotation_reading(v.angle), t)
                b.targets.append(("angle", row, -1.0, True))
            else:
                b.joint_variable(v.joint, v.angle, t)
    nd, na = len(b.direct), len(b.angles)
    rows = b.direct + b.aux
    K = len(rows)
    n_t = len(b.targets)
    ki = np.array([[r[0], r[1], r[2], n_t if r[8] < 0 else r[8]] for r in rows], dtype=np.int64).reshape(K, 4)
    kf = np.array([[*r[3], *r[4], *r[5], r[6], r[7], r[9]] for r in rows], dtype=float).reshape(K, 12)
    ai = np.array([[nd + a[0], nd + a[1], -1 if a[2] < 0 else nd + a[2], a[4]] for a in b.angles],
                  dtype=np.int64).reshape(na, 4)
    af = np.array([a[3] for a in b.angles], dtype=float)
    targets = b.targets
    target_rows = np.array([t[1] if t[0] == "direct" else nd + t[1] for t in targets], dtype=int)
    target_scale = np.array([t[2] for t in targets], dtype=float)
    G = np.zeros((nd + na, n_t))
    G[target_rows, np.arange(n_t)] = target_scale
    return Layout(
        kind=kind, m=nd + na, n=6 * b.nb, L=b.L, n_direct=nd,
        packed=(ki, kf, ai, af, nd, float(b.L), n_t),
        no_targets=np.zeros(n_t),
        target_rows=target_rows,
        target_scale=target_scale,
        target_is_angle=np.array([t[3] for t in targets], dtype=bool),
        G=G,
    )


def layout(mech: Mechanism, kind: str) -> Layout:
    """The compiled FK (``"fk"``) or BK (``"bk"``) system of ``mech`` (cached on the model); ``"limits"``:
    the readings of its joint limits alone, no joint rows (`linkopt.kinematics.limits`)."""
    return mech.derived(("layout", kind), lambda: _build(mech, kind))


def evaluate(lay: Layout, state: State, targets: np.ndarray | None = None, jac: bool = True):
    """``C (m,)`` and, if ``jac``, ``J = ∂C/∂δ (m, 6n)`` at ``state`` for targets (SI).

    ``targets`` are the motor values a (FK) or end-effector values b (BK), in
    SI units, in model order; ``None`` means zeros.

    Base rows (B1) and their derivatives, with f = R_F u, G_B = R_B r^B, G_A = R_A r^A:
    ∂β/∂x̃_B = L γ f = −∂β/∂x̃_A, ∂β/∂θ_B = G_B × f, ∂β/∂θ_A = f × (G_A + [F = A] g).
    Angle rows: ∂(atan2(y, x)) = (x ∂y − y ∂x)/(x² + y²), x = √(x1² + x2²) for spherical angle 1.
    Compiled (`_kernels.constraints_k`); a numpy version (tests/reference) is its cross-check.
    """
    tg = lay.no_targets if targets is None else np.ascontiguousarray(targets, dtype=float)
    C, J = constraints_k(lay.packed, pose_of(state), tg, bool(jac))
    return C, (J if jac else None)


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
    return lay.G.copy()
