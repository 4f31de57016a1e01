"""Reading and writing mechanism files and run configurations (YAML).

The only module that imports yaml. `load_mechanism` checks every rule of the
format contract (``shared/spec/mechanism-format.md``) and raises a single
`MechanismError` naming the file, the YAML path (``joints.knee_a.axis``), the
line and what was expected. Values are converted to SI on the way in;
`dump_mechanism` converts back to the file's units.
"""

from __future__ import annotations

import difflib
import math
import os
from pathlib import Path
from typing import Any, Iterable

import numpy as np
import yaml

from ..errors import MechanismError
from ..model.mechanism import (
    ANGLE_UNITS,
    GROUND,
    JOINT_TYPES,
    LENGTH_UNITS,
    DesignParameter,
    EndEffectorVar,
    Joint,
    Mechanism,
    Motor,
    Move,
    Units,
    _frozen,
)
from .config import DEFAULT_CONFIG, merge_config

__all__ = [
    "load_mechanism",
    "parse_mechanism",
    "dump_mechanism",
    "load_config",
    "resolve_config",
]


# --------------------------------------------------------------------------- YAML with lines
class _Map(dict):
    line: int = 0
    key_lines: dict


class _Seq(list):
    line: int = 0
    item_lines: list


class _Loader(yaml.SafeLoader):
    """SafeLoader that records line numbers and rejects duplicate keys.

    ``path`` is the YAML path of the node being built, for error messages.
    """

    def __init__(self, stream, file: str):
        super().__init__(stream)
        self.name = file
        self.path: list = []

    def error(self, message: str, node: yaml.Node, sub=None) -> MechanismError:
        path = ""
        for k in self.path + ([] if sub is None else [sub]):
            path = _join(path, k)
        return MechanismError(message, file=self.name, path=path, line=node.start_mark.line + 1)

    def construct_child(self, key, node: yaml.Node):
        self.path.append(key)
        try:
            return self.construct_object(node, deep=True)
        finally:
            self.path.pop()


def _construct_mapping(loader: _Loader, node: yaml.MappingNode):
    out = _Map()
    out.line = node.start_mark.line + 1
    out.key_lines = {}
    loader.flatten_mapping(node)
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, (str, int, float, bool)):
            raise loader.error(f"mapping keys must be plain names, got {_describe(key)}", key_node)
        if key in out:
            raise loader.error(f"duplicate key {key!r} (first given on line {out.key_lines[key]})", key_node,
                               str(key))
        out.key_lines[key] = key_node.start_mark.line + 1
        out[key] = loader.construct_child(str(key), value_node)
    return out


def _construct_sequence(loader: _Loader, node: yaml.SequenceNode):
    out = _Seq(loader.construct_child(i, c) for i, c in enumerate(node.value))
    out.line = node.start_mark.line + 1
    out.item_lines = [c.start_mark.line + 1 for c in node.value]
    return out


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def _read_yaml(text: str, file: str):
    loader = _Loader(text, file)
    try:
        return loader.get_single_data()
    except MechanismError:
        raise
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        raise MechanismError(
            f"not valid YAML: {e.problem or e.context}", file=file, line=(mark.line + 1) if mark else None
        ) from None
    except yaml.YAMLError as e:
        raise MechanismError(f"not valid YAML: {e}", file=file) from None
    except RecursionError:
        raise MechanismError("not valid YAML: nested too deeply", file=file) from None
    except ValueError as e:  # a scalar YAML cannot convert, e.g. the date 2021-02-30
        raise MechanismError(f"not valid YAML: {e}", file=file) from None
    finally:
        loader.dispose()


# --------------------------------------------------------------------------- checking helpers
class _Ctx:
    """Where we are: file, YAML path, and the nearest known line."""

    def __init__(self, file: str, path: str = "", line: int | None = None):
        self.file, self.path, self.line = file, path, line

    def error(self, message: str, sub: str | None = None, line: int | None = None) -> MechanismError:
        path = self.path if sub is None else self.join(sub)
        return MechanismError(message, file=self.file, path=path, line=line or self.line)

    def join(self, sub) -> str:
        return _join(self.path, sub)

    def child(self, container, key) -> "_Ctx":
        line = self.line
        if isinstance(container, _Map) and key in container.key_lines:
            line = container.key_lines[key]
        elif isinstance(container, _Seq) and isinstance(key, int) and key < len(container.item_lines):
            line = container.item_lines[key]
        return _Ctx(self.file, self.join(str(key) if isinstance(container, dict) else key), line)


