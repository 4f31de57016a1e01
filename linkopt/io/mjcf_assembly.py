r"""An MJCF model's rest pose: ``qpos0`` if its loops close there, else assembled.

MuJoCo states each active ``connect`` and ``weld`` as equality constraint rows whose violation at a
configuration is ``efc_pos`` (`mujoco.mj_fwdPosition`, contacts and limits off): a connect's three
rows are the offset of its anchors (m), a weld's six the offset and the orientation error. A model
built with ``body1``/``body2`` connects holds them at ``qpos0`` by construction; one closed by
``site1``/``site2`` pairs, or by a weld with its own ``relpose``, need not. Then the rest pose is
found by the one engine the URDF reader uses (`linkopt.io.assembly.assemble`) on

    r(v) = efc_pos(qpos0 ⊕ v) of those rows, offsets / L,     v (nv,) (`mujoco.mj_integratePos`),

L the largest distance of a joint anchor from the world origin at qpos0; the actuated joints'
degrees of freedom are the motors (kept at ``qpos0`` if the passive joints close the loops); a
weld's orientation rows may be relaxed as a URDF 6d pair's (the weld then holds its bodies as they
are at rest, which the importer's fixed joint does anyway).
"""

from __future__ import annotations

import copy
import math

import numpy as np

from ..errors import MechanismError
from .assembly import assemble

__all__ = ["assembled_qpos"]

_TOL = 1e-12
_CLOSED = 1e-9  # as `linkopt.io.assembly`: a residual of rounding


def _rows(mj, m, d, eqs: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """(rows, scale-is-length) of the equality constraints ``eqs`` in ``d``'s constraint list."""
    eq_rows = np.flatnonzero(d.efc_type[: d.nefc] == int(mj.mjtConstraint.mjCNSTR_EQUALITY))
    keep = [k for k in eq_rows if int(d.efc_id[k]) in eqs]
    first = {}
    length = []
    for k in keep:
        e = int(d.efc_id[k])
        first.setdefault(e, k)
        length.append(k - first[e] < 3)  # a weld's rows 4-6 are its orientation error
    return np.array(keep, dtype=int), np.array(length, dtype=bool)


def assembled_qpos(mj, m, path: str, lines: dict) -> tuple[np.ndarray, str | None]:
    """The rest qpos of model ``m`` and a note on what was moved (None if qpos0 is assembled)."""
    eqs = [e for e in range(m.neq) if m.eq_active0[e]
           and int(m.eq_type[e]) in (int(mj.mjtEq.mjEQ_CONNECT), int(mj.mjtEq.mjEQ_WELD))]
    if not eqs or m.nv == 0 or np.any(m.jnt_type == int(mj.mjtJoint.mjJNT_FREE)):
        return m.qpos0.copy(), None
    mc = copy.deepcopy(m)
    mc.opt.disableflags |= int(mj.mjtDisableBit.mjDSBL_CONTACT) | int(mj.mjtDisableBit.mjDSBL_LIMIT)
    d = mj.MjData(mc)
    mj.mj_kinematics(mc, d)
    L = max([1e-3] + [float(np.linalg.norm(d.xanchor[j])) for j in range(m.njnt)])

    def violations(qpos):
        d.qpos[:] = qpos
        mj.mj_fwdPosition(mc, d)
        rows, is_length = _rows(mj, mc, d, eqs)
        return d.efc_pos[rows] * np.where(is_length, 1.0 / L, 1.0), rows

    r0, rows0 = violations(m.qpos0)
    if r0.size == 0 or float(np.max(np.abs(r0))) <= _CLOSED:  # within rounding: qpos0 is assembled
        return m.qpos0.copy(), None
    offsets: dict[int, list] = {}
    for k, v, is_len in zip(rows0, r0, _rows(mj, mc, d, eqs)[1]):
        offsets.setdefault(int(d.efc_id[k]), [[], []])[0 if is_len else 1].append(float(v) * (L if is_len else 1.0))
    gaps = {e: (float(np.linalg.norm(p)), float(np.linalg.norm(a))) for e, (p, a) in offsets.items()}

    def qpos_of(v):
        q = m.qpos0.copy()
        mj.mj_integratePos(m, q, v, 1.0)
        return q

    motors = np.zeros(m.nv, dtype=bool)
    for k in range(m.nu):
        if int(m.actuator_trntype[k]) in (0, 1):  # a joint (or its transmission)
            j = int(m.actuator_trnid[k, 0])
            motors[m.jnt_dofadr[j]] = True
    spread = np.array([0.25 * L if m.jnt_type[m.dof_jntid[i]] == int(mj.mjtJoint.mjJNT_SLIDE) else math.pi
                       for i in range(m.nv)])
    ids, is_len = np.array([int(d.efc_id[k]) for k in rows0]), _rows(mj, mc, d, eqs)[1]
    welds = [e for e in gaps if _kind(mj, m, e) == "weld"]
    groups = [np.flatnonzero((ids == e) & ~is_len) for e in welds]  # a weld's orientation rows: relaxable
    asm = assemble(lambda v: violations(qpos_of(v))[0], m.nv, motors, tol=_TOL, spread=np.where(motors, 0.0, spread),
                   orientation=groups)
    where = ", ".join(f"{_kind(mj, m, e)} {m.equality(e).name or e!r} {p * 1e3:.4g} mm"
                      + (f" and {a:.3g} (orientation error)" if a > _TOL else "") for e, (p, a) in gaps.items())
    if not asm.success:
        e0 = next(iter(gaps))
        raise MechanismError(f"the loops do not close: at qpos0 the equalities are apart ({where}), and no joint "
                             f"values close them all (left: {asm.residual:.3g} of the size); check the anchors and "
                             "sites", file=path, line=lines.get((_kind(mj, m, e0), m.equality(e0).name)))
    qpos = qpos_of(asm.q)
    moved = sorted(((abs(float(asm.q[i])), m.joint(int(m.dof_jntid[i])).name or f"joint{int(m.dof_jntid[i])}", i)
                    for i in range(m.nv) if abs(asm.q[i]) > 1e-9), reverse=True)
    words = [f"{name} {v * 1e3:.4g} mm" if m.jnt_type[m.dof_jntid[i]] == int(mj.mjtJoint.mjJNT_SLIDE)
             else f"{name} {math.degrees(v):.4g} deg" for v, name, i in moved[:6]]
    who = ("the passive joints (the motors kept at qpos0)" if asm.how == "passive joints" else
           "the joints, motors too (the passive joints alone could not)" if asm.how == "motors too" else
           "the joints from a restart (none closed the loops from qpos0)")
    note = (f"the model's qpos0 does not close its loops ({where} apart); assembled by "
            f"moving {who}, least motion first, in {asm.iterations} steps: {', '.join(words)}"
            + (f" and {len(moved) - 6} more" if len(moved) > 6 else ""))
    if asm.relaxed:
        note += ("; the welds " + ", ".join(repr(m.equality(welds[g]).name) for g in asm.relaxed) + " could not hold "
                 "their orientations too: welded as their bodies are at the anchors (the loop repair relaxes a weld)")
    return qpos, note


def _kind(mj, m, e: int) -> str:
    return "connect" if int(m.eq_type[e]) == int(mj.mjtEq.mjEQ_CONNECT) else "weld"
