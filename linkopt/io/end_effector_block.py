"""The ``end_effector`` block: backward-kinematics variables b_k.

A variable is a world coordinate of a point on a moving body (a fixed local
point ``at`` or a joint's location; lengths) or an angle of a joint (its type's
angles, `JointSpec.angles`; a length where the angle is a displacement).
"""

from __future__ import annotations

from ..model import GROUND, EndEffectorVar, frozen_array
from .checks import _Ctx, _keys, _mapping, _name, _range, _vector
from .messages import _describe
from .scope import _Scope

__all__: list[str] = []  # helpers of linkopt.io's modules only


def _parse_end_effector(sc: _Scope) -> None:
    """Every variable into ``sc.ee``, in file order."""
    ce = sc.root.child(sc.doc, "end_effector")
    edoc = _mapping(ce, sc.doc["end_effector"], "a mapping of end-effector variable names to variables")
    for vname, vd in edoc.items():
        cv = ce.child(edoc, vname)
        if not isinstance(vname, str):
            raise cv.error(f"expected a variable name (text), got {_describe(vname)}")
        vd = _mapping(cv, vd, "a variable {point: ..., coordinate: x, range: [lo, hi]} or {joint: J, range: ...}")
        if "point" in vd:
            sc.ee.append(_point_variable(sc, cv, vname, vd))
        elif "joint" in vd:
            sc.ee.append(_joint_variable(sc, cv, vname, vd))
        else:
            raise cv.error("expected 'point' (a point coordinate) or 'joint' (a joint angle)")


def _point_variable(sc: _Scope, cv: _Ctx, vname: str, vd: dict) -> EndEffectorVar:
    ls = sc.ls
    _keys(cv, vd, ["point", "coordinate", "range"], ["point", "coordinate", "range"])
    cp = cv.child(vd, "point")
    pd = _mapping(cp, vd["point"], "{body: B, at: [x, y, z]} or {body: B, joint: J}")
    _keys(cp, pd, ["body", "at", "joint"], ["body"])
    body = _name(cp.child(pd, "body"), pd["body"], sc.blist, "body")
    if ("at" in pd) == ("joint" in pd):
        raise cp.error("expected exactly one of 'at' or 'joint'")
    coord = vd["coordinate"]
    if coord not in ("x", "y", "z"):
        raise cv.child(vd, "coordinate").error(f"expected x, y or z, got {_describe(coord)}")
    lo, hi = _range(cv.child(vd, "range"), vd["range"])
    if "at" in pd:
        at = frozen_array(_vector(cp.child(pd, "at"), pd["at"]) * ls)
        var = EndEffectorVar(vname, "point", (lo * ls, hi * ls), body=sc.bindex[body], at=at,
                             coordinate="xyz".index(coord), is_length=True)
    else:
        jn = _name(cp.child(pd, "joint"), pd["joint"], sc.jindex, "joint")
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


def _joint_variable(sc: _Scope, cv: _Ctx, vname: str, vd: dict) -> EndEffectorVar:
    _keys(cv, vd, ["joint", "angle", "range"], ["joint", "range"])
    jn = _name(cv.child(vd, "joint"), vd["joint"], sc.jindex, "joint")
    jj = sc.joints[sc.jindex[jn]]
    n_angles = jj.spec.n_angles
    if n_angles == 0:
        raise cv.child(vd, "joint").error(f"a {jj.type} joint has no angle to use as a variable")
    ang = vd.get("angle", 0)
    if isinstance(ang, bool) or ang not in range(n_angles):
        raise cv.child(vd, "angle").error(
            f"a {jj.type} joint has angle{'s' if n_angles > 1 else ''} "
            f"{', '.join(map(str, range(n_angles)))}; got {_describe(ang)}")
    is_len = jj.spec.is_length(int(ang))
    lo, hi = _range(cv.child(vd, "range"), vd["range"])
    s = sc.ls if is_len else sc.an
    return EndEffectorVar(vname, "angle", (lo * s, hi * s), joint=sc.jindex[jn], angle=int(ang), is_length=is_len)
