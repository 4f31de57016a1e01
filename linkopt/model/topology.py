r"""The topology of a mechanism: its joint graph (bodies are nodes, the ground one of them), a spanning tree
grown from the ground, the joints on closed loops, and the loop axis that keeps a loop from moving.

Spanning tree (`spanning_tree`): grown from the ground, taking motors first, then the joints by their
type's ``tree_priority`` (`JointSpec`: fixed, prismatic, cylindrical and universal joints, then
revolute, and spherical joints last), so that the joints left out (the *cuts*, one per loop) are
spherical where possible (the simulators' exports, `linkopt.io`).

Loops (`loop_joints`): the joints that are not bridges of the body graph. A loop binds
(`faulty_loop_axis`) where its revolute axes show it: all axes of a loop but one parallel (a planar
loop), or all but one through one point c (a spherical loop, c the least-squares point of the other
axis lines, Σ (I − d dᵀ)(c − p) = 0).                                                              (TP1)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MechanismError
from .mechanism import GROUND, Mechanism

__all__ = ["TreeEdge", "spanning_tree", "loop_joints", "faulty_loop_axis", "axes_meeting_point"]

@dataclass(frozen=True)
class TreeEdge:
    """Joint ``joint`` (index) in the tree, from body ``parent`` to ``child``; ``forward``: parent is body A."""

    joint: int
    parent: int
    child: int
    forward: bool


def spanning_tree(mech: Mechanism) -> tuple[list[TreeEdge], list[int]]:
    """The tree edges (parents before children, from the ground) and the cut joints (indices)."""
    motor_joints = {m.joint for m in mech.motors}
    order = sorted(range(len(mech.joints)),
                   key=lambda i: (0 if i in motor_joints else mech.joints[i].spec.tree_priority, i))
    root = {}

    def find(b):
        while root.get(b, b) != b:
            b = root[b]
        return b

    tree, cuts = set(), []
    for i in order:
        j = mech.joints[i]
        ra, rb = find(j.body_a), find(j.body_b)
        if ra == rb:
            cuts.append(i)
        else:
            root[ra] = rb
            tree.add(i)
    edges, seen, frontier = [], {GROUND}, [GROUND]
    while frontier:
        b = frontier.pop(0)
        for i in sorted(tree):
            j = mech.joints[i]
            if b in (j.body_a, j.body_b):
                other = j.body_b if b == j.body_a else j.body_a
                if other not in seen:
                    seen.add(other)
                    frontier.append(other)
                    edges.append(TreeEdge(i, b, other, b == j.body_a))
    lost = [mech.bodies[k] for k in range(mech.n_bodies) if k not in seen]
    if lost:
        raise MechanismError(f"bodies {', '.join(lost)} are not connected to the ground {mech.ground!r} by joints; "
                             "an MJCF tree must reach every body", file=mech.source, path="joints")
    return edges, sorted(cuts)


def loop_joints(mech: Mechanism) -> list[int]:
    """The joints on a closed loop of the body graph (the ground a node): those that are not bridges."""
    edges = [(j.body_a, j.body_b) for j in mech.joints]

    def connected(skip: int, a: int, b: int) -> bool:
        seen, todo = {a}, [a]
        while todo:
            x = todo.pop()
            for k, (p, q) in enumerate(edges):
                if k != skip and x in (p, q):
                    y = q if x == p else p
                    if y not in seen:
                        seen.add(y)
                        todo.append(y)
        return b in seen

    return [k for k, (a, b) in enumerate(edges) if a == b or connected(k, a, b)]


def faulty_loop_axis(mech: Mechanism, loops: list[int]):
    """``(joint index, reason)`` of a revolute axis at odds with the others of the loops, or None."""
    rev = [i for i in loops if mech.joints[i].spec.is_hinge]
    if len(rev) < 3:
        return None
    d = np.array([mech.joints[i].axis for i in rev])
    p = np.array([mech.joints[i].at for i in rev])
    ls, unit = mech.units.length_scale, mech.units.length
    tol = 1e-6 * mech.reference_length
    for k, i in enumerate(rev):
        others = [m for m in range(len(rev)) if m != k]
        par = np.abs(np.cross(d[others], d[others[0]])).max() < 1e-9
        if par and np.linalg.norm(np.cross(d[k], d[others[0]])) > 1e-9:
            return i, (f"its axis {_vec(d[k])} is not parallel to the other revolute axes of the loop "
                       f"{_vec(d[others[0]])}: a planar loop moves only with parallel axes")
        if len(others) < 3 or par:
            continue
        c = axes_meeting_point(d[others], p[others], tol)
        if c is None:
            continue
        miss = float(np.linalg.norm((np.eye(3) - np.outer(d[k], d[k])) @ (c - p[k])))
        if miss > tol:
            return i, (f"its axis misses the point {_vec(c / ls)} {unit} where the other revolute axes of the "
                       f"loop meet, by {miss / ls:.4g} {unit}: a spherical loop moves only with every axis "
                       "through one centre")
    return None


def axes_meeting_point(d: np.ndarray, p: np.ndarray, tol: float) -> np.ndarray | None:
    """The point every line p_k + t d_k passes through within ``tol`` (m), the least-squares point of (TP1)
    ``(3,)``, or None (no single point: the lines are parallel or miss it)."""
    P = np.eye(3)[None] - d[:, :, None] * d[:, None, :]
    A, b = P.sum(0), np.einsum("kij,kj->i", P, p)
    if np.linalg.eigvalsh(A)[0] < 1e-6:
        return None
    c = np.linalg.solve(A, b)
    return c if float(np.linalg.norm(np.einsum("kij,kj->ki", P, c - p), axis=1).max()) <= tol else None


def _vec(v) -> str:
    return "[" + ", ".join(f"{x:.4g}" for x in np.where(np.abs(v) < 1e-12, 0.0, v)) + "]"
