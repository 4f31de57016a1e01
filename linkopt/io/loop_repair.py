r"""Loop closures the right size: make an imported mechanism's mobility equal its motors.

The mobility check (`linkopt.kinematics.mobility`: DOF = 6n − rank of the joints' rows at rest)
tells two faults apart, and `repair_loops` mends each by the smallest change of one joint's type,
one change at a time, until DOF = motors and no free motion is left with the motors locked:

* DOF < motors (locked): a weld (a ``6d`` closure, an MJCF ``weld``) over-constrains its loop,
  typically a planar loop, whose weld adds three rows the loop already satisfies and three it
  cannot. The closure is relaxed to the joint its loop can move through: with N the free motions
  of the mechanism *without* the closure and, for each, the relative twist of body B about body A
  at the closure's point p, (ω, v) = (θ_B − θ_A, L(x̃_B − x̃_A) + (θ_B − θ_A) × p), the space R of
  the rotations about p the loop allows ({ω : (ω, 0) in their span}) gives the candidates:
  a revolute joint about an axis in R (the loop's own revolute axes first, then the world axes,
  then R's basis), a universal joint on two perpendicular axes of R, a spherical joint if R is
  three-dimensional. The first that raises DOF without adding a motion the motors do not control
  is kept.
* a free motion with the motors locked (a body spinning on two coaxial revolute joints, a rod with
  ball joints at both ends): a passive joint the motion turns is tightened, the least change first:
  a spherical joint made universal about two axes perpendicular to the spin, then a universal
  joint made revolute, then a revolute joint made fixed; the first that removes that motion alone
  (DOF falls by as much as the uncontrolled motions do). If DOF then falls below the motors (a
  motor whose motion the spin had taken), a weld is relaxed by the first rule.

What it changes is returned, one sentence per change, and written beside the joint in the file.
A mechanism it cannot mend is left as it is: the loader's own message then says why.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..model import GROUND, perpendicular_basis
from ..kinematics import Mobility, mobility
from .imported import ImportedModel, ImportJoint, to_mechanism

__all__ = ["repair_loops", "relative_twists"]

_TOL = 1e-7


def relative_twists(mech, basis: np.ndarray, body_a: int, body_b: int, p: np.ndarray) -> np.ndarray:
    """``(k, 6)``: for each tangent vector of ``basis`` ``(k, 6n)``, the twist (ω, v) of body B relative
    to body A about the point ``p`` (module docstring)."""
    L = mech.reference_length

    def motion(b):
        if b == GROUND:
            return np.zeros((len(basis), 3)), np.zeros((len(basis), 3))
        return basis[:, 6 * b + 3:6 * b + 6], L * basis[:, 6 * b:6 * b + 3]

    wa, xa = motion(body_a)
    wb, xb = motion(body_b)
    w = wb - wa
    return np.hstack([w, xb - xa + np.cross(w, p)])


def _span(rows: np.ndarray, tol: float = _TOL) -> np.ndarray:
    """An orthonormal basis ``(r, d)`` of the span of ``rows``."""
    if rows.size == 0:
        return np.zeros((0, rows.shape[1] if rows.ndim == 2 else 3))
    u, s, vt = np.linalg.svd(rows, full_matrices=False)
    return vt[: int(np.sum(s > tol * max(1.0, s[0])))]


def _rotations(T: np.ndarray, L: float) -> np.ndarray:
    """The rotation axes (orthonormal rows) of the span of twists ``T`` ``(k, 6)`` with v = 0."""
    S = _span(np.hstack([T[:, :3], T[:, 3:] / L]))
    if len(S) == 0:
        return np.zeros((0, 3))
    _, s, vt = np.linalg.svd(S[:, 3:].T) if len(S) else (None, np.zeros(0), None)
    rank = int(np.sum(s > _TOL))
    combos = vt[rank:]  # combinations of S's rows with no translation
    return _span(combos @ S[:, :3]) if len(combos) else np.zeros((0, 3))


def _with(model: ImportedModel, j: ImportJoint, jtype: str, axes) -> list[ImportJoint]:
    new = replace(j, type=jtype, axes=np.array(axes, dtype=float).reshape(-1, 3))
    return [new if x is j else x for x in model.joints]


def _mob(model: ImportedModel, joints: list[ImportJoint]) -> Mobility:
    return mobility(to_mechanism(model, joints=joints))


def _axis_text(a) -> str:
    return "[" + ", ".join(f"{x:.4g}" for x in np.where(np.abs(a) < 1e-12, 0.0, a)) + "]"


def _relaxations(model: ImportedModel, j: ImportJoint):
    """Candidate (type, axes, words) for a weld closure ``j`` (module docstring)."""
    rest = [x for x in model.joints if x is not j]
    mech = to_mechanism(model, joints=rest)
    names = mech.bodies
    ia, ib = (GROUND if b == model.ground else names.index(b) for b in (j.a, j.b))
    R = _rotations(relative_twists(mech, mobility(mech).free, ia, ib, j.at), mech.reference_length)
    if len(R) == 0:
        return []
    axes = [x.axes[0] for x in model.joints if x.type == "revolute" and {x.a, x.b} & {j.a, j.b}]
    axes += [x.axes[0] for x in model.joints if x.type == "revolute"] + list(np.eye(3)) + list(R)
    inside = []
    for a in axes:
        a = np.asarray(a, dtype=float)
        if np.linalg.norm(R @ a) > 1 - 1e-9 and all(abs(abs(a @ b) - 1) > 1e-9 for b in inside):
            inside.append(a / np.linalg.norm(a))
    out = [("revolute", [a], f"a revolute joint about {_axis_text(a)}") for a in inside]
    if len(R) >= 2:
        a0 = inside[0]
        a1 = R[np.argmin(np.abs(R @ a0))] if len(R) else a0
        a1 = a1 - (a1 @ a0) * a0
        out.append(("universal", [a0, a1 / np.linalg.norm(a1)], "a universal joint"))
    if len(R) == 3:
        out.append(("spherical", np.eye(3), "a spherical joint"))
    return out


def _tightenings(model: ImportedModel, mech, mob: Mobility, j: ImportJoint):
    """Candidate (type, axes, words) that stop joint ``j`` turning in the uncontrolled motions."""
    names = mech.bodies
    ia, ib = (GROUND if b == model.ground else names.index(b) for b in (j.a, j.b))
    T = relative_twists(mech, mob.locked, ia, ib, j.at)
    if np.max(np.abs(T[:, :3]), initial=0.0) < _TOL:
        return []
    if j.type == "revolute":
        return [("fixed", np.zeros((0, 3)), "fixed")]
    if j.type == "spherical":
        spin = _span(T[:, :3])[0]
        return [("universal", list(perpendicular_basis(spin)),
                 f"a universal joint (its spin about {_axis_text(spin)} stopped)")]
    if j.type == "universal":
        return [("revolute", [j.axes[k]], f"a revolute joint about {_axis_text(j.axes[k])}") for k in (0, 1)]
    return []


def _describe(j: ImportJoint) -> str:
    return f"loop closure {j.origin.split(',')[0].removeprefix('loop closure ')}" if j.closure is not None \
        else f"joint {j.name} ({j.type})"


def _spun_down(model: ImportedModel, joints, j: ImportJoint, new: Mobility, words: str):
    """A weld relaxed to a spherical joint that lets its body spin (a rod between two ball joints):
    the universal joint perpendicular to the spin instead, if that stops it."""
    trial = replace(model, joints=joints)
    k = next(x for x in joints if x.name == j.name)
    for jtype, axes, more in _tightenings(trial, to_mechanism(trial), new, k):
        better = _with(trial, k, jtype, axes)
        got = _mob(model, better)
        if got.uncontrolled < new.uncontrolled:
            return better, got, more
    return joints, new, words


def _step(model: ImportedModel, mob: Mobility, n_motors: int) -> str | None:
    """One change (module docstring), applied to ``model``; its sentence, or None if none helps."""
    if mob.dof < n_motors:
        for j in [x for x in model.joints if x.closure is not None and x.type == "fixed"]:
            for jtype, axes, words in _relaxations(model, j):
                joints = _with(model, j, jtype, axes)
                new = _mob(model, joints)
                if mob.dof < new.dof and new.uncontrolled > mob.uncontrolled and jtype == "spherical":
                    joints, new, words = _spun_down(model, joints, j, new, words)
                if mob.dof < new.dof <= n_motors and new.uncontrolled <= mob.uncontrolled:
                    why = (f"{_describe(j)} is a weld that over-constrains its loop (DOF {mob.dof} for "
                           f"{n_motors} motors): made {words} (DOF {new.dof})")
                    model.joints = joints
                    next(x for x in joints if x.name == j.name).comment = why
                    return why
        if mob.uncontrolled == 0:
            return None
    mech = to_mechanism(model)
    rank = {"spherical": 0, "universal": 1, "revolute": 2}  # the least change first: a spin before a hinge
    for j in sorted([x for x in model.joints if not x.motor], key=lambda x: rank.get(x.type, 3)):
        for jtype, axes, words in _tightenings(model, mech, mob, j):
            joints = _with(model, j, jtype, axes)
            new = _mob(model, joints)
            removed = mob.uncontrolled - new.uncontrolled
            if removed > 0 and mob.dof - new.dof == removed:  # DOF < motors then: a weld is relaxed next
                why = (f"{_describe(j)} turned with no motor to control it ({mob.uncontrolled} such free "
                       f"motion{'s' if mob.uncontrolled > 1 else ''} at rest, DOF {mob.dof} for {n_motors} "
                       f"motors): made {words} (DOF {new.dof})")
                model.joints = joints
                next(x for x in joints if x.name == j.name).comment = why
                return why
    return None


def _mend(model: ImportedModel, n_motors: int) -> tuple[list[str], bool]:
    """The one-change-at-a-time repair (module docstring): (changes, DOF = motors reached)."""
    changes: list[str] = []
    for _ in range(2 * len(model.joints) + 2):
        try:
            mob = mobility(to_mechanism(model))
        except np.linalg.LinAlgError:
            return changes, False
        if mob.dof == n_motors and mob.uncontrolled == 0:
            return changes, True
        why = _step(model, mob, n_motors)
        if why is None:
            return changes, False
        changes.append(why)
    return changes, False


def repair_loops(model: ImportedModel) -> list[str]:
    """Mend ``model`` in place so that DOF = motors (module docstring); the changes, one line each.

    Welds over-constraining each other (two welded rods holding one foot) need two relaxations
    before DOF rises, which one change at a time cannot see: if the repair stops short, it starts
    again from every weld closure held as a point contact (a spherical joint, as the convention's
    ``3d``), then tightens; whichever reaches DOF = motors is kept (the first if both stop short,
    for the loader to name what is locked)."""
    n_motors = sum(1 for j in model.joints if j.motor)
    start = list(model.joints)
    changes, done = _mend(model, n_motors)
    welds = [j for j in start if j.closure is not None and j.type == "fixed"]
    if done or not welds:
        return changes
    first = list(model.joints)
    model.joints = [replace(j, type="spherical", axes=np.eye(3)) if j in welds else j for j in start]
    for j in model.joints:
        if j.closure is not None and any(j.name == w.name for w in welds):
            j.comment = "a weld of the description, held as a point contact (its welds lock each other)"
    again, done = _mend(model, n_motors)
    if done:
        return [f"the welds {', '.join(_describe(w) for w in welds)} lock each other (one at a time, no relaxation "
                "raises DOF): each held as a point contact (a spherical joint)"] + again
    model.joints = first
    return changes
