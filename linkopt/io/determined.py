"""The rank check of a loaded mechanism: its mobility, then FK and BK Jacobians at rest of full column rank.

With J (m, 6n) a constraint Jacobian at the rest state (`linkopt.kinematics`),
the free motions are the right singular vectors of singular values below
1e-9 · max(1, σ_max); a body takes part where their share of its 6 columns
exceeds 1e-6. A Jacobian that is not finite (or whose SVD does not converge) is
reported as a `MechanismError`, never raised as a numerical exception.

Mobility: with J_j the joints' rows only (C_FK without its motor rows), the
mechanism has DOF = 6n − rank J_j free motions with the motors free; it must
have exactly one per motor. DOF < n_motors is *locked*: the message names the
bodies that cannot move (no share in the free motions), the motors that cannot
turn (motor row g_k with g_k · v = 0 for every free motion v), the joints of its
closed loops (the joints that are not bridges of the body graph) and, where the
loop's revolute axes show it, the joint at fault: all axes of a loop but one
parallel (a planar loop), or all but one through one point c (a spherical loop,
c the least-squares point of the other axis lines, Σ (I − d dᵀ)(c − p) = 0).
DOF > n_motors is *over-mobile*: the free motions left with the motors locked
(the FK rank check below) name the bodies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import evaluate, layout, rest_state
from ..model import Mechanism
from .checks import Context
from .messages import count_noun

__all__ = ["check_determined", "Mobility", "mobility"]


@dataclass(frozen=True)
class Mobility:
    """The free motions at rest (module docstring): ``free`` with the motors free (the joints' rows
    only), ``locked`` with them locked (C_FK), each an orthonormal basis ``(k, 6n)`` of tangent
    vectors (`linkopt.kinematics`: ``[δx/L, δθ]`` per body)."""

    free: np.ndarray
    locked: np.ndarray

    @property
    def dof(self) -> int:
        """Degrees of freedom with the motors free (DOF = 6n − rank of the joints' rows)."""
        return int(self.free.shape[0])

    @property
    def uncontrolled(self) -> int:
        """Free motions left with the motors locked: motions no motor controls."""
        return int(self.locked.shape[0])


def mobility(mech: Mechanism) -> Mobility:
    """The rest pose's free motions with the motors free and locked (the loader's rank rule)."""
    s0 = rest_state(mech)
    lay = layout(mech, "fk")
    with np.errstate(all="ignore"):
        J = evaluate(lay, s0, None)[1]
    if not np.all(np.isfinite(J)):
        raise np.linalg.LinAlgError("the constraint Jacobian at rest is not finite")
    return Mobility(_null_space(np.delete(J, lay.target_rows, axis=0)), _null_space(J))


def check_determined(mech: Mechanism, root: Context, doc: dict) -> None:
    """The mechanism must move (one free motion per motor), and the FK and BK Jacobians at rest must
    have full column rank.

    A locked mechanism's error names the bodies, motors and joints involved; a rank deficit means
    free motions at rest: the error names how many, the bodies that take part, and points at the
    joint (or block) to change.
    """
    s0 = rest_state(mech)
    cj = root.child(doc, "joints")
    dof = _mobility(mech, s0, cj, doc)
    for kind, what in (("fk", "with the motors locked"), ("bk", "with the end effector held")):
        with np.errstate(all="ignore"):
            _, J = evaluate(layout(mech, kind), s0, None)
        m, n = J.shape
        try:
            if not np.all(np.isfinite(J)):
                raise np.linalg.LinAlgError("not finite")
            sv, V = np.linalg.svd(J)[1:]
        except np.linalg.LinAlgError:
            raise cj.error(f"cannot check that the mechanism is determined at rest {what}: its constraint "
                           "Jacobian is not finite or its SVD did not converge; check the joints' coordinates "
                           "and axes for extreme values") from None
        sv_full = np.zeros(n)
        sv_full[: len(sv)] = sv
        tol = 1e-9 * max(1.0, float(sv_full[0]))
        free = int(np.sum(sv_full < tol))
        if free == 0:
            continue
        null = V[n - free:]  # the free motions, 6 columns per moving body
        share = np.sqrt((null.reshape(free, -1, 6) ** 2).sum(axis=(0, 2)))
        involved = [mech.bodies[i] for i in np.flatnonzero(share > 1e-6)]
        rows = f"{m} constraint rows for {n} unknowns, 6 per moving body"
        over = (f"the mechanism is over-mobile: with the motors free it has {count_noun(dof, 'free motion')} "
                f"at rest for {count_noun(mech.n_motors, 'motor')}, so it is ") if kind == "fk" and dof > mech.n_motors \
            else "the mechanism is "
        msg = over + (f"not determined at rest {what}: {count_noun(free, 'free motion')} "
               f"involving {', '.join(involved)} "
               f"({'too few constraints: ' + rows if m < n else rows + f', rank {n - free}'})")
        where = cj if kind == "fk" else root.child(doc, "end_effector")
        for b in involved:
            bi = mech.bodies.index(b)
            balls = [j.name for j in mech.joints if j.type == "spherical" and bi in (j.body_a, j.body_b)]
            if len(balls) >= 2:
                msg += (f". {b} has spherical joints at both ends ({', '.join(balls)}) and can spin about its "
                        "own axis: make one of them a universal joint")
                where = cj.child(doc["joints"], balls[-1])
                break
        else:
            if kind == "bk":
                msg += (". The rest pose is a backward singularity or the end-effector variables do not fix "
                        "the mechanism; choose end-effector variables that determine it, or a rest pose away "
                        "from the workspace boundary")
            else:
                msg += ("; add joints or change joint types so that locking the motors holds every body "
                        "(a spherical joint allows 3 rotations, a universal 2, a revolute 1)")
        raise where.error(msg)


def _null_space(J: np.ndarray, tol_factor: float = 1e-9) -> np.ndarray:
    """The free motions of ``J`` as rows ``(k, n)`` (orthonormal), rank as in the module docstring."""
    n = J.shape[1]
    if J.shape[0] == 0:
        return np.eye(n)
    sv, V = np.linalg.svd(J)[1:]
    sv_full = np.zeros(n)
    sv_full[: len(sv)] = sv
    free = int(np.sum(sv_full < tol_factor * max(1.0, float(sv_full[0]))))
    return V[n - free:]


def _mobility(mech: Mechanism, s0, cj: Context, doc: dict) -> int:
    """DOF with the motors free (module docstring); a locked mechanism is an error at ``joints``."""
    lay = layout(mech, "fk")
    with np.errstate(all="ignore"):
        J = evaluate(lay, s0, None)[1]
    if not np.all(np.isfinite(J)):
        return mech.n_motors  # the rank check below says so
    try:
        null = _null_space(np.delete(J, lay.target_rows, axis=0))
    except np.linalg.LinAlgError:
        return mech.n_motors
    dof = null.shape[0]
    if dof >= mech.n_motors:
        return dof
    share = np.sqrt((null.reshape(dof, -1, 6) ** 2).sum(axis=(0, 2))) if dof else np.zeros(mech.n_bodies)
    still = [mech.bodies[i] for i in np.flatnonzero(share <= 1e-6)]
    turn = np.abs(J[lay.target_rows] @ null.T).max(axis=1) if dof else np.zeros(mech.n_motors)
    stuck = [m.name for m, t in zip(mech.motors, turn) if t <= 1e-6]
    loops = _loop_joints(mech)
    msg = (f"the mechanism is locked at rest: with the motors free it has {count_noun(dof, 'free motion')}, "
           f"it needs {mech.n_motors} (one per motor: {', '.join(m.name for m in mech.motors)})")
    if still:
        msg += f"; {', '.join(still)} cannot move"
    if stuck:
        msg += f"; motor{'s' if len(stuck) > 1 else ''} {', '.join(stuck)} cannot turn"
    where = cj
    fault = _faulty_axis(mech, loops)
    if fault is not None:
        ji, why = fault
        msg += f"; joint {mech.joints[ji].name!r}: {why}"
        where = cj.child(doc["joints"], mech.joints[ji].name)
    if loops:
        msg += f"; check the axes and locations of the joints of its closed loops: " \
               f"{', '.join(mech.joints[i].name for i in loops)}"
    raise where.error(msg)


def _loop_joints(mech: Mechanism) -> list[int]:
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


def _faulty_axis(mech: Mechanism, loops: list[int]):
    """``(joint index, reason)`` of a revolute axis at odds with the others of the loops, or None."""
    rev = [i for i in loops if mech.joints[i].type == "revolute"]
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
        P = np.eye(3)[None] - d[others, :, None] * d[others, None, :]
        A, b = P.sum(0), np.einsum("kij,kj->i", P, p[others])
        if np.linalg.eigvalsh(A)[0] < 1e-6:
            continue
        c = np.linalg.solve(A, b)
        if np.max(np.linalg.norm(np.einsum("kij,kj->ki", P, c - p[others]), axis=1)) > tol:
            continue
        miss = float(np.linalg.norm((np.eye(3) - np.outer(d[k], d[k])) @ (c - p[k])))
        if miss > tol:
            return i, (f"its axis misses the point {_vec(c / ls)} {unit} where the other revolute axes of the "
                       f"loop meet, by {miss / ls:.4g} {unit}: a spherical loop moves only with every axis "
                       "through one centre")
    return None


def _vec(v) -> str:
    return "[" + ", ".join(f"{x:.4g}" for x in np.where(np.abs(v) < 1e-12, 0.0, v)) + "]"
