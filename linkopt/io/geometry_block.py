"""The ``geometry``, ``clearance`` and ``load`` blocks: solid parts, the clearance they keep, the load
the motors hold (`linkopt.model.geometry`).

``geometry`` maps body names (the ground too) to ``{radius: r, offset: [x, y, z], capsules: [[p0, p1,
r], ...]}``: ``radius`` puts capsules around the segments joining the body's joint points (shifted by
``offset``), ``capsules`` adds explicit ones whose ends are points ``[x, y, z]`` or names of the
body's joints (an end given by coordinates within `Geometry.COINCIDE` of one of the body's joints belongs to
that joint too). Radii are non-negative lengths. ``clearance: {min: m, ignore: [[A, B], ...]}``
needs ``geometry``; ``min`` ≥ 0 (default 0), each ignored pair two distinct bodies. ``load`` is
``{force: [Fx, Fy, Fz]}`` (N) at the end-effector point (or ``point: {body: B, joint: J | at: [x, y,
z]}``) or ``{torque: [Tx, Ty, Tz]}`` (N·m) on the end-effector body (or ``body: B``).
"""

from __future__ import annotations

import numpy as np

from ..model import GROUND, Geometry, Load, frozen_array
from .checks import (
    Context,
    expect_bounded,
    expect_keys,
    expect_magnitude,
    expect_mapping,
    expect_name,
    expect_number,
    expect_vector,
)
from .messages import describe
from .scope import Scope

__all__ = ["parse_geometry", "parse_load"]


def parse_geometry(sc: Scope) -> Geometry | None:
    """The ``geometry`` and ``clearance`` blocks (None without ``geometry``)."""
    doc = sc.doc
    if doc.get("geometry") is None:
        if doc.get("clearance") is not None:
            raise sc.root.child(doc, "clearance").error(
                "clearance needs solid parts: add a geometry: block, e.g. geometry: {crank_l: {radius: 4}}")
        return None
    cg = sc.root.child(doc, "geometry")
    gd = expect_mapping(cg, doc["geometry"], "a mapping of body names to shapes, e.g. {crank_l: {radius: 4}}")
    if not gd:
        raise cg.error("expected at least one body, e.g. {crank_l: {radius: 4}}")
    bodies = [_body_geometry(sc, cg.child(gd, name), name, bd) for name, bd in gd.items()]
    cmin, ignore = _clearance(sc)
    return Geometry(tuple(bodies), cmin, ignore)


def _length(sc: Scope, c: Context, v, what: str) -> float:
    """A non-negative length in file units, returned in m."""
    x = expect_number(c, v, f"a non-negative {what} ({sc.units.length})")
    if x < 0:
        raise c.error(f"expected a non-negative {what} ({sc.units.length}), got {describe(v)}")
    return expect_magnitude(c, x, sc.ls, sc.units.length) * sc.ls


def _body_geometry(sc: Scope, cb: Context, name, bd) -> Geometry.Body:
    body = sc.bindex[expect_name(cb, name, sc.blist, "body")]
    bd = expect_mapping(cb, bd, "a shape {radius: r}, {radius: r, offset: [x, y, z]} or {capsules: [[p0, p1, r]]}")
    expect_keys(cb, bd, ["radius", "offset", "capsules"])
    if "radius" not in bd and "capsules" not in bd:
        raise cb.error("expected radius (capsules around the body's joint points) or capsules ([[p0, p1, r], ...])")
    radius = None if "radius" not in bd else _length(sc, cb.child(bd, "radius"), bd["radius"], "radius")
    offset = np.zeros(3)
    if "offset" in bd:
        if radius is None:
            raise cb.child(bd, "offset").error("offset shifts the capsules of radius: give radius too")
        offset = expect_bounded(cb.child(bd, "offset"), bd["offset"], sc.ls, sc.units.length) * sc.ls
    capsules: tuple[Geometry.Capsule, ...] = ()
    if "capsules" in bd:
        cc, cl = cb.child(bd, "capsules"), bd["capsules"]
        if not isinstance(cl, list) or not cl:
            raise cc.error(f"expected a list of capsules [[p0, p1, r], ...], got {describe(cl)}")
        capsules = tuple(_capsule(sc, cc.child(cl, i), c, body, name) for i, c in enumerate(cl))
    return Geometry.Body(body, radius, frozen_array(offset), capsules)


def _capsule(sc: Scope, cc: Context, v, body: int, bname: str) -> Geometry.Capsule:
    if not isinstance(v, list) or len(v) != 3:
        raise cc.error(f"expected a capsule [p0, p1, radius] (p a point [x, y, z] or a joint of {bname!r}), "
                       f"got {describe(v)}")
    ends = tuple(_end(sc, cc.child(v, i), v[i], body, bname) for i in range(2))
    return Geometry.Capsule(ends, _length(sc, cc.child(v, 2), v[2], "radius"))


def _end(sc: Scope, ce: Context, v, body: int, bname: str) -> Geometry.End:
    """A capsule end: a joint of the body by name, or a point (bound to a joint it coincides with)."""
    if isinstance(v, str):
        ji = sc.jindex[expect_name(ce, v, sc.jindex, "joint")]
        j = sc.joints[ji]
        if body not in (j.body_a, j.body_b):
            raise ce.error(f"joint {v!r} does not touch body {bname!r} (it connects "
                           f"{sc.jdoc[v]['bodies'][0]!r} and {sc.jdoc[v]['bodies'][1]!r})")
        return Geometry.End(ji, frozen_array(np.zeros(3)))
    p = expect_bounded(ce, v, sc.ls, sc.units.length) * sc.ls
    for ji, j in enumerate(sc.joints):
        if body in (j.body_a, j.body_b) and float(np.linalg.norm(j.at - p)) <= Geometry.COINCIDE:
            return Geometry.End(ji, frozen_array(np.zeros(3)))
    return Geometry.End(-1, frozen_array(p))


