"""The ``joints`` block: each joint's type, bodies, location, axes and motor.

What a type allows (keys, axes, motor) is read from its `JointSpec`
(`linkopt.model.JOINT_SPECS`). Axes are unit vectors: a universal joint's two
axes must be perpendicular (a1 is then made exactly perpendicular to a0,
a1 ← (a1 − (a1·a0) a0)/‖·‖); a spherical joint's three axes must be
orthonormal (made exact by QR, keeping a0 and the handedness), default the
world axes.

Limits (`linkopt.model.JointLimit`): ``range: [lo, hi]`` (revolute: an angle, prismatic: a
length), ``ranges: [[lo0, hi0], [lo1, hi1]]`` (universal: θ0, θ1; cylindrical: the slide, then
the angle; ``null`` for a free one), ``cone: c`` (spherical: the tilt of a2 at most c,
0 < c < 180°), in file units, lo < hi; an angle range within [−180°, 180°]; rest (0) inside
(lo ≤ 0 ≤ hi), because every solve starts from rest. A motor joint's range is its motor's.
"""

from __future__ import annotations

import math

import numpy as np

from ..model import JOINT_SPECS, JOINT_TYPES, LIMIT_KEYS, Joint, JointLimit, JointSpec, Motor, frozen_array
from .checks import (
    Context,
    expect_axis,
    expect_bounded,
    expect_keys,
    expect_mapping,
    expect_name,
    expect_number,
)
from .messages import describe, unknown
from .scope import Scope

__all__ = ["parse_joints"]

_MOTOR_TYPES = " or ".join(t for t, s in JOINT_SPECS.items() if s.motor)


def parse_joints(sc: Scope) -> None:
    """Every joint (and its motor) into ``sc.joints``, ``sc.jindex``, ``sc.motors``."""
    cj = sc.root.child(sc.doc, "joints")
    sc.jdoc = jdoc = expect_mapping(cj, sc.doc["joints"], "a mapping of joint names to joints")
    if not jdoc:
        raise cj.error("expected at least one joint")
    for jname, jd in jdoc.items():
        _parse_joint(sc, cj.child(jdoc, jname), jname, jd)


def _parse_joint(sc: Scope, cjj: Context, jname, jd) -> None:
    if not isinstance(jname, str):
        raise cjj.error(f"expected a joint name (text), got {describe(jname)}")
    jd = expect_mapping(cjj, jd, "a joint mapping {type: ..., bodies: [A, B], at: [x, y, z], ...}")
    if "type" not in jd:
        raise cjj.error(f"missing required key 'type' (one of {', '.join(JOINT_TYPES)})")
    jtype = jd["type"]
    if jtype not in JOINT_TYPES:
        raise cjj.child(jd, "type").error(unknown("joint type", jtype, JOINT_TYPES))
    spec = JOINT_SPECS[jtype]
    if "motor" in jd and not spec.motor:
        raise cjj.child(jd, "motor").error(f"a motor can only be a {_MOTOR_TYPES} joint, not {jtype}")
    _limit_keys_allowed(cjj, jd, spec)
    expect_keys(cjj, jd, spec.keys, spec.required)
    cbod = cjj.child(jd, "bodies")
    jb = jd["bodies"]
    if not isinstance(jb, list) or len(jb) != 2:
        raise cbod.error(f"expected two bodies [A, B], got {describe(jb)}")
    A = expect_name(cbod.child(jb, 0), jb[0], sc.blist, "body")
    B = expect_name(cbod.child(jb, 1), jb[1], sc.blist, "body")
    if A == B:
        raise cbod.child(jb, 1).error(f"a joint must connect two distinct bodies; both are {A!r}")
    at = expect_bounded(cjj.child(jd, "at"), jd["at"], sc.ls, sc.units.length) * sc.ls
    axes = _parse_axes(cjj, jd, spec)
    ji = len(sc.joints)
    sc.jindex[jname] = ji
    limits = _parse_limits(sc, cjj, jd, spec)
    sc.joints.append(Joint(jname, jtype, sc.bindex[A], sc.bindex[B], frozen_array(at), frozen_array(axes), limits))
    if "motor" in jd:
        sc.motors.append(_parse_motor(sc, cjj, jd, spec, ji))


def _limit_keys_allowed(cjj: Context, jd: dict, spec: JointSpec) -> None:
    """A pointed error for a limit key the joint's type does not take (or on a motor joint)."""
    for key, types in LIMIT_KEYS.items():
        if key not in jd:
            continue
        if "motor" in jd:
            raise cjj.child(jd, key).error(
                f"a motor joint is limited by its motor's range: give motor: {{range: [lo, hi]}} "
                f"instead of {key}")
        if spec.limit_key != key:
            what = "a fixed joint has no motion to limit" if spec.limit_key is None else \
                f"a {spec.name} joint is limited by {spec.limit_key}"
            raise cjj.child(jd, key).error(f"{key} is for {' or '.join(types)} joints; {what}")