def _join(path: str, sub) -> str:
    """``path`` extended by a mapping key (``a.b``) or a list index (``a[1]``)."""
    if isinstance(sub, int) and not isinstance(sub, bool):
        return f"{path}[{sub}]"
    return f"{path}.{sub}" if path else str(sub)


def _describe(v) -> str:
    if isinstance(v, dict):
        return "a mapping"
    if isinstance(v, list):
        return f"a list of {len(v)}" if v else "an empty list"
    if v is None:
        return "nothing"
    if isinstance(v, int) and not isinstance(v, bool) and abs(v) >= 10**30:
        return "a number too large to use"
    r = repr(v)
    return r if len(r) <= 60 else r[:57] + "..."


def _suggest(word, options: Iterable) -> str | None:
    """The option ``word`` was probably meant to be, if any."""
    word, options = str(word), [str(o) for o in options]
    for o in options:  # swapped letters or another case: the likeliest slip
        if sorted(o.lower()) == sorted(word.lower()):
            return o
    hint = difflib.get_close_matches(word, options, n=1, cutoff=0.6)
    return hint[0] if hint else None


def _unknown(what: str, v, options: Iterable) -> str:
    """``unknown key 'axsi'; did you mean 'axis'?`` (or the list of options)."""
    options = [str(o) for o in options]
    hint = _suggest(v, options)
    msg = f"unknown {what} {v!r}"
    if hint:
        return msg + f"; did you mean {hint!r}?"
    return msg + (f"; expected one of: {', '.join(options)}" if options else "")


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _mapping(ctx: _Ctx, v, what="a mapping") -> dict:
    if not isinstance(v, dict):
        raise ctx.error(f"expected {what}, got {_describe(v)}")
    return v


def _keys(ctx: _Ctx, m: dict, allowed: Iterable[str], required: Iterable[str] = ()):
    allowed = list(allowed)
    for k in m:
        if k not in allowed:
            raise ctx.child(m, k).error(_unknown("key", k, allowed))
    for k in required:
        if k not in m:
            raise ctx.error(f"missing required key {k!r}")


def _number(ctx: _Ctx, v, what="a number") -> float:
    try:
        ok = not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(float(v))
    except OverflowError:  # an integer too large for a float
        ok = False
    if not ok:
        raise ctx.error(f"expected {what}, got {_describe(v)}")
    return float(v)


def _positive(ctx: _Ctx, v, what="a positive number") -> float:
    x = _number(ctx, v, what)
    if x <= 0:
        raise ctx.error(f"expected {what}, got {_describe(v)}")
    return x


def _vector(ctx: _Ctx, v, n=3, what=None) -> np.ndarray:
    if what is None:
        what = "a list of 3 numbers [x, y, z]" if n == 3 else f"a list of {n} numbers"
    if not isinstance(v, list) or len(v) != n:
        raise ctx.error(f"expected {what}, got {_describe(v)}")
    return np.array([_number(ctx.child(v, i), x) for i, x in enumerate(v)])


def _range(ctx: _Ctx, v, what="[lo, hi]") -> tuple[float, float]:
    lo, hi = _vector(ctx, v, 2, f"a range {what}")
    if not lo < hi:
        raise ctx.error(f"expected lo < hi, got [{lo:g}, {hi:g}]")
    return lo, hi


def _name(ctx: _Ctx, v, known: Iterable[str], what: str) -> str:
    known = list(known)
    if not isinstance(v, str) or v not in known:
        raise ctx.error(_unknown(what, v, known))
    return v


def _axis(ctx: _Ctx, v) -> np.ndarray:
    a = _vector(ctx, v, 3, "an axis [x, y, z]")
    n = float(np.linalg.norm(a))
    if n < 1e-12:
        raise ctx.error("expected a nonzero axis vector, got [0, 0, 0]")
    return a / n


# --------------------------------------------------------------------------- the mechanism
_TOP = ["linkopt", "name", "description", "units", "bodies", "ground", "joints", "end_effector", "design",
        "singularity", "config"]
