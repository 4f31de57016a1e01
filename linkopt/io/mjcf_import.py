"""An MJCF model (MuJoCo) as an `ImportedModel`, read with MuJoCo's own parser.

MuJoCo (an optional extra, ``pip install "linkopt[mujoco]"``) parses and compiles the file
(`mujoco.MjSpec.from_file`, then ``compile``), so defaults, frames, orientations and includes mean
what they mean to MuJoCo. The rest pose is ``qpos0`` if every connect and weld holds there, else
the pose `linkopt.io.mjcf_assembly` assembles from it (the URDF reader's engine, with a note of the
joints it moved); the bodies' world poses there (``mj_kinematics``) give every joint's location
(``xanchor``) and axis (``xaxis``).

* Bodies: a body without joints is welded to its parent (MuJoCo's ``body_weldid``) and merged into
  it; the world body is the ground (named ``ground`` unless a body has that name).
* Joints (`linkopt.io.imported.JOINT_TYPES`): hinge → revolute, slide → prismatic, ball →
  spherical, free refused with its line. A body with a slide and a hinge on one axis is a
  cylindrical joint, with two perpendicular hinges (or a hinge on a body of its own whose only child
  turns on a perpendicular hinge through the same point, as `linkopt export` writes it) a universal
  joint, with three orthonormal hinges through one point a spherical joint; ``NAME_0``, ``NAME_1``
  become ``NAME``.
* Loop closures: active ``connect`` equalities → spherical joints at the anchor (two between the same
  bodies: a revolute joint on the line through them; three or more: fixed), ``weld`` → fixed, or,
  when one side is a childless body ``NAME_closure`` carrying joints (``linkopt export``'s closure
  bodies), those joints between its parent and the other side. The distance between a connect's two anchors at
  ``qpos0`` is kept with the closure (`Closure.gap`). Other equalities (joint, tendon) are left out,
  with a note.
* Motors: actuators on a joint, in their order, named as the joint; range: a ``position``
  actuator's ``ctrlrange`` / gear, else the joint's ``range``, from the rest pose. Passive joints' ranges
  are joint limits (a ball joint's range is left out: linkopt's cone is the tilt of an axis).
* Frames for ``--ee``: sites and bodies.
"""

from __future__ import annotations

import os

import numpy as np

from ..errors import MechanismError
from .imported import JOINT_TYPES, Closure, Frame, ImportedModel, ImportJoint, clean, limit
from .mjcf_assembly import assembled_qpos
from .xml_source import read_xml

__all__ = ["read_mjcf", "MUJOCO_MISSING"]

MUJOCO_MISSING = 'reading MJCF needs MuJoCo, an optional extra: pip install "linkopt[mujoco]"'
_MJ_KIND = {0: "free", 1: "ball", 2: "slide", 3: "hinge"}


def _compiled(path: str):
    try:
        import mujoco
    except ImportError:
        raise MechanismError(MUJOCO_MISSING, file=path) from None
    try:
        m = mujoco.MjSpec.from_file(path).compile()
    except Exception as e:  # MuJoCo's parser: one line with its own location
        text = " ".join(str(e).split())
        raise MechanismError(f"MuJoCo cannot read it: {text[:300]}", file=path) from None
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    return mujoco, m, d


def _lines(path: str) -> dict:
    """(tag, name) -> line in the top file, for messages."""
    try:
        tree = read_xml(path, "MJCF model")
    except MechanismError:
        return {}
    return {(el.tag, el.get("name")): tree.line(el) for el in tree.root.iter() if el.get("name")}


