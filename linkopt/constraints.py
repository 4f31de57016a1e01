r"""Constraint functions C_FK(a, s), C_BK(b, s) and their analytic Jacobians.

Paper §II-A/B. A joint between bodies A and B, at rest location r (also the
anchor's local coordinates on both bodies), contributes rows built from four
primitives (``R_X`` the rotation of body X, ``p_X = x_X + R_X r``):

    coincidence   (p_B − p_A) / L                                    3 rows  (P1)
    dot           (R_A v)·(R_B w) − c,  c = v·w                      1 row   (P2)
    slide         (R_A u)·(p_B − p_A) / L − t / L                    1 row   (P3)
    angle         sign·atan2(y, x) − t  (wrapped to (−π, π]),        1 row   (P4)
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

from .model import GROUND, Mechanism
from .spatial import perpendicular_basis
from .state import State

__all__ = [
    "Layout",
    "layout",
    "evaluate",
    "measure",
    "motor_values",
    "end_effector_values",
    "target_jacobian",
    "angle_specs",
]

_I1 = np.array([1, 2, 0])
_I2 = np.array([2, 0, 1])
# flattened skew matrix [v]× from v: entries (row-major) and signs
_SKEW_IDX = np.array([0, 2, 1, 2, 0, 0, 1, 0, 0])
_SKEW_SGN = np.array([0.0, -1.0, 1.0, 1.0, 0.0, -1.0, -1.0, 1.0, 0.0])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[:, _I1] * b[:, _I2] - a[:, _I2] * b[:, _I1]


def _wrap(x: np.ndarray) -> np.ndarray:
    return (x + np.pi) % (2.0 * np.pi) - np.pi


def angle_specs(mech: Mechanism, joint_index: int, angle: int):
    """How to read angle ``angle`` of a joint: ``(kind, data)``.

    kind "atan2": data = (vy, wy, vx, wx, x2, sign) meaning
    ``sign · atan2((R_A vy)·(R_B wy), X)`` with ``X = (R_A vx)·(R_B wx)`` or, if
    ``x2 = (vx2, wx2)`` is given, ``X = √(x² + ((R_A vx2)·(R_B wx2))²)``.
    kind "slide": data = u, the displacement along axis u (fixed in A).
    """
    j = mech.joints[joint_index]
    t = j.type
    if t in ("revolute", "cylindrical") and (t == "revolute" or angle == 1):
        u, w = perpendicular_basis(j.axis)
        return "atan2", (w, u, u, u, None, 1.0)
    if t in ("prismatic", "cylindrical"):
        return "slide", j.axis
    if t == "universal":
        a0, a1 = j.axes
        n = np.cross(a0, a1)
        if angle == 0:
            return "atan2", (n, a1, a1, a1, None, 1.0)
        return "atan2", (a0, n, a0, a0, None, 1.0)
    if t == "spherical":
        a0, a1, a2 = j.axes
        a2r = np.cross(a0, a1)
        handed = 1.0 if np.dot(a2r, a2) > 0 else -1.0
        if angle == 0:
            return "atan2", (-a1, a2r, a2r, a2r, None, 1.0)
        if angle == 1:
            return "atan2", (a0, a2r, a0, a0, (a0, a1), 1.0)
        return "atan2", (-a0, a1, a0, a0, None, handed)
    raise ValueError(f"joint {j.name!r} of type {t} has no angle {angle}")


@dataclass(eq=False)
class Layout:
    """Compiled constraint system of one mechanism (FK or BK): index arrays."""

    kind: str
    m: int
    n: int
    L: float
    # batched rotations: body index (ground = n_bodies) and local vector
    rot_body: np.ndarray
    rot_vec: np.ndarray
    # P1 coincidence
    co_A: np.ndarray
    co_B: np.ndarray
    co_rA: np.ndarray  # indices into the rotated-vector batch
    co_rB: np.ndarray
    co_rows: np.ndarray  # (k, 3)
    # dot products (shared by P2 and P4)
    dt_p: np.ndarray
    dt_q: np.ndarray
    # P2 rows
    d2_idx: np.ndarray
    d2_c: np.ndarray
    d2_rows: np.ndarray
    # P3 slide
    sl_A: np.ndarray
    sl_B: np.ndarray
    sl_u: np.ndarray
    sl_rA: np.ndarray
    sl_rB: np.ndarray
    sl_rows: np.ndarray
    sl_t: np.ndarray  # target index or -1
    # P4 angles
    an_y: np.ndarray
    an_x: np.ndarray
    an_x2: np.ndarray  # -1 when absent
    an_sign: np.ndarray
    an_rows: np.ndarray
    an_t: np.ndarray
    # P5 points
    pt_B: np.ndarray
    pt_r: np.ndarray
    pt_k: np.ndarray
    pt_rows: np.ndarray
    pt_t: np.ndarray
    # Jacobian scatter
    template: np.ndarray  # flat (m*n + 1,), constants set; last entry is trash
    scatter: np.ndarray  # flat indices for the concatenated variable entries
    # target handling
    target_rows: np.ndarray  # rows that carry a target, in target order
    target_scale: np.ndarray  # d(row)/d(target): −1 or −1/L
    target_is_angle: np.ndarray


class _Builder:
    def __init__(self, mech: Mechanism):
        self.mech = mech
        self.nb = mech.n_bodies
        self.rot_body: list[int] = []
        self.rot_vec: list[np.ndarray] = []
        self.row = 0
        self.co = []  # (A, B, rA, rB, row0)
        self.dots = []  # (p, q, A, B)
        self.d2 = []  # (dot idx, c, row)
        self.sl = []  # (A, B, u_idx, rA, rB, row, t)
        self.an = []  # (y, x, x2, sign, row, t)
        self.pt = []  # (B, r_idx, k, row, t)
        self.targets = []  # (row, scale, is_angle) in target order

    def _b(self, i: int) -> int:
        return self.nb if i == GROUND else i

    def rot(self, body: int, v) -> int:
        self.rot_body.append(self._b(body))
        self.rot_vec.append(np.asarray(v, dtype=float))
        return len(self.rot_vec) - 1

    def dot(self, A, B, v, w) -> int:
        self.dots.append((self.rot(A, v), self.rot(B, w), self._b(A), self._b(B)))
        return len(self.dots) - 1

    def take(self, k=1) -> int:
        r = self.row
        self.row += k
        return r

    def coincidence(self, A, B, r):
        self.co.append((self._b(A), self._b(B), self.rot(A, r), self.rot(B, r), self.take(3)))

    def dot_row(self, A, B, v, w):
        self.d2.append((self.dot(A, B, v, w), float(np.dot(v, w)), self.take()))

    def slide_row(self, A, B, u, r, target=-1):
        row = self.take()
        self.sl.append((self._b(A), self._b(B), self.rot(A, u), self.rot(A, r), self.rot(B, r), row, target))
        return row

    def angle_row(self, A, B, spec, target):
        vy, wy, vx, wx, x2, sign = spec
        iy, ix = self.dot(A, B, vy, wy), self.dot(A, B, vx, wx)
        ix2 = -1 if x2 is None else self.dot(A, B, x2[0], x2[1])
        row = self.take()
        self.an.append((iy, ix, ix2, sign, row, target))
        return row

    def point_row(self, B, r, k, target):
        row = self.take()
        self.pt.append((self._b(B), self.rot(B, r), k, row, target))
        return row

    def joint(self, j):
        A, B, r = j.body_a, j.body_b, j.at
        t = j.type
        if t in ("revolute", "universal", "spherical", "fixed"):
            self.coincidence(A, B, r)
        if t == "revolute":
            u, w = perpendicular_basis(j.axis)
            self.dot_row(A, B, u, j.axis)
            self.dot_row(A, B, w, j.axis)
        elif t in ("prismatic", "cylindrical"):
            u, w = perpendicular_basis(j.axis)
            self.slide_row(A, B, u, r)
            self.slide_row(A, B, w, r)
            if t == "prismatic":
                self.dot_row(A, B, j.axis, u)
                self.dot_row(A, B, j.axis, w)
                self.dot_row(A, B, u, w)
            else:
                self.dot_row(A, B, u, j.axis)
                self.dot_row(A, B, w, j.axis)
        elif t == "universal":
            self.dot_row(A, B, j.axes[0], j.axes[1])
        elif t == "fixed":
            e = np.eye(3)
            self.dot_row(A, B, e[2], e[0])
            self.dot_row(A, B, e[2], e[1])
            self.dot_row(A, B, e[0], e[1])

    def joint_variable(self, ji: int, angle: int, target: int, L: float):
        j = self.mech.joints[ji]
        kind, data = angle_specs(self.mech, ji, angle)
        if kind == "slide":
            row = self.slide_row(j.body_a, j.body_b, data, j.at, target)
            self.targets.append((row, -1.0 / L, False))
        else:
            row = self.angle_row(j.body_a, j.body_b, data, target)
            self.targets.append((row, -1.0, True))


def _build(mech: Mechanism, kind: str) -> Layout:
    L = mech.reference_length
    b = _Builder(mech)
    for j in mech.joints:
        b.joint(j)
    if kind == "fk":
        for t, mo in enumerate(mech.motors):
            b.joint_variable(mo.joint, 0, t, L)
    else:
        for t, v in enumerate(mech.end_effector):
            if v.kind == "point":
                r = v.at if v.at is not None else mech.joints[v.joint].at
                row = b.point_row(v.body, r, v.coordinate, t)
                b.targets.append((row, -1.0 / L, False))
            else:
                b.joint_variable(v.joint, v.angle, t, L)
    nb = b.nb
    m, n = b.row, 6 * nb
    trash = m * n

    def col(body, off):  # flat column offsets for a body block, or None for ground
        return None if body == nb else 6 * body + off

    template = np.zeros(m * n + 1)
    scatter: list[np.ndarray] = []

    def block(rows, body, off, width):
        """Flat indices of J[rows, 6 body + off : + width] (rows (k,), body (k,))."""
        rows = np.asarray(rows).reshape(-1)
        body = np.asarray(body).reshape(-1)
        cols = 6 * body[:, None] + off + np.arange(width)[None, :]
        idx = rows[:, None] * n + cols
        idx[body == nb] = trash
        return idx

    def block3(row0, body, off):  # 3x3 blocks starting at row0 (k,)
        row0 = np.asarray(row0).reshape(-1)
        body = np.asarray(body).reshape(-1)
        r = row0[:, None, None] + np.arange(3)[None, :, None]
        c = 6 * body[:, None, None] + off + np.arange(3)[None, None, :]
        idx = r * n + c
        idx[body == nb] = trash
        return idx

    co = np.array(b.co, dtype=int).reshape(-1, 5)
    co_rows = co[:, 4:5] + np.arange(3)[None, :]
    # constants: ±I translation blocks
    for A, B, _, _, r0 in b.co:
        for i in range(3):
            if B != nb:
                template[(r0 + i) * n + 6 * B + i] = 1.0
            if A != nb:
                template[(r0 + i) * n + 6 * A + i] = -1.0
    scatter.append(block3(co[:, 4], co[:, 0], 3).ravel())  # A rotation
    scatter.append(block3(co[:, 4], co[:, 1], 3).ravel())  # B rotation

    dots = np.array(b.dots, dtype=int).reshape(-1, 4)
    d2 = b.d2
    d2_idx = np.array([d[0] for d in d2], dtype=int)
    d2_rows = np.array([d[2] for d in d2], dtype=int)
    scatter.append(block(d2_rows, dots[d2_idx, 2], 3, 3).ravel())
    scatter.append(block(d2_rows, dots[d2_idx, 3], 3, 3).ravel())

    sl = np.array(b.sl, dtype=int).reshape(-1, 7)
    for part in ((0, 0), (1, 0), (0, 3), (1, 3)):  # xA, xB, θA, θB
        scatter.append(block(sl[:, 5], sl[:, part[0]], part[1], 3).ravel())

    an = b.an
    an_y = np.array([a[0] for a in an], dtype=int)
    an_rows = np.array([a[4] for a in an], dtype=int)
    scatter.append(block(an_rows, dots[an_y, 2], 3, 3).ravel())
    scatter.append(block(an_rows, dots[an_y, 3], 3, 3).ravel())

    pt = np.array(b.pt, dtype=int).reshape(-1, 5)
    for B, _, k, row, _ in b.pt:
        if B != nb:
            template[row * n + 6 * B + k] = 1.0
    scatter.append(block(pt[:, 3], pt[:, 0], 3, 3).ravel())

    tg = b.targets
    return Layout(
        kind=kind,
        m=m,
        n=n,
        L=L,
        rot_body=np.array(b.rot_body, dtype=int),
        rot_vec=np.array(b.rot_vec, dtype=float).reshape(-1, 3),
        co_A=co[:, 0],
        co_B=co[:, 1],
        co_rA=co[:, 2],
        co_rB=co[:, 3],
        co_rows=co_rows,
        dt_p=dots[:, 0],
        dt_q=dots[:, 1],
        d2_idx=d2_idx,
        d2_c=np.array([d[1] for d in d2], dtype=float),
        d2_rows=d2_rows,
        sl_A=sl[:, 0],
        sl_B=sl[:, 1],
        sl_u=sl[:, 2],
        sl_rA=sl[:, 3],
        sl_rB=sl[:, 4],
        sl_rows=sl[:, 5],
        sl_t=sl[:, 6],
        an_y=an_y,
        an_x=np.array([a[1] for a in an], dtype=int),
        an_x2=np.array([a[2] for a in an], dtype=int),
        an_sign=np.array([a[3] for a in an], dtype=float),
        an_rows=an_rows,
        an_t=np.array([a[5] for a in an], dtype=int),
        pt_B=pt[:, 0],
        pt_r=pt[:, 1],
        pt_k=pt[:, 2],
        pt_rows=pt[:, 3],
        pt_t=pt[:, 4],
        template=template,
        scatter=np.concatenate(scatter) if scatter else np.zeros(0, dtype=int),
        target_rows=np.array([t[0] for t in tg], dtype=int),
        target_scale=np.array([t[1] for t in tg], dtype=float),
        target_is_angle=np.array([t[2] for t in tg], dtype=bool),
    )


def layout(mech: Mechanism, kind: str) -> Layout:
    """The compiled FK (``"fk"``) or BK (``"bk"``) system of ``mech`` (cached on the model)."""
    key = ("layout", kind)
    lay = mech._cache.get(key)
    if lay is None:
        lay = mech._cache[key] = _build(mech, kind)
    return lay


def _frames(lay: Layout, state: State):
    """Extended positions/rotations (ground appended) and all rotated vectors."""
    q = state.quaternions
    nb = q.shape[0]
    Re = np.empty((nb + 1, 3, 3))
    # quaternion → matrix, written straight into the extended buffer
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    Re[:nb, 0, 0] = 1 - 2 * (y * y + z * z)
    Re[:nb, 0, 1] = 2 * (x * y - w * z)
    Re[:nb, 0, 2] = 2 * (x * z + w * y)
    Re[:nb, 1, 0] = 2 * (x * y + w * z)
    Re[:nb, 1, 1] = 1 - 2 * (x * x + z * z)
    Re[:nb, 1, 2] = 2 * (y * z - w * x)
    Re[:nb, 2, 0] = 2 * (x * z - w * y)
    Re[:nb, 2, 1] = 2 * (y * z + w * x)
    Re[:nb, 2, 2] = 1 - 2 * (x * x + y * y)
    Re[nb] = np.eye(3)
    Xe = np.zeros((nb + 1, 3))
    Xe[:nb] = state.positions
    V = np.matmul(Re[lay.rot_body], lay.rot_vec[:, :, None])[:, :, 0]
    return Xe, V


def evaluate(lay: Layout, state: State, targets: np.ndarray | None = None, jac: bool = True):
    """``C (m,)`` and, if ``jac``, ``J = ∂C/∂δ (m, 6n)`` at ``state`` for targets (SI).

    ``targets`` are the motor values a (FK) or end-effector values b (BK), in
    SI units, in model order; ``None`` means zeros.
    """
    Xe, V = _frames(lay, state)
    L = lay.L
    C = np.empty(lay.m)
    tg = np.zeros(len(lay.target_rows)) if targets is None else np.asarray(targets, dtype=float)

    # P1 coincidence
    RrA, RrB = V[lay.co_rA], V[lay.co_rB]
    C[lay.co_rows] = (Xe[lay.co_B] + RrB - Xe[lay.co_A] - RrA) / L

    # dot products
    P, Q = V[lay.dt_p], V[lay.dt_q]
    D = np.einsum("ij,ij->i", P, Q)
    C[lay.d2_rows] = D[lay.d2_idx] - lay.d2_c

    # P3 slide
    Ru = V[lay.sl_u]
    pA = Xe[lay.sl_A] + V[lay.sl_rA]
    pB = Xe[lay.sl_B] + V[lay.sl_rB]
    C[lay.sl_rows] = np.einsum("ij,ij->i", Ru, pB - pA) / L
    if len(lay.sl_rows):
        has = lay.sl_t >= 0
        C[lay.sl_rows[has]] -= tg[lay.sl_t[has]] / L

    # P4 angles
    yv = D[lay.an_y]
    xv = D[lay.an_x]
    has2 = lay.an_x2 >= 0
    if has2.any():
        x2 = D[lay.an_x2[has2]]
        x1 = xv[has2]
        xv = xv.copy()
        xv[has2] = np.sqrt(x1 * x1 + x2 * x2)
    C[lay.an_rows] = _wrap(lay.an_sign * np.arctan2(yv, xv) - tg[lay.an_t])

    # P5 points
    RrP = V[lay.pt_r]
    C[lay.pt_rows] = ((Xe[lay.pt_B] + RrP)[np.arange(len(lay.pt_rows)), lay.pt_k] - tg[lay.pt_t]) / L

    if not jac:
        return C, None

    # Jacobian entries, in the order of Layout.scatter
    cr = _cross(P, Q)  # ∂D/∂θ_A ; ∂D/∂θ_B = −cr
    parts = []
    parts.append((RrA[:, _SKEW_IDX] * _SKEW_SGN / L).ravel())  # +[R_A r]×/L
    parts.append((-RrB[:, _SKEW_IDX] * _SKEW_SGN / L).ravel())  # −[R_B r]×/L
    g2 = cr[lay.d2_idx]
    parts.append(g2.ravel())
    parts.append((-g2).ravel())
    parts.append((-Ru).ravel())
    parts.append(Ru.ravel())
    parts.append((_cross(Ru, pB - Xe[lay.sl_A]) / L).ravel())
    parts.append((_cross(V[lay.sl_rB], Ru) / L).ravel())
    if len(lay.an_rows):
        gy = cr[lay.an_y]
        gx = cr[lay.an_x]
        x1 = D[lay.an_x]
        if has2.any():
            gx = gx.copy()
            i2 = lay.an_x2[has2]
            gx[has2] = (x1[has2, None] * gx[has2] + D[i2][:, None] * cr[i2]) / xv[has2, None]
        den = xv * xv + yv * yv
        ga = (lay.an_sign / den)[:, None] * (xv[:, None] * gy - yv[:, None] * gx)
        parts.append(ga.ravel())
        parts.append((-ga).ravel())
    else:
        parts.append(np.zeros(0))
        parts.append(np.zeros(0))
    if len(lay.pt_rows):
        e = np.eye(3)[lay.pt_k]
        parts.append((_cross(RrP, e) / L).ravel())
    buf = lay.template.copy()
    buf[lay.scatter] = np.concatenate(parts)
    return C, buf[:-1].reshape(lay.m, lay.n)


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


def target_jacobian(lay: Layout) -> np.ndarray:
    """∂C/∂a (FK) or ∂C/∂b (BK), constant ``(m, n_targets)``: −1 (angles) or −1/L (lengths)."""
    G = np.zeros((lay.m, len(lay.target_rows)))
    G[lay.target_rows, np.arange(len(lay.target_rows))] = lay.target_scale
    return G
