"""A mechanism as an MJCF model (MuJoCo): a kinematic tree, loop closures as equalities, position motors.

Conventions (MuJoCo's units: metres, radians). Every body frame sits at the world origin with the
identity rotation at ``qpos = 0``, as in linkopt's rest pose, so MuJoCo's ``xpos``/``xquat`` of a
body are linkopt's state of it, joint positions are the file's ``at`` and ``qpos = 0`` is the
assembled rest pose.

The tree (`linkopt.model.spanning_tree`): a spanning tree of the joint graph grown from the ground, taking
motors first, then fixed, prismatic, cylindrical and universal joints, then revolute, and
spherical joints last, so that the joints left out (the *cuts*, one per loop) are spherical
where possible. A tree joint becomes MuJoCo joints whose ``qpos`` equals the file's angles
(axes negated when the tree runs from B to A): revolute → hinge, prismatic → slide,
cylindrical → slide + hinge (``NAME_0``, ``NAME_1``), universal → two hinges through a small
intermediate body (``NAME_0``, ``NAME_1``), spherical → ball, fixed → none (the body nests
rigidly). A cut closes its loop exactly:

* spherical → one ``connect`` between sites at its centre on both bodies;
* revolute → two ``connect`` on its axis (at ``at`` and ``at + ℓ·axis``);
* fixed → ``weld`` of the two bodies;
* prismatic, cylindrical, universal (and a cut motor) → its MuJoCo joints on a small body
  ``NAME_closure`` hanging from body A, ``weld`` ed to body B.

Geometry: a body with solid parts in the file (``geometry:``) gets exactly those capsules as geoms,
``BODY_part_K`` (K in the order of `Mechanism.capsule_set`: its capsules of ``radius`` first, then
its explicit ones; ``fromto`` the rest end points, ``size`` the radius, a zero-length one a sphere),
so that MuJoCo's distances between them (``mj_geomDistance``) are linkopt's clearances, and the
``clearance.ignore`` pairs are excluded from contacts. Other bodies: capsules between their joint
points (and end-effector points); a body with one point
(a spherical wrist's links) gets a sphere a tenth of L out along one of its joints' axes, so that
its mass is not where every body turns about (MuJoCo would see no inertia behind the loops'
connects, regularize them by 1e-15 and diverge). Sites ``ee_NAMES`` at the end-effector points (an angle variable: at its joint on
body B; its value is the ``qpos`` of the MuJoCo joint named in the comment). Motors: ``position``
actuators named as the motors with ``ctrlrange`` and the joint ``range`` from the file's motor
range. Gravity is off and contacts disabled (a linkage drawn with no ``up``).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from ..model import BODY_ROTATIONS, GROUND, Mechanism, joint_vector, spanning_tree
from .exporters import ExportFormat, register_export_format

__all__ = ["Closure", "mjcf_document", "closure_text"]

_OMEGA = 2 * np.pi * 20.0  # rad/s: the motors' bandwidth (position gains)


@dataclass(frozen=True)
class Closure:
    """A cut joint and how it closes its loop: ``"connect"``, ``"2 connect"``, ``"weld"`` or ``"closure body + weld"``."""

    joint: str
    type: str
    equality: str


def _v(x) -> str:
    return " ".join(f"{float(c):.12g}" for c in np.asarray(x, dtype=float).ravel())


def _closure_kind(mech: Mechanism, i: int) -> str:
    """How a cut joint closes its loop: its type's (`JointSpec.mjcf_closure`), or its MuJoCo joints on a closure
    body welded to body B (a motor always: its actuator needs its joint)."""
    if any(m.joint == i for m in mech.motors):
        return "closure body + weld"
    return mech.joints[i].spec.mjcf_closure or "closure body + weld"


def _mj_names(joint) -> list[str]:
    """The MuJoCo joints of a file joint, by angle: ``NAME`` for one, ``NAME_0``, ``NAME_1``, … for several."""
    n = len(joint.spec.mjcf)
    return [joint.name] if n == 1 else [f"{joint.name}_{k}" for k in range(n)]


class _Writer:
    """Builds the MJCF element tree of one mechanism."""

    def __init__(self, mech: Mechanism):
        self.mech = mech
        self.L = mech.reference_length
        self.radius = 0.02 * self.L
        self.edges, self.cuts = spanning_tree(mech)
        self.sites: dict[int, list[ET.Element]] = {}
        self.mj_joints: dict[int, list[str]] = {}  # file joint -> MuJoCo joint names by angle index
        mass = 1000.0 * np.pi * self.radius ** 2 * self.L  # a capsule of length L: kg
        self.small = f"{0.01 * mass:.6g}", f"{0.01 * mass * self.L ** 2:.6g}"
        self.inertia = mass * self.L ** 2  # kg m²: the scale of the actuators' gains

    # -- elements -------------------------------------------------------------
    def _inertial(self, body: ET.Element, at) -> None:
        m, i = self.small
        ET.SubElement(body, "inertial", pos=_v(at), mass=m, diaginertia=f"{i} {i} {i}")

    def _points(self, b: int) -> list[np.ndarray]:
        pts = [j.at for j in self.mech.joints if b in (j.body_a, j.body_b)]
        for v in self.mech.end_effector:
            if v.kind == "point" and v.body == b:
                pts.append(v.at if v.at is not None else self.mech.joints[v.joint].at)
        out = []
        for p in pts:
            if all(np.linalg.norm(p - q) > 1e-9 * self.L for q in out):
                out.append(np.asarray(p, dtype=float))
        return out

    def _parts(self, el: ET.Element, b: int) -> bool:
        """The file's capsules of body ``b`` as geoms (module docstring); False if it has none."""
        cs = self.mech.capsule_set()
        rows = [] if cs is None else [k for k in range(len(cs.body)) if cs.body[k] == b]
        name = self.mech.body_name(b)
        for n, k in enumerate(rows):
            size = f"{max(float(cs.radius[k]), 1e-9 * self.L):.12g}"  # MuJoCo needs a positive size
            if np.linalg.norm(cs.p1[k] - cs.p0[k]) <= 1e-12 * self.L:
                ET.SubElement(el, "geom", name=f"{name}_part_{n}", type="sphere", size=size, pos=_v(cs.p0[k]))
            else:
                ET.SubElement(el, "geom", name=f"{name}_part_{n}", size=size,
                              fromto=_v(np.concatenate([cs.p0[k], cs.p1[k]])), rgba="0.3 0.5 0.8 1")
        return bool(rows)

    def _geoms(self, el: ET.Element, b: int) -> None:
        if self._parts(el, b):
            return
        pts = self._points(b)
        name = self.mech.body_name(b)
        if len(pts) <= 1:
            # a body whose joints all meet in one point (a spherical wrist's links, its platform): its
            # sphere sits a tenth of L out along one of its joints' axes, not on the point. Centred
            # there, its mass would sit where every body turns about (the wrist's centre): MuJoCo then
            # sees no inertia behind the loop-closing connects (invweight 0, regularization 1e-15),
            # and its solver diverged within a few steps
            at = pts[0] if pts else np.zeros(3)
            axis = next((j.axes[0] for j in self.mech.joints if b in (j.body_a, j.body_b) and len(j.axes)),
                        np.array([1.0, 0.0, 0.0]))
            ET.SubElement(el, "geom", name=f"{name}_0", type="sphere", size=f"{2 * self.radius:.6g}",
                          pos=_v(at + 0.1 * self.L * axis))
            return
        pairs = [(0, k) for k in range(1, len(pts))]
        if len(pts) == 3:
            pairs.append((1, 2))
        for n, (p, q) in enumerate(pairs):
            ET.SubElement(el, "geom", name=f"{name}_{n}", fromto=_v(np.concatenate([pts[p], pts[q]])))

    def _chain(self, parent: ET.Element, i: int, forward: bool, name: str) -> ET.Element:
        """Body ``name`` under ``parent``, moving by file joint ``i``'s MuJoCo joints (`JointSpec.mjcf`; with
        ``mjcf_cross``, the first on an intermediate body ``JOINT_cross``, in tree order); returns the body."""
        j = self.mech.joints[i]
        spec, s = j.spec, 1.0 if forward else -1.0
        motor = next((m for m in self.mech.motors if m.joint == i), None)
        rng = {"range": _v(motor.range)} if motor is not None and motor.range is not None else {}
        at, names = _v(j.at), _mj_names(j)
        self.mj_joints[i] = names
        order = list(range(len(spec.mjcf))) if forward or not spec.mjcf_cross else list(reversed(range(len(spec.mjcf))))
        if spec.mjcf_cross:
            cross = ET.SubElement(parent, "body", name=f"{j.name}_cross", pos="0 0 0")
            self._inertial(cross, j.at)
            self._joint(cross, j, order[0], names, s, at, {})
            body = ET.SubElement(cross, "body", name=name, pos="0 0 0")
            for k in order[1:]:
                self._joint(body, j, k, names, s, at, {})
            return body
        body = ET.SubElement(parent, "body", name=name, pos="0 0 0")
        for k in order:
            self._joint(body, j, k, names, s, at, rng if len(names) == 1 else {})
        return body

    @staticmethod
    def _joint(body: ET.Element, j, k: int, names: list[str], s: float, at: str, extra: dict) -> None:
        """MuJoCo joint ``k`` of file joint ``j`` (its axis negated by ``s`` where the tree runs from B to A)."""
        sim = j.spec.mjcf[k]
        attrs = {} if sim.axis is None else {"axis": _v(s * joint_vector(j, sim.axis))}
        ET.SubElement(body, "joint", name=names[k], type=sim.kind, pos=at, **attrs, **extra)

    def _fill(self, el: ET.Element, b: int) -> None:
        """Body ``b``'s geometry, sites, children in the tree and closure bodies, into ``el``."""
        self._geoms(el, b)
        el.extend(self.sites.get(b, []))
        for e in self.edges:
            if e.parent == b:
                self._fill(self._chain(el, e.joint, e.forward, self.mech.body_name(e.child)), e.child)
        for i in self.cuts:
            j = self.mech.joints[i]
            if j.body_a == b and _closure_kind(self.mech, i) == "closure body + weld":
                self._inertial(self._chain(el, i, True, f"{j.name}_closure"), j.at)

    # -- sites, equalities, actuators -------------------------------------------
    def _site(self, b: int, name: str, at) -> None:
        el = ET.Element("site", name=name, pos=_v(at))
        self.sites.setdefault(b, []).append(el)

    def _closures(self, eq: ET.Element) -> list[Closure]:
        out = []
        for i in self.cuts:
            j = self.mech.joints[i]
            kind = _closure_kind(self.mech, i)
            out.append(Closure(j.name, j.type, kind))
            a, b = (("world" if k == GROUND else self.mech.body_name(k)) for k in (j.body_a, j.body_b))
            if kind in ("connect", "2 connect"):
                points = [j.at] if kind == "connect" else [j.at, j.at + 0.25 * self.L * j.axis]
                for k, p in enumerate(points):
                    tag = f"{j.name}" if kind == "connect" else f"{j.name}_{k}"
                    self._site(j.body_a, f"{tag}_a", p)
                    self._site(j.body_b, f"{tag}_b", p)
                    ET.SubElement(eq, "connect", name=tag, site1=f"{tag}_a", site2=f"{tag}_b")
            else:
                first = a if kind == "weld" else f"{j.name}_closure"
                ET.SubElement(eq, "weld", name=j.name, body1=first, body2=b, relpose="0 0 0 1 0 0 0",
                              anchor=_v(j.at))
        return out

    def _ee_sites(self) -> list[str]:
        """Sites at the end-effector points (one per distinct point); lines of the comment naming them."""
        groups: dict[tuple, list] = {}
        for v in self.mech.end_effector:
            if v.kind == "point":
                at = v.at if v.at is not None else self.mech.joints[v.joint].at
                key = (v.body, tuple(np.round(at / self.L, 9)))
                groups.setdefault(key, [v.body, at, []])[2].append(v)
            elif v.kind == "rotation":
                at = next(j.at for j in self.mech.joints if v.body in (j.body_a, j.body_b))
                groups.setdefault(("rotation", v.body), [v.body, at, []])[2].append(v)
            else:
                j = self.mech.joints[v.joint]
                groups.setdefault(("joint", v.joint), [j.body_b, j.at, []])[2].append(v)
        lines = []
        for body, at, vs in groups.values():
            name = "ee_" + "_".join(v.name for v in vs)
            self._site(body, name, at)
            for v in vs:
                if v.kind == "point":
                    lines.append(f"{v.name}: coordinate {'xyz'[v.coordinate]} of site {name} (m)")
                elif v.kind == "rotation":
                    lines.append(f"{v.name}: {BODY_ROTATIONS[v.angle]} of site {name}'s frame, Z-Y-X angles "
                                 "R = Rz(yaw) Ry(pitch) Rx(roll) about the world axes (rad)")
                else:
                    lines.append(f"{v.name}: angle {v.angle} of joint {self.mech.joints[v.joint].name} "
                                 f"(MuJoCo joint(s) {', '.join(self._mj_names(v.joint))}; site {name} on it)")
        return lines

    def _mj_names(self, i: int) -> list[str]:
        return _mj_names(self.mech.joints[i])

    def _actuators(self, act: ET.Element) -> None:
        lengths = [1.0 if m.kind == "angle" else 1.0 / self.L for m in self.mech.motors]
        for m, scale in zip(self.mech.motors, lengths):
            target = self._mj_names(m.joint)[0]
            inertia = self.inertia * scale ** 2
            kp, kv = inertia * _OMEGA ** 2, 2.0 * inertia * _OMEGA  # critically damped at _OMEGA
            attrs = {"ctrlrange": _v(m.range)} if m.range is not None else {}
            ET.SubElement(act, "position", name=m.name, joint=target, kp=f"{kp:.6g}", kv=f"{kv:.6g}", **attrs)

    def document(self) -> tuple[ET.Element, list[Closure]]:
        mech = self.mech
        root = ET.Element("mujoco", model=mech.name)
        ee_lines = self._ee_sites()
        eq = ET.Element("equality")
        closures = self._closures(eq)
        root.append(ET.Comment(_comment(mech, closures, ee_lines)))
        ET.SubElement(root, "compiler", angle="radian", autolimits="true")
        opt = ET.SubElement(root, "option", gravity="0 0 0", timestep="0.001", integrator="implicitfast")
        ET.SubElement(opt, "flag", contact="disable")
        default = ET.SubElement(root, "default")
        ET.SubElement(default, "joint", damping=f"{0.2 * self.inertia * _OMEGA:.6g}", armature=f"{0.01 * self.inertia:.6g}")
        ET.SubElement(default, "equality", solref="0.004 1")
        ET.SubElement(default, "geom", type="capsule", size=f"{self.radius:.6g}", density="1000",
                      rgba="0.6 0.6 0.7 1")
        ET.SubElement(default, "site", size=f"{0.5 * self.radius:.6g}", rgba="1 0.3 0.2 1")
        world = ET.SubElement(root, "worldbody")
        self._fill(world, GROUND)
        if len(eq):
            root.append(eq)
        if mech.geometry is not None and mech.geometry.ignore:
            contact = ET.SubElement(root, "contact")
            for a, b in mech.geometry.ignore:
                ET.SubElement(contact, "exclude", body1="world" if a == GROUND else mech.body_name(a),
                              body2="world" if b == GROUND else mech.body_name(b))
        if mech.motors:
            self._actuators(ET.SubElement(root, "actuator"))
        return root, closures