_JOINT_KEYS = {
    "revolute": ["type", "bodies", "at", "axis", "motor"],
    "prismatic": ["type", "bodies", "at", "axis", "motor"],
    "cylindrical": ["type", "bodies", "at", "axis"],
    "universal": ["type", "bodies", "at", "axes"],
    "spherical": ["type", "bodies", "at", "axes"],
    "fixed": ["type", "bodies", "at"],
}
_FIELDS = ["at.x", "at.y", "at.z", "axis.rx", "axis.ry", "axis.rz"]


def load_mechanism(path: str | os.PathLike, *, check_rank: bool = True) -> Mechanism:
    """Load and check a mechanism file; raises `MechanismError` on any bad input."""
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MechanismError("no such file", file=file) from None
    except (OSError, UnicodeDecodeError) as e:
        raise MechanismError(f"cannot read the file: {e}", file=file) from None
    return parse_mechanism(text, file, check_rank=check_rank)


def parse_mechanism(text: str, file: str = "<string>", *, check_rank: bool = True) -> Mechanism:
    """Parse mechanism YAML text (see `load_mechanism`)."""
    doc = _read_yaml(text, file)
    root = _Ctx(file, "", getattr(doc, "line", 1))
    doc = _mapping(root, doc, "a mapping at the top level (linkopt: 1, name: ..., bodies: ..., joints: ...)")
    _keys(root, doc, _TOP, ["linkopt", "name", "bodies", "ground", "joints", "end_effector"])
    c = root.child(doc, "linkopt")
    if doc["linkopt"] != 1 or isinstance(doc["linkopt"], bool):
        raise c.error(f"expected format version 1, got {_describe(doc['linkopt'])}")
    name = doc["name"]
    if not isinstance(name, str) or not name:
        raise root.child(doc, "name").error(f"expected a non-empty name, got {_describe(name)}")
    description = doc.get("description") or ""
    if not isinstance(description, str):
        raise root.child(doc, "description").error(f"expected text, got {_describe(description)}")

    # units
    units = Units()
    if "units" in doc:
        cu = root.child(doc, "units")
        um = _mapping(cu, doc["units"], "a mapping {length: mm, angle: deg}")
        _keys(cu, um, ["length", "angle"])
        length = um.get("length", "mm")
        angle = um.get("angle", "deg")
        if not isinstance(length, str) or length not in LENGTH_UNITS:
            raise cu.child(um, "length").error(f"expected a length unit m, cm or mm, got {_describe(length)}")
        if not isinstance(angle, str) or angle not in ANGLE_UNITS:
            raise cu.child(um, "angle").error(f"expected an angle unit deg or rad, got {_describe(angle)}")
        units = Units(length, angle)
    ls, an = units.length_scale, units.angle_scale

    # bodies
    cb = root.child(doc, "bodies")
    blist = doc["bodies"]
    if not isinstance(blist, list) or not blist:
        raise cb.error(f"expected a list of body names, got {_describe(blist)}")
    seen: dict[str, int] = {}
    for i, b in enumerate(blist):
        ci = cb.child(blist, i)
        if not isinstance(b, str) or not b:
            raise ci.error(f"expected a body name, got {_describe(b)}")
        if b in seen:
            raise ci.error(f"duplicate body name {b!r} (also bodies[{seen[b]}])")
        seen[b] = i
    ground = _name(root.child(doc, "ground"), doc["ground"], blist, "body")
    moving = [b for b in blist if b != ground]
    bindex = {b: i for i, b in enumerate(moving)}
    bindex[ground] = GROUND

    # joints
    cj = root.child(doc, "joints")
    jdoc = _mapping(cj, doc["joints"], "a mapping of joint names to joints")
    if not jdoc:
        raise cj.error("expected at least one joint")
    joints: list[Joint] = []
    motors: list[Motor] = []
    jindex: dict[str, int] = {}
    for jname, jd in jdoc.items():
        cjj = cj.child(jdoc, jname)
        if not isinstance(jname, str):
            raise cjj.error(f"expected a joint name (text), got {_describe(jname)}")
        jd = _mapping(cjj, jd, "a joint mapping {type: ..., bodies: [A, B], at: [x, y, z], ...}")
        if "type" not in jd:
            raise cjj.error(f"missing required key 'type' (one of {', '.join(JOINT_TYPES)})")
        jtype = jd["type"]
        if jtype not in JOINT_TYPES:
            raise cjj.child(jd, "type").error(_unknown("joint type", jtype, JOINT_TYPES))
        required = ["type", "bodies", "at"] + (["axis"] if jtype in ("revolute", "prismatic", "cylindrical") else [])
        required += ["axes"] if jtype == "universal" else []
        if "motor" in jd and jtype not in ("revolute", "prismatic"):
            raise cjj.child(jd, "motor").error(
                f"a motor can only be a revolute or prismatic joint, not {jtype}")
        _keys(cjj, jd, _JOINT_KEYS[jtype], required)
        cbod = cjj.child(jd, "bodies")
        jb = jd["bodies"]
        if not isinstance(jb, list) or len(jb) != 2:
            raise cbod.error(f"expected two bodies [A, B], got {_describe(jb)}")
        A = _name(cbod.child(jb, 0), jb[0], blist, "body")
        B = _name(cbod.child(jb, 1), jb[1], blist, "body")
        if A == B:
            raise cbod.child(jb, 1).error(f"a joint must connect two distinct bodies; both are {A!r}")
        at = _vector(cjj.child(jd, "at"), jd["at"]) * ls
        if jtype in ("revolute", "prismatic", "cylindrical"):
            axes = _axis(cjj.child(jd, "axis"), jd["axis"])[None, :]
        elif jtype == "universal":
            ca = cjj.child(jd, "axes")
            av = jd["axes"]
            if not isinstance(av, list) or len(av) != 2:
                raise ca.error(f"expected two axes [a0, a1], got {_describe(av)}")
            a0, a1 = (_axis(ca.child(av, i), av[i]) for i in range(2))
            if abs(float(a0 @ a1)) > 1e-6:
                ang = math.degrees(math.acos(max(-1.0, min(1.0, float(a0 @ a1)))))
                raise ca.error(f"universal axes must be perpendicular; they are {ang:.6g} degrees apart")
            a1 = a1 - (a1 @ a0) * a0
            axes = np.array([a0, a1 / np.linalg.norm(a1)])
        elif jtype == "spherical":
            if "axes" in jd:
                ca = cjj.child(jd, "axes")
                av = jd["axes"]
                if not isinstance(av, list) or len(av) != 3:
                    raise ca.error(f"expected three axes [a0, a1, a2], got {_describe(av)}")
                ax = np.array([_axis(ca.child(av, i), av[i]) for i in range(3)])
                for i, k in ((0, 1), (0, 2), (1, 2)):
                    if abs(float(ax[i] @ ax[k])) > 1e-6:
                        ang = math.degrees(math.acos(max(-1.0, min(1.0, float(ax[i] @ ax[k])))))
                        raise ca.error(f"spherical axes must be orthonormal; axes {i} and {k} are "
                                       f"{ang:.6g} degrees apart")
                # re-orthonormalize exactly, keeping a0 and the handedness
                q, r = np.linalg.qr(ax.T)
                axes = (q * np.sign(np.diag(r))).T
            else:
                axes = np.eye(3)
        else:
            axes = np.zeros((0, 3))
        ji = len(joints)
        jindex[jname] = ji
        joints.append(Joint(jname, jtype, bindex[A], bindex[B], _frozen(at), _frozen(axes)))
        if "motor" in jd:
            cm = cjj.child(jd, "motor")
            md = jd["motor"]
            if md is None:
                md = {}
            md = _mapping(cm, md, "a mapping {} or {range: [lo, hi]}")
            _keys(cm, md, ["range"])
            kind = "angle" if jtype == "revolute" else "displacement"
            rng = None
            if "range" in md:
                lo, hi = _range(cm.child(md, "range"), md["range"])
                s = an if kind == "angle" else ls
                rng = (lo * s, hi * s)
            motors.append(Motor(jname, ji, kind, rng))

    # connectivity: every body reaches the ground through joints
    adj: dict[int, set[int]] = {i: set() for i in bindex.values()}
    for j in joints:
        adj[j.body_a].add(j.body_b)
        adj[j.body_b].add(j.body_a)
    reach, todo = {GROUND}, [GROUND]
    while todo:
        for nb_ in adj[todo.pop()]:
            if nb_ not in reach:
                reach.add(nb_)
                todo.append(nb_)
    for b in moving:
        if bindex[b] not in reach:
            raise cb.child(blist, blist.index(b)).error(
                f"body {b!r} is not connected to the ground {ground!r} by any chain of joints")
    if not moving:
        raise cb.error("expected at least one moving body besides the ground")

    # end effector
    ce = root.child(doc, "end_effector")
    edoc = _mapping(ce, doc["end_effector"], "a mapping of end-effector variable names to variables")
    ee: list[EndEffectorVar] = []
    for vname, vd in edoc.items():
        cv = ce.child(edoc, vname)
        if not isinstance(vname, str):
            raise cv.error(f"expected a variable name (text), got {_describe(vname)}")
        vd = _mapping(cv, vd, "a variable {point: ..., coordinate: x, range: [lo, hi]} or {joint: J, range: ...}")
        if "point" in vd:
            _keys(cv, vd, ["point", "coordinate", "range"], ["point", "coordinate", "range"])
            cp = cv.child(vd, "point")
            pd = _mapping(cp, vd["point"], "{body: B, at: [x, y, z]} or {body: B, joint: J}")
            _keys(cp, pd, ["body", "at", "joint"], ["body"])
            body = _name(cp.child(pd, "body"), pd["body"], blist, "body")
            if ("at" in pd) == ("joint" in pd):
                raise cp.error("expected exactly one of 'at' or 'joint'")
            coord = vd["coordinate"]
            if coord not in ("x", "y", "z"):
                raise cv.child(vd, "coordinate").error(f"expected x, y or z, got {_describe(coord)}")
            lo, hi = _range(cv.child(vd, "range"), vd["range"])
            if "at" in pd:
                at = _frozen(_vector(cp.child(pd, "at"), pd["at"]) * ls)
                var = EndEffectorVar(vname, "point", (lo * ls, hi * ls), body=bindex[body], at=at,
                                     coordinate="xyz".index(coord), is_length=True)
            else:
                jn = _name(cp.child(pd, "joint"), pd["joint"], jindex, "joint")
                jj = joints[jindex[jn]]
                if bindex[body] not in (jj.body_a, jj.body_b):
                    raise cp.child(pd, "joint").error(
                        f"joint {jn!r} does not touch body {body!r} (it connects "
                        f"{jdoc[jn]['bodies'][0]!r} and {jdoc[jn]['bodies'][1]!r})")
                var = EndEffectorVar(vname, "point", (lo * ls, hi * ls), body=bindex[body], joint=jindex[jn],
                                     coordinate="xyz".index(coord), is_length=True)
            if bindex[body] == GROUND:
                raise cp.child(pd, "body").error(
                    "an end-effector point on the ground never moves; expected a moving body")
        elif "joint" in vd:
            _keys(cv, vd, ["joint", "angle", "range"], ["joint", "range"])
            jn = _name(cv.child(vd, "joint"), vd["joint"], jindex, "joint")
            jj = joints[jindex[jn]]
            n_angles = {"revolute": 1, "prismatic": 1, "cylindrical": 2, "universal": 2, "spherical": 3}.get(jj.type, 0)
            if n_angles == 0:
                raise cv.child(vd, "joint").error(f"a {jj.type} joint has no angle to use as a variable")
            ang = vd.get("angle", 0)
            if isinstance(ang, bool) or ang not in range(n_angles):
                raise cv.child(vd, "angle").error(
                    f"a {jj.type} joint has angle{'s' if n_angles > 1 else ''} "
                    f"{', '.join(map(str, range(n_angles)))}; got {_describe(ang)}")
            is_len = jj.type == "prismatic" or (jj.type == "cylindrical" and ang == 0)
            lo, hi = _range(cv.child(vd, "range"), vd["range"])
            s = ls if is_len else an
            ee.append(EndEffectorVar(vname, "angle", (lo * s, hi * s), joint=jindex[jn], angle=int(ang),
                                     is_length=is_len))
            continue
        else:
            raise cv.error("expected 'point' (a point coordinate) or 'joint' (a joint angle)")
        ee.append(var)
    if len(ee) != len(motors):
        raise ce.error(f"there must be as many end-effector variables as motors: {_count(len(ee), 'variable')}, "
                       f"{_count(len(motors), 'motor')} ({', '.join(m.name for m in motors) or 'none'})")
    eindex = {v.name: i for i, v in enumerate(ee)}

    # design parameters
    design: list[DesignParameter] = []
    if doc.get("design") is not None:
        cd = root.child(doc, "design")
        ddoc = _mapping(cd, doc["design"], "a mapping of design parameter names to parameters")
        for pname, pd in ddoc.items():
            cpp = cd.child(ddoc, pname)
            if not isinstance(pname, str):
                raise cpp.error(f"expected a parameter name (text), got {_describe(pname)}")
            pd = _mapping(cpp, pd, "{value: v, bounds: [lo, hi], moves: [...]}")
            _keys(cpp, pd, ["value", "bounds", "moves"], ["bounds", "moves"])
            value = _number(cpp.child(pd, "value"), pd.get("value", 0.0))
            cbd = cpp.child(pd, "bounds")
            lo, hi = _range(cbd, pd["bounds"])
            if not lo <= value <= hi:
                raise cbd.error(f"bounds [{lo:g}, {hi:g}] must contain the value {value:g}")
            cmv = cpp.child(pd, "moves")
            mv = pd["moves"]
            if not isinstance(mv, list) or not mv:
                raise cmv.error(f"expected a non-empty list of moves, got {_describe(mv)}")
            moves = []
            for k, md in enumerate(mv):
                ck = cmv.child(mv, k)
                md = _mapping(ck, md, "{joint: J, field: at.x, scale: 1} or {point: NAME, field: at.x}")
                _keys(ck, md, ["joint", "point", "field", "scale"], ["field"])
                if ("joint" in md) == ("point" in md):
                    raise ck.error("expected exactly one of 'joint' or 'point'")
                fld = md["field"]
                scale = _number(ck.child(md, "scale"), md.get("scale", 1.0))
                if "joint" in md:
                    jn = _name(ck.child(md, "joint"), md["joint"], jindex, "joint")
                    allowed = _FIELDS if joints[jindex[jn]].type != "fixed" else _FIELDS[:3]
                    if fld not in allowed:
                        raise ck.child(md, "field").error(
                            f"unknown field {fld!r} for joint {jn!r}; expected one of {', '.join(allowed)}")
                    moves.append(Move("joint", jn, jindex[jn], fld, scale))
                else:
                    pn = _name(ck.child(md, "point"), md["point"], eindex, "end-effector variable")
                    if ee[eindex[pn]].kind == "angle":
                        raise ck.child(md, "point").error(
                            f"end-effector variable {pn!r} is a joint angle, not a point; "
                            "expected a point given with 'at'")
                    if ee[eindex[pn]].at is None:
                        raise ck.child(md, "point").error(
                            f"end-effector variable {pn!r} is not a point given with 'at' "
                            "(a point given by a joint moves with that joint; move the joint instead)")
                    if fld not in _FIELDS[:3]:
                        raise ck.child(md, "field").error(
                            f"unknown field {fld!r} for a point; expected at.x, at.y or at.z")
                    moves.append(Move("point", pn, eindex[pn], fld, scale))
            design.append(DesignParameter(pname, value, (lo, hi), tuple(moves)))

    # singularity thresholds
    ref_given, ref, alpha = False, None, None
    if doc.get("singularity") is not None:
        cs = root.child(doc, "singularity")
        sd = _mapping(cs, doc["singularity"], "{reference_length: L, alpha_minus: a}")
        _keys(cs, sd, ["reference_length", "alpha_minus"])
        if "reference_length" in sd:
            ref = _positive(cs.child(sd, "reference_length"), sd["reference_length"], "a positive length") * ls
            ref_given = True
        if "alpha_minus" in sd:
            alpha = _positive(cs.child(sd, "alpha_minus"), sd["alpha_minus"])

    config = {}
    if doc.get("config") is not None:
        config = _check_config(root.child(doc, "config"), doc["config"])

    mech = Mechanism(
        name=name, bodies=tuple(moving), ground=ground, joints=tuple(joints), motors=tuple(motors),
        end_effector=tuple(ee), design=tuple(design), units=units, description=description.strip(),
        alpha_minus=alpha, config=config, source=file,
    )
    from dataclasses import replace

    mech = replace(mech, reference_length=ref if ref_given else mech.rest_diameter(), reference_length_given=ref_given)
    if check_rank:
        _check_determined(mech, root, doc)
    return mech


