"""The anchors of ``linkopt bench``: what linkopt's warm FK solve is measured against, in the same run.

**Closed-form five-bar** (the floor), compiled with numba. A planar five-bar: two grounded motors
M_l, M_r (revolute about ±z) turn cranks to the elbows E_l, E_r; two rods meet at the tip T.
From the rest pose (the file's joint locations): crank lengths l1_s = |E_s − M_s|, rod lengths
l2_s = |T − E_s|, rest crank angles α_s = atan2(E_s − M_s), and the assembly branch
σ = sign((E_r − E_l) × (T − E_l)) (2-D cross product, at rest). For motor angles a_s (rotation
of the crank about +z: a_s times the axis' z sign, negated when the crank is the joint's body A):

    E_s = M_s + l1_s (cos(α_s + a_s), sin(α_s + a_s))
    d = |E_r − E_l|,  u = (E_r − E_l)/d,  n = (−u_y, u_x)
    c = (l2_l² − l2_r² + d²) / (2d),   h = √(l2_l² − c²)                              (circle intersection)
    T = E_l + c u + σ h n          (NaN when l2_l² < c²: not assemblable)

**MuJoCo kinematic Gauss–Newton** on the same loop (`linkopt.io.mjcf_document`: the tree, the cut
joints as ``connect`` equalities). The closure residual and its Jacobian on the passive joints'
velocities, with the motors' ``qpos`` held:

    r(q) = [p(site1_k; q) − p(site2_k; q)]_k,    J = [jacSite(site1_k) − jacSite(site2_k)]_k[:, passive]
    (``mj_kinematics`` + ``mj_comPos`` for the positions and the Jacobians' frames)
    (JᵀJ) δ = Jᵀ r,   q ← q ⊖ δ (``mj_integratePos``),   until max|r| ≤ 1e-12 L (L: reference length)

Both are timed as a Python caller pays them (medians; the closed form per call over loops of many
calls) and checked against linkopt's FK of the same motor values: the closed form's tip against the
end-effector point, MuJoCo's body poses against linkopt's state, each ÷ L (quaternions: up to sign).
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np
from numba import njit

from ..io import mjcf_document
from ..model import GROUND, Mechanism

__all__ = ["NotFiveBar", "five_bar_geometry", "five_bar_tip", "closed_form_anchor", "MujocoLoop", "mujoco_loop",
           "mujoco_anchor", "GN_TOL"]

GN_TOL = 1e-12  # Gauss–Newton stops at max |closure residual| ≤ GN_TOL · L


class NotFiveBar(ValueError):
    """The mechanism is not a planar five-bar the closed form covers."""


def _planar_z(mech: Mechanism, j) -> float:
    """The z sign of a revolute joint's axis, if it is ±z; else raise."""
    ax = np.asarray(j.axis, dtype=float)
    if j.type != "revolute" or np.hypot(ax[0], ax[1]) > 1e-12 * np.linalg.norm(ax):
        raise NotFiveBar(f"joint {j.name} is not a revolute about z")
    return float(np.sign(ax[2]))


def five_bar_geometry(mech: Mechanism) -> np.ndarray:
    """The closed form's constants read off the mechanism (module docstring), metres and radians:
    ``[M_lx, M_ly, M_rx, M_ry, l1_l, l1_r, l2_l, l2_r, α_l, α_r, σ, s_l, s_r]`` (s_s: the motor's
    sign about +z). Raises `NotFiveBar` for anything but two grounded motors, two cranks, two rods
    and a tip joint, all revolute about z, in one plane, with the end effector at the tip."""
    if mech.n_motors != 2 or mech.n_bodies != 4 or len(mech.joints) != 5:
        raise NotFiveBar("not two motors, four moving bodies and five joints")
    joints = mech.joints
    legs = []
    for m in mech.motors:
        jm = joints[m.joint]
        if GROUND not in (jm.body_a, jm.body_b):
            raise NotFiveBar(f"motor {m.name} is not grounded")
        crank = jm.body_b if jm.body_a == GROUND else jm.body_a
        sign = _planar_z(mech, jm) * (1.0 if jm.body_a == GROUND else -1.0)
        elbow = [j for k, j in enumerate(joints) if k != m.joint and crank in (j.body_a, j.body_b)]
        if len(elbow) != 1:
            raise NotFiveBar(f"the crank of motor {m.name} is not a two-joint link")
        rod = elbow[0].body_b if elbow[0].body_a == crank else elbow[0].body_a
        legs.append((jm, elbow[0], rod, sign))
    (ml, el, rl, sl), (mr, er, rr, sr) = legs
    tips = [j for j in joints if {j.body_a, j.body_b} == {rl, rr}]
    if rl == rr or GROUND in (rl, rr) or len(tips) != 1:
        raise NotFiveBar("the rods do not meet at one tip joint")
    tip = tips[0]
    for j in (ml, mr, el, er, tip):
        _planar_z(mech, j)
    pts = np.array([ml.at, mr.at, el.at, er.at, tip.at], dtype=float)
    if np.ptp(pts[:, 2]) > 1e-12 * mech.reference_length:
        raise NotFiveBar("the joints are not in one plane z = const")
    for v in mech.end_effector:
        at = v.at if v.at is not None else (joints[v.joint].at if v.joint >= 0 else None)
        if v.kind != "point" or at is None or np.linalg.norm(np.asarray(at) - tip.at) > 1e-12 * mech.reference_length:
            raise NotFiveBar(f"end-effector variable {v.name} is not a coordinate of the tip")
    Ml, Mr, El, Er, T = pts[:, :2]
    cross = (Er - El)[0] * (T - El)[1] - (Er - El)[1] * (T - El)[0]
    if cross == 0.0:
        raise NotFiveBar("the rest pose is forward-singular: no branch")
    return np.array([*Ml, *Mr, np.linalg.norm(El - Ml), np.linalg.norm(Er - Mr), np.linalg.norm(T - El),
                     np.linalg.norm(T - Er), math.atan2(*(El - Ml)[::-1]), math.atan2(*(Er - Mr)[::-1]),
                     math.copysign(1.0, cross), sl, sr])