def _comment(mech: Mechanism, closures: list[Closure], ee_lines: list[str]) -> str:
    lines = [f" {mech.name}: exported by linkopt from {mech.source} (metres, radians; qpos = 0 is the rest pose).",
             " Loop closures (joints cut from the kinematic tree):"]
    lines += [f"   {c}" for c in closure_text(closures)] or ["   none (the mechanism is a tree)"]
    lines.append(" End-effector variables:")
    lines += [f"   {t}" for t in ee_lines]
    if mech.geometry is not None:
        lines.append(f" Solid parts: geoms BODY_part_K are the file's capsules (clearance.min "
                     f"{mech.geometry.clearance_min:.6g} m); mj_geomDistance between two is their clearance.")
    lines.append(" Motors: position actuators named as the motors; ctrl is the motor value (rad or m). ")
    return "\n".join(lines)


def closure_text(closures: list[Closure]) -> list[str]:
    """One line per loop closure: the cut joint, its type and the equality that closes it."""
    how = {"connect": "connect at its centre (exact)",
           "2 connect": "two connect on its axis (exact: a hinge)",
           "weld": "weld of its two bodies (exact)",
           "closure body + weld": "its MuJoCo joints on body JOINT_closure, welded to body B (exact)"}
    return [f"{c.joint} ({c.type}): {how[c.equality].replace('JOINT', c.joint)}" for c in closures]


def mjcf_document(mech: Mechanism) -> tuple[str, list[str]]:
    """The MJCF text of ``mech`` (module docstring) and its loop closures, one line each (`closure_text`)."""
    root, closures = _Writer(mech).document()
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n", closure_text(closures)


register_export_format(ExportFormat("mjcf", (".xml", ".mjcf"), "MJCF, MuJoCo", "loop closures", mjcf_document))