def _check_determined(mech: Mechanism, root: _Ctx, doc: dict) -> None:
    """The FK and BK Jacobians at rest must have full column rank.

    A rank deficit means free motions at rest: the error names how many, the
    bodies that take part, and points at the joint (or block) to change.
    """
    from ..kinematics import evaluate, layout, rest_state

    s0 = rest_state(mech)
    cj = root.child(doc, "joints")
    for kind, what in (("fk", "with the motors locked"), ("bk", "with the end effector held")):
        _, J = evaluate(layout(mech, kind), s0, None)
        m, n = J.shape
        sv, V = np.linalg.svd(J)[1:]
        sv_full = np.zeros(n)
        sv_full[: len(sv)] = sv
        tol = 1e-9 * max(1.0, float(sv_full[0]))
        free = int(np.sum(sv_full < tol))
        if free == 0:
            continue
        null = V[n - free:]  # the free motions, 6 columns per moving body
        share = np.sqrt((null.reshape(free, -1, 6) ** 2).sum(axis=(0, 2)))
        involved = [mech.bodies[i] for i in np.flatnonzero(share > 1e-6)]
        rows = f"{m} constraint rows for {n} unknowns, 6 per moving body"
        msg = (f"the mechanism is not determined at rest {what}: {_count(free, 'free motion')} "
               f"involving {', '.join(involved)} "
               f"({'too few constraints: ' + rows if m < n else rows + f', rank {n - free}'})")
        where = cj if kind == "fk" else root.child(doc, "end_effector")
        for b in involved:
            bi = mech.bodies.index(b)
            balls = [j.name for j in mech.joints if j.type == "spherical" and bi in (j.body_a, j.body_b)]
            if len(balls) >= 2:
                msg += (f". {b} has spherical joints at both ends ({', '.join(balls)}) and can spin about its "
                        "own axis: make one of them a universal joint")
                where = cj.child(doc["joints"], balls[-1])
                break
        else:
            if kind == "bk":
                msg += (". The rest pose is a backward singularity or the end-effector variables do not fix "
                        "the mechanism; choose end-effector variables that determine it, or a rest pose away "
                        "from the workspace boundary")
            else:
                msg += ("; add joints or change joint types so that locking the motors holds every body "
                        "(a spherical joint allows 3 rotations, a universal 2, a revolute 1)")
        raise where.error(msg)