def _clearance(sc: Scope) -> tuple[float, tuple[tuple[int, int], ...]]:
    doc = sc.doc
    if doc.get("clearance") is None:
        return 0.0, ()
    cc = sc.root.child(doc, "clearance")
    cd = expect_mapping(cc, doc["clearance"], "a mapping {min: 2, ignore: [[A, B], ...]}")
    expect_keys(cc, cd, ["min", "ignore"])
    cmin = 0.0 if "min" not in cd else _length(sc, cc.child(cd, "min"), cd["min"], "clearance")
    pairs: list[tuple[int, int]] = []
    if "ignore" in cd:
        ci, il = cc.child(cd, "ignore"), cd["ignore"]
        if not isinstance(il, list):
            raise ci.error(f"expected a list of body pairs [[A, B], ...], got {describe(il)}")
        for k, pair in enumerate(il):
            cp = ci.child(il, k)
            if not isinstance(pair, list) or len(pair) != 2:
                raise cp.error(f"expected a pair of bodies [A, B], got {describe(pair)}")
            a, b = (expect_name(cp.child(pair, i), pair[i], sc.blist, "body") for i in range(2))
            if a == b:
                raise cp.child(pair, 1).error(f"a body is never checked against itself: the pair names {a!r} twice")
            ia, ib = sc.bindex[a], sc.bindex[b]
            pairs.append((min(ia, ib), max(ia, ib)))
    return cmin, tuple(sorted(set(pairs)))


def parse_load(sc: Scope) -> Load | None:
    """The ``load`` block (None without one)."""
    doc = sc.doc
    if doc.get("load") is None:
        return None
    cl = sc.root.child(doc, "load")
    ld = expect_mapping(cl, doc["load"], "{force: [Fx, Fy, Fz]} (N) or {torque: [Tx, Ty, Tz]} (N·m)")
    expect_keys(cl, ld, ["force", "torque", "point", "body"])
    if ("force" in ld) == ("torque" in ld):
        raise cl.error("expected exactly one of force: [Fx, Fy, Fz] (N, at a point) or torque: [Tx, Ty, Tz] "
                       "(N·m, on a body)")
    kind = "force" if "force" in ld else "torque"
    vector = frozen_array(expect_vector(cl.child(ld, kind), ld[kind], 3, f"a {kind} [x, y, z] "
                                        f"({'N' if kind == 'force' else 'N·m'})"))
    if kind == "force":
        if "body" in ld:
            raise cl.child(ld, "body").error("a force acts at a point: give point: {body: B, joint: J} or "
                                             "{body: B, at: [x, y, z]} instead of body")
        return _force(sc, cl, ld, vector)
    if "point" in ld:
        raise cl.child(ld, "point").error("a torque acts on a body: give body: B instead of point")
    if "body" in ld:
        body = sc.bindex[expect_name(cl.child(ld, "body"), ld["body"], sc.blist, "body")]
    else:
        body = _output_body(sc, cl)
    return Load("torque", vector, body)


def _force(sc: Scope, cl: Context, ld: dict, vector) -> Load:
    if "point" not in ld:
        points = {(v.body, v.joint, None if v.at is None else tuple(v.at)) for v in sc.ee if v.kind == "point"}
        if len(points) != 1:
            raise cl.error("the end effector has no single point for the force to act at: give point: {body: B, "
                           "joint: J} or {body: B, at: [x, y, z]}")
        i = next(i for i, v in enumerate(sc.ee) if v.kind == "point")
        return Load("force", vector, sc.ee[i].body, variable=i)
    cp = cl.child(ld, "point")
    pd = expect_mapping(cp, ld["point"], "{body: B, joint: J} or {body: B, at: [x, y, z]}")
    expect_keys(cp, pd, ["body", "joint", "at"], ["body"])
    if ("at" in pd) == ("joint" in pd):
        raise cp.error("expected exactly one of 'at' or 'joint'")
    bname = expect_name(cp.child(pd, "body"), pd["body"], sc.blist, "body")
    body = sc.bindex[bname]
    if "at" in pd:
        at = frozen_array(expect_bounded(cp.child(pd, "at"), pd["at"], sc.ls, sc.units.length) * sc.ls)
        return Load("force", vector, body, at=at)
    jn = expect_name(cp.child(pd, "joint"), pd["joint"], sc.jindex, "joint")
    j = sc.joints[sc.jindex[jn]]
    if body not in (j.body_a, j.body_b):
        raise cp.child(pd, "joint").error(f"joint {jn!r} does not touch body {bname!r}")
    return Load("force", vector, body, joint=sc.jindex[jn])


def _output_body(sc: Scope, cl: Context) -> int:
    """The one moving body the end-effector variables measure (a rotation's body, a joint angle's B)."""
    bodies = set()
    for v in sc.ee:
        if v.kind == "angle":
            j = sc.joints[v.joint]
            bodies.add(j.body_b if j.body_b != GROUND else j.body_a)
        else:
            bodies.add(v.body)
    if len(bodies) != 1:
        raise cl.error("the end effector names no single body for the torque to act on: give body: B")
    return bodies.pop()
