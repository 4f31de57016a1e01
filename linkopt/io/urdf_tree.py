r"""The kinematic tree of a URDF: link frames at joint values q, and the loop closures' residual with
its Jacobian, for the assembly (`linkopt.io.assembly`).

A link's world frame is its parent's composed with the joint's origin (R₀, p₀) and the joint's own
motion M(q_j): R = R_p R₀ R_m(q_j), p = p_p + R_p p₀ + R_p R₀ p_m(q_j), with

    revolute   R_m = Rot(a, q)              prismatic  p_m = a q
    universal  R_m = Rot(a₁, q₁) Rot(a₂, q₂)   spherical  R_m = exp([q]×), q (3,) a rotation vector

(a, a₁, a₂ unit axes in the joint frame). Each joint value k moves the links below it by a world
twist (ω_k, v_k) (a point x moves by ω_k × x + v_k, a frame R by [ω_k]× R), with o = p_p + R_p p₀
the joint's centre and R_o = R_p R₀:

    revolute   ω = R_o a,  v = o × ω          prismatic  ω = 0,  v = R_o a
    universal  ω₁ = R_o a₁,  ω₂ = R_o Rot(a₁, q₁) a₂,  v = o × ω
    spherical  ω_k = R_o J_l(q) e_k,  v = o × ω,   J_l(q) = I + (1 − cos θ)/θ² [q]× + (θ − sin θ)/θ³ [q]×²

(J_l the left Jacobian of SO(3), θ = ‖q‖). The residual of closures (A, B) with size L is

    r = [(p_A − p_B)/L ;  (R_A − R_B)/√2 for a 6d pair (9 entries, row-major)],

smooth everywhere and zero only when the frames coincide (a rotation-vector residual is not
differentiable at a half turn, where Onshape exports often start), and

    ∂r/∂q_k = [(ω_k × p_A + v_k)·[k above A] − (ω_k × p_B + v_k)·[k above B]]/L, and for 6d
              ([ω_k]× R_A·[k above A] − [ω_k]× R_B·[k above B])/√2.

`tests/test_import.py` checks ∂r/∂q against central differences on random q.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from ..model import axis_angle_matrix, skew

__all__ = ["TreeJoint", "Tree", "DIMS"]

#: values per joint kind
DIMS = {"revolute": 1, "prismatic": 1, "universal": 2, "spherical": 3, "fixed": 0}


@dataclass
class TreeJoint:
    """A URDF joint of the tree: its local origin (R0, p0) in the parent link, kind, local axis
    (``(3,)``; a universal joint's ``(2, 3)``), the number of values, its element."""

    name: str
    parent: str
    child: str
    R0: np.ndarray
    p0: np.ndarray
    kind: str
    axis: np.ndarray
    dims: int
    el: ET.Element

    def motion(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The joint's own motion (R_m, p_m) at values ``q`` (``dims``,)."""
        if self.kind == "revolute":
            return axis_angle_matrix(self.axis, float(q[0])), np.zeros(3)
        if self.kind == "prismatic":
            return np.eye(3), self.axis * float(q[0])
        if self.kind == "universal":
            return axis_angle_matrix(self.axis[0], float(q[0])) @ axis_angle_matrix(self.axis[1], float(q[1])), \
                np.zeros(3)
        if self.kind == "spherical":
            n = float(np.linalg.norm(q))
            return (axis_angle_matrix(q / n, n) if n > 0 else np.eye(3)), np.zeros(3)
        return np.eye(3), np.zeros(3)

    def world_axes(self, Ro: np.ndarray, q: np.ndarray) -> np.ndarray:
        """ω of each value (module docstring) ``(dims, 3)``, given R_o = R_p R₀."""
        if self.kind in ("revolute", "prismatic"):
            return (Ro @ self.axis)[None]
        if self.kind == "universal":
            return np.array([Ro @ self.axis[0], Ro @ axis_angle_matrix(self.axis[0], float(q[0])) @ self.axis[1]])
        if self.kind == "spherical":
            return (Ro @ _left_jacobian(q)).T
        return np.zeros((0, 3))


def _left_jacobian(q: np.ndarray) -> np.ndarray:
    t = float(np.linalg.norm(q))
    K = skew(q)
    if t < 1e-8:
        return np.eye(3) + 0.5 * K
    return np.eye(3) + (1.0 - math.cos(t)) / t ** 2 * K + (t - math.sin(t)) / t ** 3 * (K @ K)


class Tree:
    """The tree of ``joints`` (parents before children) below ``root``: frames, twists, residual."""

    def __init__(self, root: str, joints: list[TreeJoint]):
        self.root, self.joints = root, joints
        self.offset = np.cumsum([0] + [t.dims for t in joints])
        self.n = int(self.offset[-1])
        self.above = {root: np.zeros(self.n, dtype=bool)}  # link -> the values that move it
        for t, k in zip(joints, self.offset):
            m = self.above[t.parent].copy()
            m[k:k + t.dims] = True
            self.above[t.child] = m

    def frames(self, q: np.ndarray, twists: bool = False):
        """Every link's world frame (R, p) at joint values ``q``; with ``twists`` also (ω, v) ``(n, 3)`` each."""
        out = {self.root: (np.eye(3), np.zeros(3))}
        W, V = np.zeros((self.n, 3)), np.zeros((self.n, 3))
        for t, k in zip(self.joints, self.offset):
            R, p = out[t.parent]
            Rm, pm = t.motion(q[k:k + t.dims])
            Ro, o = R @ t.R0, p + R @ t.p0
            out[t.child] = (Ro @ Rm, o + Ro @ pm)
            if twists and t.dims:
                w = t.world_axes(Ro, q[k:k + t.dims])
                if t.kind == "prismatic":
                    V[k] = w[0]
                else:
                    W[k:k + t.dims], V[k:k + t.dims] = w, np.cross(o, w)
        return (out, W, V) if twists else out

    def residual(self, pairs: list[tuple[str, str, str]], L: float):
        """r(q, jac=False) of closures ``pairs`` (link A, link B, "3d" | "6d"): r, or (r, ∂r/∂q)."""
        s2 = math.sqrt(2.0)

        def fun(q, jac: bool = False):
            got = self.frames(q, twists=jac)
            links, W, V = got if jac else (got, None, None)
            r, rows = [], []
            for la, lb, kind in pairs:
                (Ra, pa), (Rb, pb) = links[la], links[lb]
                r.append((pa - pb) / L)
                if kind == "6d":
                    r.append((Ra - Rb).ravel() / s2)
                if jac:
                    ma, mb = self.above[la][:, None], self.above[lb][:, None]
                    dp = (np.cross(W, pa) + V) * ma - (np.cross(W, pb) + V) * mb
                    rows.append(dp.T / L)
                    if kind == "6d":
                        K = skew(W)
                        dR = (K @ Ra) * ma[:, :, None] - (K @ Rb) * mb[:, :, None]
                        rows.append(dR.reshape(self.n, 9).T / s2)
            rv = np.concatenate(r) if r else np.zeros(0)
            return (rv, np.vstack(rows) if rows else np.zeros((0, self.n))) if jac else rv

        return fun