class _Reader:
    def __init__(self, path: str):
        self.path = path
        self.mj, self.m, self.d = _compiled(path)
        self.lines = _lines(path)
        self.notes: list[str] = []
        self.gap0 = {e: self.gap(e) for e in range(self.m.neq)}  # connects' anchor distances at qpos0
        self.qrest, note = assembled_qpos(self.mj, self.m, path, self.lines)
        if note is not None:
            self.notes.append(note)
            self.d.qpos[:] = self.qrest
            self.mj.mj_kinematics(self.m, self.d)
        m = self.m
        names = [m.body(i).name or f"body{i}" for i in range(m.nbody)]
        self.ground = "ground" if "ground" not in names[1:] else "world"
        names[0] = self.ground
        self.body_name = names
        self.group = [int(m.body_weldid[i]) for i in range(m.nbody)]  # body -> the body it is welded to
        self.joints: list[ImportJoint] = []
        self.absorbed: dict[int, int] = {}  # a universal's cross body -> its child

    def where(self, tag: str, name: str) -> str:
        line = self.lines.get((tag, name))
        return f"{os.path.basename(self.path)}:{line}" if line else os.path.basename(self.path)

    def gname(self, b: int) -> str:
        b = self.group[b]
        return self.body_name[self.absorbed.get(b, b)]

    def parent(self, b: int) -> int:
        return self.group[int(self.m.body_parentid[b])]

    def _hinges(self, b: int) -> list[int]:
        m = self.m
        return list(range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b]))

    def _name(self, ids: list[int]) -> str:
        names = [self.m.joint(j).name or f"joint{j}" for j in ids]
        if len(names) > 1 and all(n[:-2] == names[0][:-2] and n[-2] == "_" for n in names):
            return names[0][:-2]
        return names[0] if len(names) == 1 else "_".join(names)

    def body_joints(self, b: int) -> None:
        """The joint(s) moving body ``b`` relative to its parent (module docstring)."""
        m, d = self.m, self.d
        ids = self._hinges(b)
        for j in ids:
            if m.jnt_type[j] == 0:
                name = m.joint(j).name
                raise MechanismError(f"joint {name or j!r} is a free joint: linkopt imports linkages fixed to their "
                                     "ground; remove the free joint (or weld the base to the world)",
                                     file=self.path, line=self.lines.get(("joint", name)) or
                                     self.lines.get(("freejoint", name)))
        kinds = [_MJ_KIND[int(m.jnt_type[j])] for j in ids]
        at, axes = d.xanchor[ids[0]].copy(), np.array([d.xaxis[j] for j in ids])
        same = all(np.linalg.norm(d.xanchor[j] - at) < 1e-9 for j in ids)
        a, bname = self.parent(b), self.gname(b)
        if len(ids) == 1 and kinds[0] == "hinge" and self._cross(b, ids[0]):
            return
        if len(ids) == 1:
            jtype = JOINT_TYPES["mjcf", kinds[0]]
        elif kinds == ["slide", "hinge"] and abs(abs(axes[0] @ axes[1]) - 1) < 1e-9:
            jtype, axes = "cylindrical", axes[:1]
        elif kinds == ["hinge", "hinge"] and same and abs(axes[0] @ axes[1]) < 1e-6:
            jtype = "universal"
        elif kinds == ["hinge"] * 3 and same and np.allclose(axes @ axes.T, np.eye(3), atol=1e-6):
            jtype = "spherical"
        else:
            name = self._name(ids)
            raise MechanismError(f"body {self.body_name[b]!r} has joints {', '.join(kinds)} ({name}): linkopt reads "
                                 "one joint per body, a slide and a hinge on one axis (cylindrical), two "
                                 "perpendicular hinges (universal) or three orthonormal hinges (spherical) through "
                                 "one point; put the others on bodies of their own", file=self.path,
                                 line=self.lines.get(("body", self.body_name[b])))
        if jtype == "spherical" and kinds == ["ball"]:
            axes = np.eye(3)
        self._add(ids, jtype, self.body_name[a] if a else self.ground, bname, at, axes)

    def _cross(self, b: int, j0: int) -> bool:
        """A universal joint as `linkopt export` writes it: body ``b`` turns on hinge ``j0`` and its only
        child turns on a perpendicular hinge through the same point (neither motor-driven)."""
        m, d = self.m, self.d
        kids = [c for c in range(m.nbody) if m.body_parentid[c] == b and c != b]
        if len(kids) != 1 or m.body_jntnum[kids[0]] != 1 or m.nsite and np.any(m.site_bodyid == b):
            return False
        j1 = int(m.body_jntadr[kids[0]])
        driven = {int(m.actuator_trnid[k, 0]) for k in range(m.nu)}
        if (m.jnt_type[j1] != 3 or np.linalg.norm(d.xanchor[j1] - d.xanchor[j0]) > 1e-9
                or abs(d.xaxis[j0] @ d.xaxis[j1]) > 1e-6 or {j0, j1} & driven):
            return False
        self.absorbed[b] = kids[0]
        a = self.parent(b)
        self._add([j0, j1], "universal", self.body_name[a] if a else self.ground, self.body_name[kids[0]],
                  d.xanchor[j0].copy(), np.array([d.xaxis[j0], d.xaxis[j1]]))
        return True

    def _add(self, ids, jtype, a, b, at, axes) -> None:
        m = self.m
        name = self._name(ids)
        j = ImportJoint(name, jtype, a, b, np.array(at), np.array(axes).reshape(-1, 3),
                        origin=f"MJCF joint{'s' if len(ids) > 1 else ''} {', '.join(m.joint(k).name for k in ids)} "
                               f"({', '.join(_MJ_KIND[int(m.jnt_type[k])] for k in ids)}), "
                               f"{self.where('joint', m.joint(ids[0]).name)}")
        j.ids = ids
        lims = []
        for angle, k in enumerate(ids):
            if m.jnt_limited[k] and m.jnt_type[k] in (2, 3):
                q0 = float(self.qrest[m.jnt_qposadr[k]])
                lim = limit(0 if jtype in ("revolute", "prismatic") else angle, m.jnt_range[k][0] - q0,
                            m.jnt_range[k][1] - q0, m.jnt_type[k] == 2)
                if lim is not None and jtype in ("revolute", "prismatic", "universal"):
                    lims.append(lim)
            elif m.jnt_limited[k] and m.jnt_type[k] == 1:
                self.notes.append(f"ball joint {name!r}: its range (a rotation angle) is left out; linkopt's cone "
                                  "limit is the tilt of an axis (add cone: to the file)")
        j.limits = tuple(lims)
        self.joints.append(j)

    # -- loop closures -----------------------------------------------------------------------------
    def _anchor(self, e: int, side: int) -> tuple[int, np.ndarray]:
        """(body, world point) of side 0 or 1 of equality ``e``."""
        m, d = self.m, self.d
        obj = int(m.eq_obj1id[e] if side == 0 else m.eq_obj2id[e])
        if int(m.eq_objtype[e]) == int(self.mj.mjtObj.mjOBJ_SITE):
            return int(m.site_bodyid[obj]), d.site_xpos[obj].copy()
        local = m.eq_data[e][0:3] if side == 0 else m.eq_data[e][3:6]
        return obj, d.xpos[obj] + d.xmat[obj].reshape(3, 3) @ local

    def gap(self, e: int) -> float:
        """The distance between a connect's anchors in the current pose (0 for another equality)."""
        if int(self.m.eq_type[e]) != int(self.mj.mjtEq.mjEQ_CONNECT):
            return 0.0
        return float(np.linalg.norm(self._anchor(e, 0)[1] - self._anchor(e, 1)[1]))

    def closures(self) -> list[Closure]:
        m, mj = self.m, self.mj
        connects: dict[tuple, list] = {}
        out = []
        for e in range(m.neq):
            name = m.equality(e).name or f"equality{e}"
            if not m.eq_active0[e]:
                self.notes.append(f"equality {name!r} is inactive at the start: left out")
                continue
            kind = int(m.eq_type[e])
            if kind == int(mj.mjtEq.mjEQ_CONNECT):
                (b1, p1), (b2, p2) = self._anchor(e, 0), self._anchor(e, 1)
                gap = self.gap0[e]
                key = (self.group[b1], self.group[b2])
                connects.setdefault(key, []).append((name, p1, gap))
            elif kind == int(mj.mjtEq.mjEQ_WELD):
                b1, b2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
                if int(m.eq_objtype[e]) == int(mj.mjtObj.mjOBJ_SITE):
                    at = self.d.site_xpos[b1].copy()
                    b1, b2 = int(m.site_bodyid[b1]), int(m.site_bodyid[b2])
                else:  # the anchor is given in body2's frame
                    at = self.d.xpos[b2] + self.d.xmat[b2].reshape(3, 3) @ m.eq_data[e][0:3]
                if not self._closure_body(b1, b2) and not self._closure_body(b2, b1):
                    self._joint_closure([name], "fixed", b1, b2, at, 0.0, out, "weld")
            else:
                self.notes.append(f"equality {name!r} (a joint or tendon coupling) is left out: linkopt has no "
                                  "coupled joints")
        for (b1, b2), items in connects.items():
            names = [n for n, _, _ in items]
            gap = max(g for _, _, g in items)
            if len(items) == 1:
                self._joint_closure(names, "spherical", b1, b2, items[0][1], gap, out, "connect")
            elif len(items) == 2:
                axis = items[1][1] - items[0][1]
                self._joint_closure(names, "revolute", b1, b2, items[0][1], gap, out, "2 connect",
                                    axis / np.linalg.norm(axis))
            else:
                self._joint_closure(names, "fixed", b1, b2, items[0][1], gap, out, f"{len(items)} connect")
        return out

    def _joint_closure(self, names, jtype, b1, b2, at, gap, out, kind, axis=None) -> None:
        prefix = names[0][:-2] if len(names) > 1 and all(n[:-2] == names[0][:-2] for n in names) else "_".join(names)
        axes = np.eye(3) if jtype == "spherical" else (axis[None] if axis is not None else np.zeros((0, 3)))
        j = ImportJoint(prefix, jtype, self.gname(b1), self.gname(b2), np.array(at), axes,
                        origin=f"MJCF {kind} {', '.join(names)}, {self.where('connect' if 'connect' in kind else 'weld', names[0])}",
                        closure=len(out))
        self.joints.append(j)
        out.append(Closure((self.gname(b1), self.gname(b2)), kind, gap, prefix, j.origin))

    def _closure_body(self, c: int, other: int) -> bool:
        """A weld of a childless body ``c`` named ``*_closure`` that carries joints (`linkopt export`'s closure
        bodies): its joints then join its parent and ``other`` (any other weld is a fixed joint, which
        `loop_repair` may relax)."""
        m = self.m
        if not self.body_name[c].endswith("_closure") or m.body_jntnum[c] == 0 or any(m.body_parentid[k] == c for k in range(1, m.nbody) if k != c):
            return False
        j = next((x for x in self.joints if getattr(x, "ids", None) and m.jnt_bodyid[x.ids[-1]] == c), None)
        if j is None:
            return False
        j.b, j.closure = self.gname(other), -1
        j.origin += f", welded to {self.gname(other)}"
        self.body_name[c] = self.gname(other)  # c is other: frames on it follow
        return True

    # -- motors, frames ----------------------------------------------------------------------------
    def motors(self) -> list[str]:
        m = self.m
        by_id = {k: j for j in self.joints for k in getattr(j, "ids", [])}
        order = []
        for k in range(m.nu):
            if int(m.actuator_trntype[k]) not in (0, 1):
                self.notes.append(f"actuator {m.actuator(k).name!r} does not drive a joint: left out")
                continue
            jid = int(m.actuator_trnid[k, 0])
            j = by_id.get(jid)
            if j is None or j.type not in ("revolute", "prismatic") or j.motor:
                self.notes.append(f"actuator {m.actuator(k).name!r} drives joint {m.joint(jid).name!r}, which "
                                  "linkopt cannot drive (only hinges and slides of their own): left out")
                continue
            q0 = float(self.qrest[m.jnt_qposadr[jid]])
            position = int(m.actuator_biastype[k]) == 1 and m.actuator_biasprm[k][1] != 0
            rng = None
            if position and m.actuator_ctrllimited[k]:
                g = float(m.actuator_gear[k][0]) or 1.0
                lo, hi = sorted(np.asarray(m.actuator_ctrlrange[k]) / g)
                rng = (lo - q0, hi - q0)
            elif m.jnt_limited[jid]:
                rng = (m.jnt_range[jid][0] - q0, m.jnt_range[jid][1] - q0)
            j.motor, j.limits = True, ()
            if rng is not None and rng[1] > rng[0]:
                j.motor_range = (float(min(rng[0], 0.0)), float(max(rng[1], 0.0)))
            order.append(j.name)
        return order

    def frames(self) -> dict[str, Frame]:
        m, d = self.m, self.d
        out = {}
        for i in range(m.nbody):
            if m.body(i).name:
                out[m.body(i).name] = Frame(m.body(i).name, self.gname(i), d.xpos[i].copy(),
                                            d.xmat[i].reshape(3, 3).copy(), "body")
        for s in range(m.nsite):
            if m.site(s).name:
                b = int(m.site_bodyid[s])
                out[m.site(s).name] = Frame(m.site(s).name, self.gname(b), d.site_xpos[s].copy(),
                                            d.site_xmat[s].reshape(3, 3).copy(), "site")
        return out


def read_mjcf(path: str | os.PathLike) -> ImportedModel:
    """Read an MJCF model (module docstring)."""
    r = _Reader(str(path))
    m = r.m
    for b in range(1, m.nbody):
        if m.body_jntnum[b] and b not in r.absorbed and not any(j == b for j in r.absorbed.values()):
            r.body_joints(b)
    closures = r.closures()
    motors = r.motors()
    bodies = [r.ground] + list(dict.fromkeys(r.gname(b) for b in range(1, m.nbody) if r.group[b] != 0))
    bodies = [b for b in bodies if b == r.ground or any(b in (j.a, j.b) for j in r.joints)]
    for j in r.joints:
        if j.closure == -1:
            j.closure = None
    model = ImportedModel(name=m.names[:m.names.index(b"\0")].decode() or os.path.basename(str(path)),
                          source=str(path), ground=r.ground, bodies=bodies, joints=r.joints, frames=r.frames(),
                          motor_order=motors, closures=closures, notes=r.notes, format="MJCF")
    clean(model)
    return model