# --------------------------------------------------------------------------- configuration
def _check_config(ctx: _Ctx, d, template=DEFAULT_CONFIG) -> dict:
    d = _mapping(ctx, d, "a configuration mapping")
    _keys(ctx, d, list(template))
    out = {}
    for k, v in d.items():
        c = ctx.child(d, k)
        t = template[k]
        if isinstance(t, dict):
            out[k] = _check_config(c, v, t)
        elif isinstance(t, list):
            out[k] = list(_vector(c, v, len(t), f"a list of {len(t)} numbers"))
        elif isinstance(t, bool):
            if not isinstance(v, bool):
                raise c.error(f"expected true or false, got {_describe(v)}")
            out[k] = v
        elif isinstance(t, int):
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise c.error(f"expected a whole number ≥ 0, got {_describe(v)}")
            out[k] = v
        else:
            out[k] = _number(c, v)
    return out


def load_config(path: str | os.PathLike | None) -> dict:
    """A run configuration file merged over the defaults (None: the defaults)."""
    if path is None:
        return merge_config(DEFAULT_CONFIG, None)
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise MechanismError(f"cannot read the configuration: {e.strerror or e}", file=file) from None
    except UnicodeDecodeError as e:
        raise MechanismError(f"cannot read the configuration: not UTF-8 text ({e.reason})", file=file) from None
    doc = _read_yaml(text, file)
    if doc is None:
        doc = {}
    return merge_config(DEFAULT_CONFIG, _check_config(_Ctx(file, "", 1), doc))


