"""Reading mechanism files (YAML): `load_mechanism`, `parse_mechanism`.

`load_mechanism` checks every rule of the format contract
(``shared/spec/mechanism-format.md``) and raises a single `MechanismError`
naming the file, the YAML path (``joints.knee_a.axis``), the line and what was
expected. Values are converted to SI on the way in; `linkopt.io.writer`
converts back to the file's units.

`parse_mechanism` is a pipeline, one step per top-level block in file order
(header, units, bodies, joints with their motors, end effector, design,
singularity, tolerance, geometry and clearance, load, config), then the rank check (`linkopt.io.determined`). The steps
share a `Scope` (`linkopt.io.scope`): what later blocks refer to.
"""

from __future__ import annotations

import os
from dataclasses import replace

from ..errors import MechanismError
from ..model import (
    GROUND,
    Mechanism,
    Tolerance,
    Units,
)
from .checks import (
    Context,
    expect_keys,
    expect_magnitude,
    expect_mapping,
    expect_name,
    expect_number,
    expect_positive,
)
from .config import check_config
from .design_block import parse_design
from .determined import check_determined
from .end_effector_block import parse_end_effector
from .geometry_block import parse_geometry, parse_load
from .joints_block import parse_joints
from .messages import count_noun, describe
from .scope import Scope
from .yaml_source import read_text_file, read_yaml

__all__ = [
    "load_mechanism",
    "parse_mechanism",
]

_TOP = ["linkopt", "name", "description", "units", "bodies", "ground", "joints", "end_effector", "design",
        "singularity", "tolerance", "geometry", "clearance", "load", "config"]
_TOP_REQUIRED = ["linkopt", "name", "bodies", "ground", "joints", "end_effector"]


def load_mechanism(path: str | os.PathLike, *, check_rank: bool = True) -> Mechanism:
    """Load and check a mechanism file; raises `MechanismError` on any bad input."""
    file = str(path)
    try:
        text = read_text_file(path)
    except FileNotFoundError:
        raise MechanismError("no such file", file=file) from None
    except (OSError, UnicodeDecodeError) as e:
        raise MechanismError(f"cannot read the file: {e}", file=file) from None
    return parse_mechanism(text, file, check_rank=check_rank)


def parse_mechanism(text: str, file: str = "<string>", *, check_rank: bool = True) -> Mechanism:
    """Parse mechanism YAML text (see `load_mechanism`)."""
    doc = read_yaml(text, file)
    root = Context(file, "", getattr(doc, "line", 1))
    doc = expect_mapping(root, doc, "a mapping at the top level (linkopt: 1, name: ..., bodies: ..., joints: ...)")
    if "motors" in doc or "motor" in doc:  # a common first guess: motors are declared on their joints
        key = "motors" if "motors" in doc else "motor"
        raise root.child(doc, key).error(
            f"unknown key {key!r}: a motor is declared on the joint it drives, e.g. joints: {{shoulder: {{type: "
            "revolute, ..., motor: {range: [-90, 90]}}} (revolute and prismatic joints)")
    expect_keys(root, doc, _TOP, _TOP_REQUIRED)
    name, description = _parse_header(root, doc)
    sc = _parse_bodies(root, doc, _parse_units(root, doc))
    parse_joints(sc)
    _check_connected(sc)
    parse_end_effector(sc)
    if len(sc.ee) != len(sc.motors):
        hint = ("; a motor is declared on the joint it drives: add motor: {range: [lo, hi]} to a revolute or "
                "prismatic joint (joints.NAME.motor)") if not sc.motors else ""
        raise root.child(doc, "end_effector").error(
            f"there must be as many end-effector variables as motors: {count_noun(len(sc.ee), 'variable')}, "
            f"{count_noun(len(sc.motors), 'motor')} ({', '.join(m.name for m in sc.motors) or 'none'}){hint}")
    design = parse_design(sc)
    ref, alpha = _parse_singularity(root, doc, sc.ls, sc.units.length)
    tolerance = _parse_tolerance(root, doc, sc.units)
    geometry, load = parse_geometry(sc), parse_load(sc)
    config = {}
    if doc.get("config") is not None:
        config = check_config(root.child(doc, "config"), doc["config"])
    mech = Mechanism(
        name=name, bodies=tuple(sc.moving), ground=sc.ground, joints=tuple(sc.joints), motors=tuple(sc.motors),
        end_effector=tuple(sc.ee), design=tuple(design), units=sc.units, description=description.strip(),
        alpha_minus=alpha, config=config, source=file, tolerance=tolerance, geometry=geometry, load=load,
    )
    ref_given = ref is not None
    mech = replace(mech, reference_length=ref if ref_given else mech.rest_diameter(), reference_length_given=ref_given)
    if check_rank:
        check_determined(mech, root, doc)
    return mech


