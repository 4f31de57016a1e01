"""The rank check of a loaded mechanism: FK and BK Jacobians at rest must have full column rank.

With J (m, 6n) the constraint Jacobian at the rest state (`linkopt.kinematics`),
the free motions are the right singular vectors of singular values below
1e-9 · max(1, σ_max); a body takes part where their share of its 6 columns
exceeds 1e-6. A Jacobian that is not finite (or whose SVD does not converge) is
reported as a `MechanismError`, never raised as a numerical exception.
"""

from __future__ import annotations

import numpy as np

from ..kinematics import evaluate, layout, rest_state
from ..model import Mechanism
from .checks import Context
from .messages import count_noun

__all__ = ["check_determined"]


def check_determined(mech: Mechanism, root: Context, doc: dict) -> None:
    """The FK and BK Jacobians at rest must have full column rank.

    A rank deficit means free motions at rest: the error names how many, the
    bodies that take part, and points at the joint (or block) to change.
    """
    s0 = rest_state(mech)
    cj = root.child(doc, "joints")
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
        msg = (f"the mechanism is not determined at rest {what}: {count_noun(free, 'free motion')} "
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