@njit(cache=True)
def five_bar_tip(g, a_l, a_r):
    """The tip (x, y) in metres for motor angles ``a_l``, ``a_r`` (rad, from rest) on the rest
    branch; ``(nan, nan)`` where the rods cannot meet. ``g``: `five_bar_geometry`."""
    el_x = g[0] + g[4] * math.cos(g[8] + g[11] * a_l)
    el_y = g[1] + g[4] * math.sin(g[8] + g[11] * a_l)
    er_x = g[2] + g[5] * math.cos(g[9] + g[12] * a_r)
    er_y = g[3] + g[5] * math.sin(g[9] + g[12] * a_r)
    dx, dy = er_x - el_x, er_y - el_y
    d = math.sqrt(dx * dx + dy * dy)
    if d == 0.0:
        return math.nan, math.nan
    ux, uy = dx / d, dy / d
    c = (g[6] * g[6] - g[7] * g[7] + d * d) / (2.0 * d)
    h2 = g[6] * g[6] - c * c
    if h2 < 0.0:
        return math.nan, math.nan
    h = g[10] * math.sqrt(h2)
    return el_x + c * ux - h * uy, el_y + c * uy + h * ux


def _loop_timer(fn, calls: int):
    """A timer: one call returns the seconds per call of ``fn()`` over a loop of ``calls`` calls."""

    def timer() -> float:
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        return (time.perf_counter() - t0) / calls

    return timer


def closed_form_anchor(mech: Mechanism, a, ee, calls: int = 1000) -> tuple[dict, Callable[[], float] | None]:
    """The compiled closed form at motor values ``a`` (SI): its agreement with linkopt's
    end-effector values ``ee`` there (max |difference| ÷ L), and a timer (seconds per call over
    ``calls`` calls); ``({"status": "not a five-bar", "detail": why}, None)`` for other mechanisms."""
    try:
        g = five_bar_geometry(mech)
    except NotFiveBar as e:
        return {"status": "not a five-bar", "detail": str(e)}, None
    al, ar = float(a[0]), float(a[1])
    tip = np.array(five_bar_tip(g, al, ar))  # the first call compiles, or loads the cache
    err = max(abs(tip[v.coordinate] - b) for v, b in zip(mech.end_effector, ee)) / mech.reference_length
    return {"status": "ok", "calls_per_timing": int(calls), "agreement": float(err)}, \
        _loop_timer(lambda: five_bar_tip(g, al, ar), calls)