def _parse_header(root: Context, doc: dict) -> tuple[str, str]:
    """The format version, ``name`` and ``description``: ``(name, description)``."""
    if doc["linkopt"] != 1 or isinstance(doc["linkopt"], bool):
        raise root.child(doc, "linkopt").error(f"expected format version 1, got {describe(doc['linkopt'])}")
    name = doc["name"]
    if not isinstance(name, str) or not name:
        raise root.child(doc, "name").error(f"expected a non-empty name, got {describe(name)}")
    description = doc.get("description") or ""
    if not isinstance(description, str):
        raise root.child(doc, "description").error(f"expected text, got {describe(description)}")
    return name, description


def _parse_units(root: Context, doc: dict) -> Units:
    if "units" not in doc:
        return Units()
    cu = root.child(doc, "units")
    um = expect_mapping(cu, doc["units"], "a mapping {length: mm, angle: deg}")
    expect_keys(cu, um, ["length", "angle"])
    length = um.get("length", "mm")
    angle = um.get("angle", "deg")
    if not isinstance(length, str) or length not in Units.LENGTHS:
        raise cu.child(um, "length").error(f"expected a length unit m, cm or mm, got {describe(length)}")
    if not isinstance(angle, str) or angle not in Units.ANGLES:
        raise cu.child(um, "angle").error(f"expected an angle unit deg or rad, got {describe(angle)}")
    return Units(length, angle)


def _parse_bodies(root: Context, doc: dict, units: Units) -> Scope:
    """The body names and the ground: the scope every later step works in."""
    cb = root.child(doc, "bodies")
    blist = doc["bodies"]
    if not isinstance(blist, list) or not blist:
        raise cb.error(f"expected a list of body names, got {describe(blist)}")
    seen: dict[str, int] = {}
    for i, b in enumerate(blist):
        ci = cb.child(blist, i)
        if not isinstance(b, str) or not b:
            raise ci.error(f"expected a body name, got {describe(b)}")
        if b in seen:
            raise ci.error(f"duplicate body name {b!r} (also bodies[{seen[b]}])")
        seen[b] = i
    ground = expect_name(root.child(doc, "ground"), doc["ground"], blist, "body")
    moving = [b for b in blist if b != ground]
    bindex = {b: i for i, b in enumerate(moving)}
    bindex[ground] = GROUND
    return Scope(root, doc, units, blist, ground, bindex)


def _check_connected(sc: Scope) -> None:
    """Every body reaches the ground through joints, and there is a moving body."""
    adj: dict[int, set[int]] = {i: set() for i in sc.bindex.values()}
    for j in sc.joints:
        adj[j.body_a].add(j.body_b)
        adj[j.body_b].add(j.body_a)
    reach, todo = {GROUND}, [GROUND]
    while todo:
        for nb_ in adj[todo.pop()]:
            if nb_ not in reach:
                reach.add(nb_)
                todo.append(nb_)
    cb = sc.root.child(sc.doc, "bodies")
    for b in sc.moving:
        if sc.bindex[b] not in reach:
            raise cb.child(sc.blist, sc.blist.index(b)).error(
                f"body {b!r} is not connected to the ground {sc.ground!r} by any chain of joints")
    if not sc.moving:
        raise cb.error("expected at least one moving body besides the ground")


def _parse_singularity(root: Context, doc: dict, ls: float, unit: str) -> tuple[float | None, float | None]:
    """The ``singularity`` block: ``(reference_length (m) or None, alpha_minus or None)``."""
    ref, alpha = None, None
    if doc.get("singularity") is not None:
        cs = root.child(doc, "singularity")
        sd = expect_mapping(cs, doc["singularity"], "{reference_length: L, alpha_minus: a}")
        expect_keys(cs, sd, ["reference_length", "alpha_minus"])
        if "reference_length" in sd:
            cr = cs.child(sd, "reference_length")
            ref = expect_magnitude(cr, expect_positive(cr, sd["reference_length"], "a positive length"), ls, unit) * ls
        if "alpha_minus" in sd:
            alpha = expect_positive(cs.child(sd, "alpha_minus"), sd["alpha_minus"])
    return ref, alpha


def _parse_tolerance(root: Context, doc: dict, units: Units) -> Tolerance | None:
    """The ``tolerance`` block ``{position: 0.25, axis: 0.5}`` (file units; either key may be left
    out, 0): a `Tolerance` in SI, or None without the block."""
    if doc.get("tolerance") is None:
        return None
    ct = root.child(doc, "tolerance")
    td = expect_mapping(ct, doc["tolerance"], "a mapping {position: 0.25, axis: 0.5} (length and angle units)")
    expect_keys(ct, td, ["position", "axis"])
    values = []
    for key, scale, unit, kind in (("position", units.length_scale, units.length, "length"),
                                   ("axis", units.angle_scale, units.angle, "angle")):
        c = ct.child(td, key)
        x = expect_number(c, td.get(key, 0), f"a non-negative {kind} ({unit})")
        if x < 0:
            raise c.error(f"expected a non-negative {kind} ({unit}): how far a built copy may be off, "
                          f"got {describe(td[key])}")
        values.append(expect_magnitude(c, x, scale, unit, kind) * scale)
    return Tolerance(*values)
