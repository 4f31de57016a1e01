"""The ``end_effector`` block: backward-kinematics variables b_k.

A variable is a world coordinate of a point on a moving body (a fixed local
point ``at`` or a joint's location; lengths), an angle of a joint (its type's
angles, `JointSpec.angles`; a length where the angle is a displacement), or a
rotation of a moving body (roll, pitch or yaw: Z-Y-X Tait–Bryan angles of its
rotation R = Rz(yaw) Ry(pitch) Rx(roll) from its rest orientation,
`linkopt.model.spatial` (S2); the pitch range must stay inside (−90°, 90°),
where the angles are defined).
"""

from __future__ import annotations

import numpy as np

from ..model import BODY_ROTATIONS, GROUND, EndEffectorVar, frozen_array, is_planar_joint
from .checks import (
    Context,
    expect_bounded,
    expect_keys,
    expect_mapping,
    expect_name,
)
from .messages import describe
from .scope import Scope

__all__ = ["parse_end_effector"]


def parse_end_effector(sc: Scope) -> None:
    """Every variable into ``sc.ee``, in file order."""
    ce = sc.root.child(sc.doc, "end_effector")
    edoc = expect_mapping(ce, sc.doc["end_effector"], "a mapping of end-effector variable names to variables")
    for vname, vd in edoc.items():
        cv = ce.child(edoc, vname)
        if not isinstance(vname, str):
            raise cv.error(f"expected a variable name (text), got {describe(vname)}")
        vd = expect_mapping(cv, vd, "a variable {point: ..., coordinate: x, range: [lo, hi]}, {joint: J, range: ...} "
                                    "or {body: B, rotation: roll|pitch|yaw, range: ...}")
        if "rotation" in vd or "body" in vd:
            sc.ee.append(_rotation_variable(sc, cv, vname, vd))
        elif "point" in vd:
            sc.ee.append(_point_variable(sc, cv, vname, vd))
        elif "joint" in vd:
            sc.ee.append(_joint_variable(sc, cv, vname, vd))
        else:
            raise cv.error("expected 'point' (a point coordinate), 'joint' (a joint angle) or 'body' with "
                           "'rotation' (a body's roll, pitch or yaw)")


def _point_variable(sc: Scope, cv: Context, vname: str, vd: dict) -> EndEffectorVar:
    ls = sc.ls
    expect_keys(cv, vd, ["point", "coordinate", "range"], ["point", "coordinate", "range"])
    cp = cv.child(vd, "point")
    pd = expect_mapping(cp, vd["point"], "{body: B, at: [x, y, z]} or {body: B, joint: J}")
    expect_keys(cp, pd, ["body", "at", "joint"], ["body"])
    body = expect_name(cp.child(pd, "body"), pd["body"], sc.blist, "body")
    if ("at" in pd) == ("joint" in pd):
        raise cp.error("expected exactly one of 'at' or 'joint'")
    coord = vd["coordinate"]
    if coord not in ("x", "y", "z"):
        raise cv.child(vd, "coordinate").error(f"expected x, y or z, got {describe(coord)}")
    lo, hi = expect_bounded(cv.child(vd, "range"), vd["range"], ls, sc.units.length, n=2)
    if "at" in pd:
        at = frozen_array(expect_bounded(cp.child(pd, "at"), pd["at"], ls, sc.units.length) * ls)
        var = EndEffectorVar(vname, "point", (lo * ls, hi * ls), body=sc.bindex[body], at=at,
                             coordinate="xyz".index(coord), is_length=True)
    else:
        jn = expect_name(cp.child(pd, "joint"), pd["joint"], sc.jindex, "joint")
        jj = sc.joints[sc.jindex[jn]]
        if sc.bindex[body] not in (jj.body_a, jj.body_b):
            raise cp.child(pd, "joint").error(
                f"joint {jn!r} does not touch body {body!r} (it connects "
                f"{sc.jdoc[jn]['bodies'][0]!r} and {sc.jdoc[jn]['bodies'][1]!r})")
        var = EndEffectorVar(vname, "point", (lo * ls, hi * ls), body=sc.bindex[body], joint=sc.jindex[jn],
                             coordinate="xyz".index(coord), is_length=True)
    if sc.bindex[body] == GROUND:
        raise cp.child(pd, "body").error(
            "an end-effector point on the ground never moves; expected a moving body")
    return var


