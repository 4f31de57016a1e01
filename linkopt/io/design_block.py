"""The ``design`` block: design parameters p_i and the fields they move.

A move of parameter p_i changes ``field`` of a joint (its location ``at.*`` or,
for a joint with axes, a rotation ``axis.r*`` of its axes about a world axis)
or of an end-effector point given with ``at`` by ``scale · (p_i − value)``
(file units; `Mechanism.with_parameters`).
"""

from __future__ import annotations

from ..model import AT_FIELDS, DesignParameter, Move
from .checks import (
    MAX_ANGLE_RAD,
    MAX_LENGTH_M,
    Context,
    expect_keys,
    expect_mapping,
    expect_name,
    expect_number,
    expect_range,
)
from .messages import describe, short_repr
from .scope import Scope

__all__ = ["parse_design"]


def parse_design(sc: Scope) -> list[DesignParameter]:
    """The design parameters, in file order (none without a ``design`` block)."""
    design: list[DesignParameter] = []
    if sc.doc.get("design") is None:
        return design
    cd = sc.root.child(sc.doc, "design")
    ddoc = expect_mapping(cd, sc.doc["design"], "a mapping of design parameter names to parameters")
    eindex = {v.name: i for i, v in enumerate(sc.ee)}
    for pname, pd in ddoc.items():
        cpp = cd.child(ddoc, pname)
        if not isinstance(pname, str):
            raise cpp.error(f"expected a parameter name (text), got {describe(pname)}")
        pd = expect_mapping(cpp, pd, "{value: v, bounds: [lo, hi], moves: [...]}")
        expect_keys(cpp, pd, ["value", "bounds", "moves"], ["bounds", "moves"])
        value = expect_number(cpp.child(pd, "value"), pd.get("value", 0.0))
        cbd = cpp.child(pd, "bounds")
        lo, hi = expect_range(cbd, pd["bounds"])
        if not lo <= value <= hi:
            raise cbd.error(f"bounds [{lo:g}, {hi:g}] must contain the value {value:g}")
        cmv = cpp.child(pd, "moves")
        mv = pd["moves"]
        if not isinstance(mv, list) or not mv:
            raise cmv.error(f"expected a non-empty list of moves, got {describe(mv)}")
        moves = tuple(_parse_move(sc, cmv.child(mv, k), md, eindex) for k, md in enumerate(mv))
        reach = max(abs(lo - value), abs(hi - value))
        for k, m in enumerate(moves):
            _check_reach(sc, cmv.child(mv, k), m, reach)
        design.append(DesignParameter(pname, value, (lo, hi), moves))
    return design


def _check_reach(sc: Scope, ck: Context, m: Move, reach: float) -> None:
    """A move's largest change over the bounds, |scale| · max|bound − value|, must be within the
    bound of a length (an ``at.*`` field, `MAX_LENGTH_M`) or an angle (an axis rotation, `MAX_ANGLE_RAD`)."""
    if m.field in AT_FIELDS:
        kind, scale, unit, bound, si = "length", sc.ls, sc.units.length, MAX_LENGTH_M, "m"
    else:
        kind, scale, unit, bound, si = "angle", sc.an, sc.units.angle, MAX_ANGLE_RAD, "rad"
    d = abs(m.scale) * reach
    if not d * scale <= bound:
        raise ck.error(f"this move changes {m.field} by up to {d:g} {unit} over the bounds (|scale| × the "
                       f"bounds' distance from the value); expected a {kind} of at most {bound:g} {si}")


def _parse_move(sc: Scope, ck: Context, md, eindex: dict[str, int]) -> Move:
    md = expect_mapping(ck, md, "{joint: J, field: at.x, scale: 1} or {point: NAME, field: at.x}")
    expect_keys(ck, md, ["joint", "point", "field", "scale"], ["field"])
    if ("joint" in md) == ("point" in md):
        raise ck.error("expected exactly one of 'joint' or 'point'")
    fld = md["field"]
    scale = expect_number(ck.child(md, "scale"), md.get("scale", 1.0))
    if "joint" in md:
        jn = expect_name(ck.child(md, "joint"), md["joint"], sc.jindex, "joint")
        allowed = sc.joints[sc.jindex[jn]].spec.fields
        if fld not in allowed:
            raise ck.child(md, "field").error(
                f"unknown field {short_repr(fld, 80)} for joint {jn!r}; expected one of {', '.join(allowed)}")
        return Move("joint", jn, sc.jindex[jn], fld, scale)
    pn = expect_name(ck.child(md, "point"), md["point"], eindex, "end-effector variable")
    if sc.ee[eindex[pn]].kind != "point":
        raise ck.child(md, "point").error(
            f"end-effector variable {pn!r} is a {'joint angle' if sc.ee[eindex[pn]].kind == 'angle' else 'rotation'}, "
            "not a point; "
            "expected a point given with 'at'")
    if sc.ee[eindex[pn]].at is None:
        raise ck.child(md, "point").error(
            f"end-effector variable {pn!r} is not a point given with 'at' "
            "(a point given by a joint moves with that joint; move the joint instead)")
    if fld not in AT_FIELDS:
        raise ck.child(md, "field").error(
            f"unknown field {short_repr(fld, 80)} for a point; expected at.x, at.y or at.z")
    return Move("point", pn, eindex[pn], fld, scale)
