"""A mechanism's kinematic tree as URDF: URDF cannot close loops, so the cut joints are listed, not written.

The tree is `linkopt.model.spanning_tree`'s (the same joints are cut as in the MJCF export).
Links are named as the bodies, the ground being the root; each link's frame sits at its tree
joint's location with the world's orientation (lengths in metres, angles in radians, the file's
rest pose at zero joint values). Joints, as each type's `JointSpec.urdf` says: revolute → ``revolute``
(with the motor's range as its limits) or ``continuous``; prismatic → ``prismatic`` (limits: the
motor's range, else ±10 L); cylindrical → prismatic + continuous, universal → two continuous,
spherical → three continuous about x, y, z (URDF has no ball joint), through intermediate links
``JOINT_link0``, ``JOINT_link1``; fixed → ``fixed``. The values of a joint are the file's angles (axes negated where the tree runs
from B to A), except a spherical joint's three angles. The cut joints (one per loop) are listed in
an XML comment: a simulator must add them as loop constraints.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from ..model import GROUND, Mechanism, joint_vector, spanning_tree
from .exporters import ExportFormat, register_export_format

__all__ = ["urdf_document"]


def _v(x) -> str:
    return " ".join(f"{float(c):.12g}" for c in np.asarray(x, dtype=float).ravel())


def _dofs(mech: Mechanism, edge) -> list[tuple[str, np.ndarray]]:
    """The URDF joints of a tree joint (`JointSpec.urdf`): (type, axis) in order from parent to child; the
    joint's own axes negated where the tree runs from B to A (and, about different axes, their order
    reversed), world axes kept."""
    j = mech.joints[edge.joint]
    s = 1.0 if edge.forward else -1.0
    axes = {sim.axis for sim in j.spec.urdf}
    turns = not edge.forward and len(axes) > 1 and not axes & set(_WORLD)  # B to A: the last axis comes first
    sims = tuple(reversed(j.spec.urdf)) if turns else j.spec.urdf
    out = []
    for sim in sims:
        if sim.axis is None:
            out.append((sim.kind, np.zeros(3)))
        else:
            out.append((sim.kind, (1.0 if sim.axis in _WORLD else s) * joint_vector(j, sim.axis)))
    return out


_WORLD = ("x", "y", "z")


class _Urdf:
    def __init__(self, mech: Mechanism):
        self.mech = mech
        self.L = mech.reference_length
        self.r = 0.02 * self.L
        self.edges, self.cuts = spanning_tree(mech)
        self.frame = {GROUND: np.zeros(3)}
        for e in self.edges:
            self.frame[e.child] = np.asarray(mech.joints[e.joint].at, dtype=float)

    def _link(self, root: ET.Element, name: str, origin, points=()) -> None:
        link = ET.SubElement(root, "link", name=name)
        inertial = ET.SubElement(link, "inertial")
        mass = 1000.0 * np.pi * self.r ** 2 * self.L
        ET.SubElement(inertial, "mass", value=f"{mass:.6g}")
        i = mass * self.L ** 2 / 12
        ET.SubElement(inertial, "inertia", ixx=f"{i:.6g}", iyy=f"{i:.6g}", izz=f"{i:.6g}", ixy="0", ixz="0", iyz="0")
        pts = [np.asarray(p, dtype=float) - origin for p in points]
        for p, q in zip(pts[:1] * len(pts), pts[1:]):
            d = q - p
            n = np.linalg.norm(d)
            if n <= 1e-9 * self.L:
                continue
            visual = ET.SubElement(link, "visual")
            rpy = [0.0, np.arctan2(np.hypot(d[0], d[1]), d[2]), np.arctan2(d[1], d[0])]
            ET.SubElement(visual, "origin", xyz=_v((p + q) / 2), rpy=_v(rpy))
            ET.SubElement(ET.SubElement(visual, "geometry"), "cylinder", radius=f"{self.r:.6g}", length=f"{n:.6g}")

    def _points(self, b: int) -> list:
        pts = [j.at for j in self.mech.joints if b in (j.body_a, j.body_b)]
        pts += [v.at if v.at is not None else self.mech.joints[v.joint].at
                for v in self.mech.end_effector if v.kind == "point" and v.body == b]
        return pts

    def _joint(self, root, name, kind, parent, child, xyz, axis, motor) -> None:
        el = ET.SubElement(root, "joint", name=name, type=kind)
        ET.SubElement(el, "parent", link=parent)
        ET.SubElement(el, "child", link=child)
        ET.SubElement(el, "origin", xyz=_v(xyz), rpy="0 0 0")
        if kind == "fixed":
            return
        ET.SubElement(el, "axis", xyz=_v(axis))
        if kind in ("revolute", "prismatic"):
            lo, hi = motor.range if motor is not None and motor.range is not None else (-10 * self.L, 10 * self.L)
            ET.SubElement(el, "limit", lower=f"{lo:.12g}", upper=f"{hi:.12g}", effort="1000", velocity="100")

    def _edge(self, root: ET.Element, e) -> None:
        mech, j = self.mech, self.mech.joints[e.joint]
        motor = next((m for m in mech.motors if m.joint == e.joint), None)
        dofs = _dofs(mech, e)
        if j.spec.urdf_free and (motor is None or motor.range is None):
            dofs = [(j.spec.urdf_free, dofs[0][1])] + dofs[1:]
        parent, xyz = mech.body_name(e.parent), self.frame[e.child] - self.frame[e.parent]
        for k, (kind, axis) in enumerate(dofs):
            last = k == len(dofs) - 1
            child = mech.body_name(e.child) if last else f"{j.name}_link{k}"
            if not last:
                self._link(root, child, self.frame[e.child])
            name = j.name if len(dofs) == 1 else f"{j.name}_{k}"
            self._joint(root, name, kind, parent, child, xyz, axis, motor if k == 0 else None)
            parent, xyz = child, np.zeros(3)

    def document(self) -> tuple[ET.Element, list[str]]:
        mech = self.mech
        root = ET.Element("robot", name=mech.name)
        cuts = cut_text(mech, self.cuts)
        text = [f" {mech.name}: exported by linkopt from {mech.source} (metres, radians; zero joint values = "
                "the rest pose). URDF cannot close loops; joints left out of this tree (add them as loop "
                "closures in your simulator, world coordinates at rest):"]
        text += [f"   {line}" for line in cuts] or ["   none (the mechanism is a tree)"]
        root.append(ET.Comment("\n".join(text) + " "))
        for b in [GROUND, *range(mech.n_bodies)]:
            self._link(root, mech.body_name(b), self.frame.get(b, np.zeros(3)), self._points(b))
        for e in self.edges:
            self._edge(root, e)
        return root, cuts


def cut_text(mech: Mechanism, cuts: list[int]) -> list[str]:
    """One line per cut joint: its type, bodies, location and axes (m, world coordinates at rest)."""
    lines = []
    for i in cuts:
        j = mech.joints[i]
        axes = f", axes [{'; '.join(_v(a) for a in j.axes)}]" if j.spec.axes_required else ""
        lines.append(f"{j.name} ({j.type}) between {mech.body_name(j.body_a)} and {mech.body_name(j.body_b)} "
                     f"at [{_v(j.at)}] m{axes}")
    return lines


def urdf_document(mech: Mechanism) -> tuple[str, list[str]]:
    """The URDF text of ``mech``'s kinematic tree (module docstring) and the joints it leaves out, one line each."""
    root, cuts = _Urdf(mech).document()
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n", cuts


register_export_format(ExportFormat("urdf", (".urdf", ".xml"), "URDF, tree only",
                                    "joints left out of the URDF (add these loop closures)", urdf_document))
