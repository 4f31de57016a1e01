"""The ``end_effector`` block: backward-kinematics variables b_k.

A variable is a world coordinate of a point on a moving body (a fixed local
point ``at`` or a joint's location; lengths) or an angle of a joint (its type's
angles, `JointSpec.angles`; a length where the angle is a displacement).
"""

from __future__ import annotations

from ..model import GROUND, EndEffectorVar, frozen_array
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
        vd = expect_mapping(cv, vd, "a variable {point: ..., coordinate: x, range: [lo, hi]} or {joint: J, range: ...}")
        if "point" in vd:
            sc.ee.append(_point_variable(sc, cv, vname, vd))
        elif "joint" in vd:
            sc.ee.append(_joint_variable(sc, cv, vname, vd))
        else:
            raise cv.error("expected 'point' (a point coordinate) or 'joint' (a joint angle)")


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