def _parse_limits(sc: Scope, cjj: Context, jd: dict, spec: JointSpec) -> tuple[JointLimit, ...]:
    key = spec.limit_key
    if key is None or key not in jd:
        return ()
    cl, v = cjj.child(jd, key), jd[key]
    if key == "cone":
        c = expect_number(cl, v, "a half-angle (a number)")
        if not 0 < c * sc.an < math.pi:
            raise cl.error(f"expected a cone half-angle in (0, {math.pi / sc.an:g}) {sc.units.angle}, got {c:g}")
        return (JointLimit("cone", 2, 0.0, c * sc.an),)
    if key == "range":
        return (_one_range(sc, cl, v, spec, 0),)
    if not isinstance(v, list) or len(v) != spec.n_angles:
        names = ", ".join(f"[lo{i}, hi{i}]" for i in range(spec.n_angles))
        raise cl.error(f"expected {spec.n_angles} ranges [{names}] (null: no limit), got {describe(v)}")
    return tuple(_one_range(sc, cl.child(v, i), r, spec, i) for i, r in enumerate(v) if r is not None)


def _one_range(sc: Scope, cr: Context, v, spec: JointSpec, angle: int) -> JointLimit:
    length = spec.is_length(angle)
    s, unit, what = (sc.ls, sc.units.length, "length") if length else (sc.an, sc.units.angle, "angle")
    lo, hi = expect_bounded(cr, v, s, unit, what, n=2)
    if not length and not (-math.pi - 1e-12 <= lo * s and hi * s <= math.pi + 1e-12):
        raise cr.error(f"expected an angle range within [{-math.pi / s:g}, {math.pi / s:g}] {unit} "
                       f"(joint angles are read in (-180, 180] degrees), got [{lo:g}, {hi:g}]")
    if not lo <= 0.0 <= hi:
        raise cr.error(f"the rest pose (0) must be inside the range, got [{lo:g}, {hi:g}]: every solve "
                       "starts from rest (the joint's value at rest is 0)")
    return JointLimit("range", angle, lo * s, hi * s, length)


def _parse_axes(cjj: Context, jd: dict, spec: JointSpec) -> np.ndarray:
    """The joint's axes ``(n_axes, 3)``; the world axes where optional and not given."""
    if spec.axes_key is None or spec.axes_key not in jd:
        return np.eye(3)[: spec.n_axes]
    read = _AXES_READERS[spec.axes_key, spec.n_axes]
    return read(cjj.child(jd, spec.axes_key), jd[spec.axes_key], spec.name)


def _one_axis(ca: Context, v, jtype: str) -> np.ndarray:
    return expect_axis(ca, v)[None, :]


def _perpendicular_axes(ca: Context, av, jtype: str) -> np.ndarray:
    if not isinstance(av, list) or len(av) != 2:
        raise ca.error(f"expected two axes [a0, a1], got {describe(av)}")
    a0, a1 = (expect_axis(ca.child(av, i), av[i]) for i in range(2))
    if abs(float(a0 @ a1)) > 1e-6:
        ang = math.degrees(math.acos(max(-1.0, min(1.0, float(a0 @ a1)))))
        raise ca.error(f"{jtype} axes must be perpendicular; they are {ang:.6g} degrees apart")
    a1 = a1 - (a1 @ a0) * a0
    return np.array([a0, a1 / np.linalg.norm(a1)])


def _orthonormal_axes(ca: Context, av, jtype: str) -> np.ndarray:
    if not isinstance(av, list) or len(av) != 3:
        raise ca.error(f"expected three axes [a0, a1, a2], got {describe(av)}")
    ax = np.array([expect_axis(ca.child(av, i), av[i]) for i in range(3)])
    for i, k in ((0, 1), (0, 2), (1, 2)):
        if abs(float(ax[i] @ ax[k])) > 1e-6:
            ang = math.degrees(math.acos(max(-1.0, min(1.0, float(ax[i] @ ax[k])))))
            raise ca.error(f"{jtype} axes must be orthonormal; axes {i} and {k} are "
                           f"{ang:.6g} degrees apart")
    # re-orthonormalize exactly, keeping a0 and the handedness
    q, r = np.linalg.qr(ax.T)
    return (q * np.sign(np.diag(r))).T


#: (file key, number of axes) -> reader of the axes' value
_AXES_READERS = {("axis", 1): _one_axis, ("axes", 2): _perpendicular_axes, ("axes", 3): _orthonormal_axes}


def _parse_motor(sc: Scope, cjj: Context, jd: dict, spec: JointSpec, ji: int) -> Motor:
    cm = cjj.child(jd, "motor")
    md = jd["motor"]
    if md is None:
        md = {}
    md = expect_mapping(cm, md, "a mapping {} or {range: [lo, hi]} (and effort: e, the largest effort it can exert)")
    expect_keys(cm, md, ["range", "effort"])
    kind = spec.motor_kind
    rng = None
    if "range" in md:
        s = sc.an if kind == "angle" else sc.ls
        unit, what = (sc.units.angle, "angle") if kind == "angle" else (sc.units.length, "length")
        lo, hi = expect_bounded(cm.child(md, "range"), md["range"], s, unit, what, n=2)
        rng = (lo * s, hi * s)
    effort = None
    if "effort" in md:
        unit = "N·m" if kind == "angle" else "N"
        effort = expect_number(cm.child(md, "effort"), md["effort"], f"a positive effort ({unit})")
        if effort <= 0:
            raise cm.child(md, "effort").error(f"expected a positive effort ({unit}): the largest effort the "
                                               f"motor can exert, got {describe(md['effort'])}")
    return Motor(sc.joints[ji].name, ji, kind, rng, effort)
