"""The rank check of a loaded mechanism: its mobility, then FK and BK Jacobians at rest of full column rank.

With J (m, 6n) a constraint Jacobian at the rest state (`linkopt.kinematics`),
the free motions are its null space by the rank rule (M2) of `linkopt.kinematics.null_space`
(singular values below 1e-9 · max(1, σ_max) count as zero); a body takes part where their share
of its 6 columns exceeds 1e-6. A Jacobian that is not finite (or whose SVD does not converge) is
reported as a `MechanismError`, never raised as a numerical exception.

Mobility: with J_j the joints' rows only (C_FK without its motor rows), the
mechanism has DOF = 6n − rank J_j free motions with the motors free; it must
have exactly one per motor. DOF < n_motors is *locked*: the message names the
bodies that cannot move (no share in the free motions), the motors that cannot
turn (motor row g_k with g_k · v = 0 for every free motion v), the joints of its
closed loops and, where the loop's revolute axes show it, the joint at fault
(`linkopt.model.loop_joints`, `linkopt.model.faulty_loop_axis`, (TP1)).
DOF > n_motors is *over-mobile*: the free motions left with the motors locked
(the FK rank check below) name the bodies.
"""

from __future__ import annotations

import numpy as np

from ..kinematics import RANK_TOL, evaluate, layout, null_space, rest_state
from ..model import JOINT_SPECS, Mechanism, faulty_loop_axis, loop_joints
from .checks import Context
from .messages import count_noun

__all__ = ["check_determined"]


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
        tol = RANK_TOL * max(1.0, float(sv_full[0]))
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
            balls = [j.name for j in mech.joints if _free_to_spin(j.spec) and bi in (j.body_a, j.body_b)]
            if len(balls) >= 2:
                msg += (f". {b} has {mech.joints[mech.joint_index(balls[0])].type} joints at both ends "
                        f"({', '.join(balls)}) and can spin about its own axis: make one of them a "
                        f"{_two_rotations()} joint")
                where = cj.child(doc["joints"], balls[-1])
                break
        else:
            if kind == "bk":
                msg += (". The rest pose is a backward singularity or the end-effector variables do not fix "
                        "the mechanism; choose end-effector variables that determine it, or a rest pose away "
                        "from the workspace boundary")
            else:
                msg += ("; add joints or change joint types so that locking the motors holds every body "
                        f"({_freedoms()})")
        raise where.error(msg)


def _free_to_spin(spec) -> bool:
    """Three rotations about a point and nothing else (a ball joint): two of them let a body spin."""
    return spec.rotations == 3 and spec.translations == 0


def _two_rotations() -> str:
    return next((t for t, s in JOINT_SPECS.items() if s.rotations == 2 and s.translations == 0), "universal")


def _freedoms() -> str:
    """``a spherical joint allows 3 rotations, a universal 2, a revolute 1``: the rotating types, by how many."""
    rotating = sorted((s for s in JOINT_SPECS.values() if s.rotations and not s.translations), key=lambda s: -s.rotations)
    words = [f"a {s.name} {s.rotations}" for s in rotating]
    if words:
        words[0] = f"a {rotating[0].name} joint allows {rotating[0].rotations} rotations"
    return ", ".join(words)


def _mobility(mech: Mechanism, s0, cj: Context, doc: dict) -> int:
    """DOF with the motors free (module docstring); a locked mechanism is an error at ``joints``."""
    lay = layout(mech, "fk")
    with np.errstate(all="ignore"):
        J = evaluate(lay, s0, None)[1]
    if not np.all(np.isfinite(J)):
        return mech.n_motors  # the rank check below says so
    try:
        null = null_space(np.delete(J, lay.target_rows, axis=0))
    except np.linalg.LinAlgError:
        return mech.n_motors
    dof = null.shape[0]
    if dof >= mech.n_motors:
        return dof
    share = np.sqrt((null.reshape(dof, -1, 6) ** 2).sum(axis=(0, 2))) if dof else np.zeros(mech.n_bodies)
    still = [mech.bodies[i] for i in np.flatnonzero(share <= 1e-6)]
    turn = np.abs(J[lay.target_rows] @ null.T).max(axis=1) if dof else np.zeros(mech.n_motors)
    stuck = [m.name for m, t in zip(mech.motors, turn) if t <= 1e-6]
    loops = loop_joints(mech)
    msg = (f"the mechanism is locked at rest: with the motors free it has {count_noun(dof, 'free motion')}, "
           f"it needs {mech.n_motors} (one per motor: {', '.join(m.name for m in mech.motors)})")
    if still:
        msg += f"; {', '.join(still)} cannot move"
    if stuck:
        msg += f"; motor{'s' if len(stuck) > 1 else ''} {', '.join(stuck)} cannot turn"
    where = cj
    fault = faulty_loop_axis(mech, loops)
    if fault is not None:
        ji, why = fault
        msg += f"; joint {mech.joints[ji].name!r}: {why}"
        where = cj.child(doc["joints"], mech.joints[ji].name)
    if loops:
        msg += f"; check the axes and locations of the joints of its closed loops: " \
               f"{', '.join(mech.joints[i].name for i in loops)}"
    raise where.error(msg)
