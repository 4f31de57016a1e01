r"""A URDF with loop closures as an `ImportedModel` (the standard library's XML: no new dependency).

Rest pose: the joint values that close the loops, found from every joint value 0 by
`linkopt.io.assembly` (0 itself where the loops close there; a note says what moved). A link's
world frame is its parent's composed with the joint's ``<origin xyz rpy>`` and the joint's motion,
R = Rz(yaw) Ry(pitch) Rx(roll) (URDF's fixed-axis convention; `linkopt.io.urdf_tree`), from the root
link (the one that is nobody's child), which is the ground. A joint sits at its child link's origin;
its world axis is R_child · axis (normalized; default x).

Joints (`linkopt.io.imported.JOINT_TYPES`): revolute and continuous → revolute, prismatic → prismatic,
fixed → the two links are one rigid body (named after the link nearer the root); floating and planar
are refused with their line. ``<limit lower upper>`` is a motor's range, or a passive joint's range
(made to hold the rest value 0, an angle within ±180°); a zero-length or missing limit is no limit,
as is a continuous joint's. A ``<mimic>`` joint is imported as a passive joint (linkopt has no
coupled joints; the loops decide its motion). Meshes, inertial, visual and collision blocks are not
read: linkopt models kinematics.

Loop closures (`linkopt.io.closures_yaml`): each pair of frames (a link's origin, or a joint's, which
is its child link's origin) becomes a joint between the two frames' bodies at frame A's origin: ``3d``
a spherical joint, ``6d`` a fixed one (its repair, when it over-constrains, is `loop_repair`'s). The
distance between the two origins at zero is measured; a 6d pair whose orientations the assembly
could not make equal is welded as its bodies are at rest, with a note. ``joint_name``/``joint_type``
change a URDF joint into a spherical joint (SPHERICAL), a universal joint about its frame's axis A
then B (UJOINT_AB, e.g. UJOINT_ZY; CARDAN is UJOINT_XY) or a fixed one (FIXED). ``name_mot`` are
the motors (an entry naming no joint: the movable joints whose name contains it); without a closure
file every movable joint is a motor (a serial robot).
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..errors import MechanismError
from ..model import axis_angle_matrix
from .assembly import assemble
from .closures_yaml import ClosureSpec, find_closures_file, read_closures
from .imported import JOINT_TYPES, Closure, Frame, ImportedModel, ImportJoint, clean, limit
from .urdf_parse import UrdfFile, did_you_mean, number_attribute, rpy_matrix, vector_attribute
from .urdf_tree import DIMS, Tree, TreeJoint
from .xml_source import read_xml

__all__ = ["read_urdf"]


def read_urdf(path: str | os.PathLike, closures: str | os.PathLike | None = None) -> ImportedModel:
    """Read a URDF and its closure file (module docstring; default: the one beside it, if any)."""
    tree = read_xml(path, "URDF")
    urdf = UrdfFile(tree)
    cfile = str(closures) if closures is not None else find_closures_file(path)
    spec = read_closures(cfile) if cfile is not None else None
    return _Builder(urdf, spec).model(str(path))


class _Builder:
    def __init__(self, urdf: UrdfFile, spec: ClosureSpec | None):
        self.urdf, self.spec, self.tree = urdf, spec, urdf.tree
        self.notes: list[str] = list(urdf.notes)
        self.relaxed: set[int] = set()  # the 6d closures whose orientations the assembly left unequal
        self.changed = {}  # joint name -> (type, SPHERICAL | CARDAN | UJOINT_AB | FIXED)
        for n, t in (spec.joint_types if spec else []):
            if n.name not in urdf.joints:
                self.notes.append(f"{spec.file}:{n.line}: joint_name {n.name!r} is not a joint of the URDF: ignored")
            else:
                self.changed[n.name] = (JOINT_TYPES["closure-yaml", t], t)
        self.root, self.order, lost = urdf.reach()
        if lost:
            self.notes.append(f"links not connected to the root link {self.root!r} by joints, left out: "
                              f"{', '.join(lost)}")
        self.tjoints = [self._tree_joint(urdf.parent_of[link]) for link in self.order[1:]]
        self.kin = Tree(self.root, self.tjoints)
        self.offset, self.frames = self.kin.offset, self.kin.frames
        self.group = {self.root: self.root}
        for t in self.tjoints:  # parents before children: links joined by fixed joints are one body
            self.group[t.child] = self.group[t.parent] if t.kind == "fixed" else t.child

    def _tree_joint(self, jname: str) -> TreeJoint:
        tree, el = self.tree, self.urdf.joints[jname]
        origin = el.find("origin")
        xyz = vector_attribute(tree, origin, "xyz", (0, 0, 0), f"joint {jname!r} origin")
        rpy = vector_attribute(tree, origin, "rpy", (0, 0, 0), f"joint {jname!r} origin")
        kind = self.changed[jname][0] if jname in self.changed else JOINT_TYPES["urdf", el.get("type")]
        axis = vector_attribute(tree, el.find("axis"), "xyz", (1, 0, 0), f"joint {jname!r} axis")
        if kind in ("revolute", "prismatic"):
            n = float(np.linalg.norm(axis))
            if n < 1e-12:
                raise tree.error(f"joint {jname!r}: its axis is zero; give a direction", el.find("axis"))
            axis = axis / n
        if kind == "universal":
            pair = "XY" if self.changed[jname][1] == "CARDAN" else self.changed[jname][1][-2:]
            axis = np.eye(3)[["XYZ".index(c) for c in pair]]
        if kind not in DIMS:  # a registered joint type the tree has no motion for
            raise tree.error(f"joint {jname!r}: linkopt's URDF tree has no motion for joint type {kind!r} "
                             f"(it models {', '.join(DIMS)})", el)
        return TreeJoint(jname, el.find("parent").get("link"), el.find("child").get("link"), rpy_matrix(rpy), xyz,
                         kind, axis, DIMS[kind], el)

    def _frame(self, n, links) -> Frame:
        """The frame named ``n`` (a link, or a joint: its child link) at the link frames ``links``."""
        urdf = self.urdf
        if n.name in urdf.links and n.name in links:
            R, p = links[n.name]
            return Frame(n.name, self.group[n.name], p, R, "link")
        if n.name in urdf.joints and urdf.joints[n.name].find("child").get("link") in links:
            child = urdf.joints[n.name].find("child").get("link")
            R, p = links[child]
            return Frame(n.name, self.group[child], p, R, "joint")
        names = list(urdf.links) + list(urdf.joints)
        raise self.spec.error(f"closed_loop: unknown frame {n.name!r}: not a link or joint of the URDF"
                              f"{did_you_mean(n.name, names)}", n.line)

    def _link(self, n, links) -> str:
        """The link whose origin is the frame named ``n`` (a link, or a joint: its child link)."""
        if n.name in self.urdf.links and n.name in links:
            return n.name
        self._frame(n, links)  # a joint's child link, or the error naming the frame
        return self.urdf.joints[n.name].find("child").get("link")

    def _residual(self, loops, L: float):
        """r(q, jac=False) of the loops (`linkopt.io.urdf_tree.Tree.residual`)."""
        links = self.frames(np.zeros(self.kin.n))
        return self.kin.residual([(self._link(na, links), self._link(nb, links), kind) for na, nb, kind in loops], L)

    def _assemble(self, motors: list[str]) -> np.ndarray:
        """Joint values at which the loops close (`linkopt.io.assembly`); notes what it moved."""
        loops = self.spec.loops if self.spec else []
        n = int(self.offset[-1])
        if not loops or n == 0:
            return np.zeros(n)
        L = max(1e-3, max(float(np.linalg.norm(p)) for _, p in self.frames(np.zeros(n)).values()))
        residual = self._residual(loops, L)
        mask = np.concatenate([np.full(t.dims, t.name in motors) for t in self.tjoints])
        spread = np.concatenate([np.full(t.dims, 0.25 * L if t.kind == "prismatic" else np.pi) for t in self.tjoints])
        groups, six, row = [], [], 0  # the rotation rows of each 6d pair, which the assembly may relax
        for i, (_, _, kind) in enumerate(loops):
            if kind == "6d":
                groups.append(np.arange(row + 3, row + 12))
                six.append(i)
            row += 12 if kind == "6d" else 3
        asm = assemble(residual, n, mask, tol=1e-12, spread=np.where(mask, 0.0, spread),
                       jacobian=lambda q: residual(q, True), orientation=groups)
        if not asm.success:
            gaps = ", ".join(f"{na.name}-{nb.name} {self._gap(na, nb)}" for na, nb, _ in loops)
            raise MechanismError(f"the loops do not close: at zero joint values their frames are apart ({gaps}), "
                                 "and no joint values close them all (left: "
                                 f"{asm.residual * L * 1e3:.3g} mm, or rad x size); check the closure frames and "
                                 "joint_type (a rod that needs ball joints: SPHERICAL)", file=self.spec.file)
        self.relaxed = {six[g] for g in asm.relaxed}
        if asm.how:
            moved = []
            for t, k in zip(self.tjoints, self.offset):
                v = float(np.linalg.norm(asm.q[k:k + t.dims])) if t.dims else 0.0
                if v > 1e-9:
                    moved.append((v if t.kind != "prismatic" else v / L, t.name,
                                  f"{v * 1e3:.4g} mm" if t.kind == "prismatic" else f"{math.degrees(v):.4g} deg"))
            moved.sort(reverse=True)
            who = ("the passive joints (the motors kept at zero)" if asm.how == "passive joints" else
                   "the joints, motors too (the passive joints alone could not)" if asm.how == "motors too" else
                   "the joints from a restart (none closed the loops from zero)")
            self.notes.append("the URDF's zero joint values do not close its loops (" + ", ".join(
                f"{na.name}-{nb.name} {self._gap(na, nb)}" for na, nb, _ in loops) + f"); assembled by moving {who}, "
                f"least motion first, in {asm.iterations} steps: " + ", ".join(f"{n} {w}" for _, n, w in moved[:6])
                + (f" and {len(moved) - 6} more" if len(moved) > 6 else ""))
        return asm.q

    def _gap(self, na, nb) -> str:
        links = self.frames(np.zeros(int(self.offset[-1])))
        fa, fb = self._frame(na, links), self._frame(nb, links)
        d = float(np.linalg.norm(fa.position - fb.position))
        return f"{d * 1e3:.4g} mm apart"

    def _joints(self, q: np.ndarray, links: dict) -> dict[str, ImportJoint]:
        """The movable tree joints at the assembled values ``q`` (rest), in world coordinates."""
        out = {}
        for t, k in zip(self.tjoints, self.offset):
            if t.kind == "fixed":
                continue
            R, p = links[t.parent]
            Ro = R @ t.R0
            at = links[t.child][1] if t.kind != "prismatic" else p + R @ t.p0
            if t.kind in ("revolute", "prismatic"):
                axes = (Ro @ t.axis)[None]
            elif t.kind == "universal":
                axes = np.array([Ro @ t.axis[0], Ro @ axis_angle_matrix(t.axis[0], float(q[k])) @ t.axis[1]])
            else:
                axes = np.eye(3)
            raw = t.el.get("type")
            made = f", made {self.changed[t.name][1]}" if t.name in self.changed else ""
            out[t.name] = ImportJoint(t.name, t.kind, self.group[t.parent], self.group[t.child], np.array(at), axes,
                                      origin=f"URDF joint {t.name} ({raw}{made}), line {self.tree.line(t.el)}")
            if t.el.find("mimic") is not None and not any(t.name in n and "mimics" in n for n in self.notes):
                self.notes.append(f"joint {t.name!r} mimics {t.el.find('mimic').get('joint')!r} in the URDF (line "
                                  f"{self.tree.line(t.el.find('mimic'))}): linkopt has no coupled joints, so it is "
                                  "passive")
        return out

    def _motors(self, joints: dict[str, ImportJoint]) -> list[str]:
        spec = self.spec
        if spec is None or spec.motors is None:
            names = [n for n, j in joints.items() if j.type in ("revolute", "prismatic")]
            self.notes.append("no name_mot in a closure file: every movable joint is a motor ("
                              f"{', '.join(names) or 'none'})")
            return names
        out = []
        for m in spec.motors:
            names = [m.name]
            if m.name not in self.urdf.joints:  # the convention's loader: the joints whose name contains it
                names = [n for n, j in joints.items() if m.name in n and j.type in ("revolute", "prismatic")]
                if not names:
                    raise spec.error(f"name_mot: {m.name!r} is not a joint of the URDF, nor part of a movable joint's "
                                     f"name{did_you_mean(m.name, self.urdf.joints)}", m.line)
                self.notes.append(f"{spec.file}:{m.line}: name_mot {m.name!r} names no joint: taken as the joints whose "
                                  f"name contains it, as the convention's loader does: {', '.join(names)}")
            for name in names:
                j = joints.get(name)
                if j is None or j.type not in ("revolute", "prismatic"):
                    kind = "fixed" if j is None else j.type
                    raise spec.error(f"name_mot: joint {name!r} is {kind}; a motor must be a revolute, continuous or "
                                     "prismatic joint", m.line)
                if name not in out:
                    out.append(name)
        return out

    def _limits(self, joints: dict[str, ImportJoint], motors: list[str], q: np.ndarray) -> None:
        """URDF limits, measured from the rest values ``q``, as motor ranges or passive joints' ranges."""
        for t, k in zip(self.tjoints, self.offset):
            j = joints.get(t.name)
            if j is None:
                continue
            j.motor = t.name in motors
            lim = t.el.find("limit")
            if lim is None or t.el.get("type") not in ("revolute", "prismatic") or j.type != t.el.get("type"):
                continue
            lo, hi = number_attribute(self.tree, lim, "lower"), number_attribute(self.tree, lim, "upper")
            if lo is None or hi is None or hi <= lo:
                continue  # missing or zero-length: no limit (what Onshape exports write)
            lo, hi = lo - float(q[k]), hi - float(q[k])
            if not lo < 0.0 < hi:  # a bound at (or past) rest would stop every path from rest
                self.notes.append(f"joint {t.name!r}: its URDF limits [{lo:.4g}, {hi:.4g}] (from rest) do not hold its "
                                  "rest value inside: left out")
                continue
            if j.motor:
                j.motor_range = (min(lo, 0.0), max(hi, 0.0))
            else:
                rng = limit(0, lo, hi, j.type == "prismatic")
                j.limits = (rng,) if rng is not None else ()

    def _closures(self, joints: dict[str, ImportJoint], links: dict, gaps: dict) -> list[Closure]:
        out = []
        for i, (na, nb, kind) in enumerate(self.spec.loops if self.spec else []):
            fa, fb = self._frame(na, links), self._frame(nb, links)
            if i in self.relaxed:
                angle = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(fa.rotation.T @ fb.rotation) - 1) / 2))))
                self.notes.append(f"loop closure {na.name}-{nb.name} (6d): no pose near zero closes every loop with "
                                  f"these frames' orientations equal too; the loops are closed at the frames' origins "
                                  f"and the weld holds the two bodies as they are there, {angle:.3g} deg from the "
                                  "orientations the frames give (the loop repair then relaxes it as any weld)")
            if fa.body == fb.body:
                self.notes.append(f"loop closure {na.name}-{nb.name} joins two frames of one rigid body "
                                  f"({fa.body}): nothing to close, left out")
                continue
            name = f"{na.name}_{nb.name}"
            while name in joints:
                name += "_loop"
            jtype = JOINT_TYPES["closure", kind]
            where = f"{self.spec.file}:{na.line}"
            joints[name] = ImportJoint(name, jtype, fa.body, fb.body, np.array(fa.position, dtype=float),
                                       np.eye(3) if jtype == "spherical" else np.zeros((0, 3)),
                                       origin=f"loop closure {na.name}-{nb.name} ({kind}), {where}", closure=len(out))
            out.append(Closure((na.name, nb.name), kind, gaps[na.name, nb.name], name, where))
        return out

    def model(self, source: str) -> ImportedModel:
        n = int(self.offset[-1])
        zero = self.frames(np.zeros(n))
        gaps = {(na.name, nb.name): float(np.linalg.norm(self._frame(na, zero).position -
                                                          self._frame(nb, zero).position))
                for na, nb, _ in (self.spec.loops if self.spec else [])}
        motors = self._motors(self._joints(np.zeros(n), zero))
        q = self._assemble(motors)
        links = self.frames(q)
        joints = self._joints(q, links)
        self._limits(joints, motors, q)
        frames = {name: Frame(name, self.group[name], p, R, "link") for name, (R, p) in links.items()}
        for t in self.tjoints:
            R, p = links[t.child]
            frames.setdefault(t.name, Frame(t.name, self.group[t.child], p, R, "joint"))
        model = ImportedModel(name=self.tree.root.get("name") or os.path.splitext(os.path.basename(source))[0],
                              source=source, ground=self.root, bodies=list(dict.fromkeys(self.group.values())),
                              joints=[], frames=frames, motor_order=motors, notes=self.notes, format="URDF")
        model.closures = self._closures(joints, links, gaps)
        model.joints = list(joints.values())
        if self.spec is not None and self.spec.ignored:
            self.notes.append(f"{self.spec.file}: keys not read: {', '.join(self.spec.ignored)}")
        if self.spec is not None and self.spec.defaulted:
            self.notes.append(f"{self.spec.file}: {self.spec.defaulted} loop(s) without a type taken as 6d")
        clean(model)
        return model