def resolve_config(mech: Mechanism, config_path=None, overrides: dict | None = None) -> dict:
    """Defaults ← config file ← the mechanism's ``config:`` ← ``overrides``."""
    cfg = load_config(config_path)
    cfg = merge_config(cfg, mech.config)
    return merge_config(cfg, overrides)


# --------------------------------------------------------------------------- writing
def _num(x: float) -> str:
    x = float(x)
    if x == 0:
        return "0"
    v = float(f"{x:.12g}")
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return repr(v)


def _flow(obj) -> str:
    if isinstance(obj, dict):
        return "{" + ", ".join(f"{k}: {_flow(v)}" for k, v in obj.items()) + "}"
    if isinstance(obj, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_flow(v) for v in obj) + "]"
    if isinstance(obj, (bool, np.bool_)):
        return "true" if obj else "false"
    if isinstance(obj, (int, float, np.floating, np.integer)):
        return _num(obj)
    return yaml.safe_dump(obj, default_flow_style=True, width=10**6).strip().removesuffix("...").strip()


def mechanism_document(mech: Mechanism) -> dict:
    """The mechanism as plain data in the file's units (format 1)."""
    ls, an = mech.units.length_scale, mech.units.angle_scale
    doc: dict[str, Any] = {"linkopt": 1, "name": mech.name}
    if mech.description:
        doc["description"] = mech.description
    doc["units"] = {"length": mech.units.length, "angle": mech.units.angle}
    bodies = [mech.ground] + list(mech.bodies)
    doc["bodies"] = bodies
    doc["ground"] = mech.ground
    motors = {m.joint: m for m in mech.motors}
    joints = {}
    for i, j in enumerate(mech.joints):
        d: dict[str, Any] = {"type": j.type, "bodies": [mech.body_name(j.body_a), mech.body_name(j.body_b)],
                             "at": [v / ls for v in j.at]}
        if j.type in ("revolute", "prismatic", "cylindrical"):
            d["axis"] = list(j.axis)
        elif j.type == "universal":
            d["axes"] = [list(a) for a in j.axes]
        elif j.type == "spherical" and not np.allclose(j.axes, np.eye(3), atol=1e-15):
            d["axes"] = [list(a) for a in j.axes]
        if i in motors:
            m = motors[i]
            s = an if m.kind == "angle" else ls
            d["motor"] = {} if m.range is None else {"range": [m.range[0] / s, m.range[1] / s]}
        joints[j.name] = d
    doc["joints"] = joints
    ee = {}
    for v in mech.end_effector:
        s = ls if v.is_length else an
        if v.kind == "point":
            pt = {"body": mech.body_name(v.body)}
            if v.at is not None:
                pt["at"] = [x / ls for x in v.at]
            else:
                pt["joint"] = mech.joints[v.joint].name
            ee[v.name] = {"point": pt, "coordinate": "xyz"[v.coordinate], "range": [v.range[0] / s, v.range[1] / s]}
        else:
            d = {"joint": mech.joints[v.joint].name}
            if mech.joints[v.joint].type in ("universal", "spherical", "cylindrical"):
                d["angle"] = v.angle
            d["range"] = [v.range[0] / s, v.range[1] / s]
            ee[v.name] = d
    doc["end_effector"] = ee
    if mech.design:
        design = {}
        for p in mech.design:
            moves = []
            for mv in p.moves:
                md = {mv.target: mv.name, "field": mv.field}
                if mv.scale != 1.0:
                    md["scale"] = mv.scale
                moves.append(md)
            design[p.name] = {"value": p.value, "bounds": list(p.bounds), "moves": moves}
        doc["design"] = design
    sing = {}
    if mech.reference_length_given:
        sing["reference_length"] = mech.reference_length / ls
    if mech.alpha_minus is not None:
        sing["alpha_minus"] = mech.alpha_minus
    if sing:
        doc["singularity"] = sing
    if mech.config:
        doc["config"] = dict(mech.config)
    return doc


def dump_mechanism(mech: Mechanism, header: str = "") -> str:
    """YAML text of ``mech`` in its file's units, loadable by `load_mechanism`.

    ``header`` lines are written as ``#`` comments at the top.
    """
    doc = mechanism_document(mech)
    lines = [f"# {h}" if h else "#" for h in header.splitlines()] if header else []
    for k, v in doc.items():
        if k == "description":
            lines.append("description: >")
            lines.extend("  " + ln for ln in _wrap_text(v))
        elif k in ("joints", "end_effector", "design"):
            lines.append(f"{k}:")
            for name, item in v.items():
                lines.append(f"  {name}: {_flow(item)}")
        elif k in ("config", "singularity", "units") and isinstance(v, dict):
            lines.append(f"{k}: {_flow(v)}")
        else:
            lines.append(f"{k}: {_flow(v)}")
    return "\n".join(lines) + "\n"


def _wrap_text(text: str, width: int = 78) -> list[str]:
    import textwrap

    return textwrap.wrap(" ".join(text.split()), width) or [""]