class MujocoLoop:
    """A mechanism's MJCF model (`linkopt.io.mjcf_document`) and its loop closure for Gauss–Newton."""

    def __init__(self, mech: Mechanism):
        import mujoco

        self.mj, self.L = mujoco, mech.reference_length
        self.m = mujoco.MjModel.from_xml_string(mjcf_document(mech)[0])
        self.d = mujoco.MjData(self.m)
        m = self.m
        self.pairs = []
        for k in range(m.neq):
            if int(m.eq_type[k]) != int(mujoco.mjtEq.mjEQ_CONNECT) or int(m.eq_objtype[k]) != int(mujoco.mjtObj.mjOBJ_SITE):
                raise NotImplementedError(f"loop closure {m.equality(k).name} is not a connect between sites")
            self.pairs.append((int(m.eq_obj1id[k]), int(m.eq_obj2id[k])))
        motor_joints = [m.joint(mech.joints[x.joint].name) for x in mech.motors]
        if any(int(j.type[0]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)) for j in motor_joints):
            raise NotImplementedError("a motor is not a hinge or slide of the tree")
        self.motor_q = np.array([j.qposadr[0] for j in motor_joints], dtype=int)
        motor_dofs = {int(j.dofadr[0]) for j in motor_joints}
        self.free = np.array([i for i in range(m.nv) if i not in motor_dofs], dtype=int)
        self.bodies = np.array([m.body(b).id for b in mech.bodies], dtype=int)
        n = 3 * len(self.pairs)
        self.r, self.J = np.zeros(n), np.zeros((n, m.nv))
        self._j1, self._j2, self._dq = np.zeros((3, m.nv)), np.zeros((3, m.nv)), np.zeros(m.nv)

    def residual(self) -> float:
        """Kinematics at ``d.qpos``; fills ``r`` and ``J``; returns max |r| (metres)."""
        mj, m, d = self.mj, self.m, self.d
        mj.mj_kinematics(m, d)
        mj.mj_comPos(m, d)
        for k, (s1, s2) in enumerate(self.pairs):
            self.r[3 * k:3 * k + 3] = d.site_xpos[s1] - d.site_xpos[s2]
            mj.mj_jacSite(m, d, self._j1, None, s1)
            mj.mj_jacSite(m, d, self._j2, None, s2)
            np.subtract(self._j1, self._j2, out=self.J[3 * k:3 * k + 3])
        return float(np.max(np.abs(self.r))) if len(self.r) else 0.0

    def solve(self, q_start: np.ndarray, a, max_iter: int = 50) -> tuple[int, float]:
        """Gauss–Newton (module docstring) from ``q_start`` with the motors at ``a`` (SI):
        (iterations, final max |r| ÷ L); the solution is left in ``d.qpos``."""
        d, tol = self.d, GN_TOL * self.L
        d.qpos[:] = q_start
        d.qpos[self.motor_q] = a
        res = self.residual()
        it = 0
        while res > tol and it < max_iter:
            Jf = self.J[:, self.free]
            A, g = Jf.T @ Jf, Jf.T @ self.r
            try:
                step = np.linalg.solve(A, g)
            except np.linalg.LinAlgError:
                step = np.linalg.lstsq(Jf, self.r, rcond=None)[0]
            self._dq[:] = 0.0
            self._dq[self.free] = -step
            self.mj.mj_integratePos(self.m, d.qpos, self._dq, 1.0)
            res = self.residual()
            it += 1
        return it, res / self.L

    def pose_error(self, state) -> float:
        """Max difference of the bodies' poses from a linkopt `State` (positions ÷ L; quaternions
        up to sign), at the last `residual`."""
        xp, xq = self.d.xpos[self.bodies], self.d.xquat[self.bodies]
        dp = np.max(np.abs(xp - state.positions)) / self.L
        dq = np.max(np.minimum(np.abs(xq - state.quaternions).max(axis=1),
                               np.abs(xq + state.quaternions).max(axis=1)))
        return float(max(dp, dq))


def mujoco_loop(mech: Mechanism) -> MujocoLoop | None:
    """The mechanism's `MujocoLoop`, or None when ``mujoco`` is not installed."""
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return None
    return MujocoLoop(mech)


def mujoco_anchor(mech: Mechanism, a0, a1, state1) -> tuple[dict, Callable[[], float] | None]:
    """MuJoCo's kinematic Gauss–Newton from its assembled pose at ``a0`` to the motors at ``a1``
    (SI): iterations, final residual ÷ L and the agreement of its body poses with linkopt's FK
    ``state1`` at ``a1``, and a timer of that solve (seconds); ``({"status": why}, None)`` without
    mujoco ("not installed") or for a loop closure it does not handle ("unsupported")."""
    try:
        loop = mujoco_loop(mech)
    except NotImplementedError as e:
        return {"status": "unsupported", "detail": str(e)}, None
    if loop is None:
        return {"status": "not installed"}, None
    _, res0 = loop.solve(np.zeros(loop.m.nq), a0)
    if res0 > GN_TOL:
        return {"status": "unsupported", "detail": f"no assembly at the start pose (residual {res0:.2g} L)"}, None
    q0 = loop.d.qpos.copy()
    it, res = loop.solve(q0, a1)
    info = {"status": "ok" if res <= GN_TOL else "not converged", "iterations": int(it), "residual": float(res),
            "agreement": loop.pose_error(state1), "tolerance": GN_TOL, "mujoco": loop.mj.__version__}

    def timer() -> float:
        t0 = time.perf_counter()
        loop.solve(q0, a1)
        return time.perf_counter() - t0

    return info, timer