def _joint_variable(sc: Scope, cv: Context, vname: str, vd: dict) -> EndEffectorVar:
    expect_keys(cv, vd, ["joint", "angle", "range"], ["joint", "range"])
    jn = expect_name(cv.child(vd, "joint"), vd["joint"], sc.jindex, "joint")
    jj = sc.joints[sc.jindex[jn]]
    n_angles = jj.spec.n_angles
    if n_angles == 0:
        raise cv.child(vd, "joint").error(f"a {jj.type} joint has no angle to use as a variable")
    ang = vd.get("angle", 0)
    if isinstance(ang, bool) or ang not in range(n_angles):
        raise cv.child(vd, "angle").error(
            f"a {jj.type} joint has angle{'s' if n_angles > 1 else ''} "
            f"{', '.join(map(str, range(n_angles)))}; got {describe(ang)}")
    is_len = jj.spec.is_length(int(ang))
    s = sc.ls if is_len else sc.an
    unit, what = (sc.units.length, "length") if is_len else (sc.units.angle, "angle")
    lo, hi = expect_bounded(cv.child(vd, "range"), vd["range"], s, unit, what, n=2)
    return EndEffectorVar(vname, "angle", (lo * s, hi * s), joint=sc.jindex[jn], angle=int(ang), is_length=is_len)


def _rotation_variable(sc: Scope, cv: Context, vname: str, vd: dict) -> EndEffectorVar:
    """``{body: B, rotation: roll|pitch|yaw, range: [lo, hi]}`` (angles in the file's unit)."""
    mixed = [k for k in ("point", "joint", "coordinate", "at", "angle") if k in vd]
    if mixed:
        raise cv.child(vd, mixed[0]).error(
            f"'{mixed[0]}' does not go with 'body'/'rotation': a body's rotation is "
            "{body: B, rotation: roll|pitch|yaw, range: [lo, hi]}; a point coordinate is "
            "{point: {body: B, at: [x, y, z]}, coordinate: x, range: [lo, hi]}; give one or the other")
    expect_keys(cv, vd, ["body", "rotation", "range"], ["body", "rotation", "range"])
    body = expect_name(cv.child(vd, "body"), vd["body"], sc.blist, "body")
    if sc.bindex[body] == GROUND:
        raise cv.child(vd, "body").error("the ground never turns; expected a moving body")
    cr = cv.child(vd, "rotation")
    rot = vd["rotation"]
    if not isinstance(rot, str) or rot not in BODY_ROTATIONS:
        raise cr.error(f"expected roll, pitch or yaw (Z-Y-X angles about the world axes), got {describe(rot)}")
    k = BODY_ROTATIONS.index(rot)
    for other in sc.ee:
        if other.kind == "rotation" and other.body == sc.bindex[body] and other.angle == k:
            raise cr.error(f"body {body!r} already has its {rot} as variable {other.name!r}; "
                           "a body's rotation gives each of roll, pitch and yaw at most once")
    if k != 2 and sc.joints and all(is_planar_joint(j) for j in sc.joints):
        raise cr.error(f"every joint keeps the motion in planes z = const, so {body!r} turns only about z: "
                       f"its {rot} is always 0; expected rotation: yaw")
    lo, hi = expect_bounded(cv.child(vd, "range"), vd["range"], sc.an, sc.units.angle, "angle", n=2)
    lo, hi = lo * sc.an, hi * sc.an
    half = 90.0 if sc.units.angle == "deg" else np.pi / 2
    if k == 1 and not (-np.pi / 2 < lo and hi < np.pi / 2):
        raise cv.child(vd, "range").error(
            f"a pitch range must stay inside (-{half:g}, {half:g}) {sc.units.angle}: at pitch ±{half:g} "
            "roll and yaw turn about the same axis (gimbal lock) and are not defined")
    if not (-np.pi <= lo and hi <= np.pi):
        raise cv.child(vd, "range").error(
            f"a {rot} range must stay inside [-{2 * half:g}, {2 * half:g}] {sc.units.angle}, where the angle is read")
    return EndEffectorVar(vname, "rotation", (lo, hi), body=sc.bindex[body], angle=k, is_length=False)
