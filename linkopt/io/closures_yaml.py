"""The loop-closure file beside a URDF, in the extended-URDF convention for parallel robots.

The convention (Gepetto's example-parallel-robots and toolbox-parallel-robots, read with Pinocchio):
a YAML mapping beside ``robot.urdf``, usually ``robot.yaml``::

    closed_loop: [[frameA1, frameB1], [frameA2, frameB2]]   # frames that coincide at rest
    type: ['6d', '3d']                                      # per loop: a weld, or a point contact
    name_mot: [mot1, mot2]                                  # the actuated joints, in order
    joint_name: [spherical_free1]                           # optional: URDF joints whose type changes
    joint_type: [SPHERICAL]                                 #   SPHERICAL, UJOINT_XY (CARDAN), ..., FIXED

Frames are link or joint names of the URDF. A loop without a type is ``6d`` (what Pinocchio's
loader assumes); types are case-insensitive (``3D``). ``name_mot`` may be a single string (the
convention's first files); `linkopt.io.urdf_import` reads an entry that names no joint as the
joints whose name contains it, as the convention's loader does. Every other key is kept out and listed in a
note. `read_closures` checks the shapes and returns a `ClosureSpec` whose entries carry their
lines, so that a name the URDF lacks is reported at its line.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from ..errors import MechanismError
from .imported import JOINT_TYPES
from .messages import describe
from .yaml_source import read_text_file, read_yaml

__all__ = ["ClosureSpec", "Named", "read_closures", "find_closures_file", "CLOSURE_KEYS"]

CLOSURE_KEYS = ("closed_loop", "type", "name_mot", "joint_name", "joint_type")


def _kinds(source: str) -> tuple[str, ...]:
    """The kinds of ``source`` a joint type imports (`JointSpec.imports`), in registration order."""
    return tuple(k for s, k in JOINT_TYPES if s == source and JOINT_TYPES[s, k] is not None)


@dataclass(frozen=True)
class Named:
    """A name read from the file, with its line."""

    name: str
    line: int | None


@dataclass
class ClosureSpec:
    """The closure file's contents (module docstring)."""

    file: str
    loops: list[tuple[Named, Named, str]] = field(default_factory=list)  # frame A, frame B, "3d" | "6d"
    motors: list[Named] | None = None
    joint_types: list[tuple[Named, str]] = field(default_factory=list)
    ignored: list[str] = field(default_factory=list)
    defaulted: int = 0  # loops that had no type (6d)

    def error(self, message: str, line: int | None) -> MechanismError:
        return MechanismError(message, file=self.file, line=line)


def find_closures_file(urdf: str | os.PathLike) -> str | None:
    """The closure file beside ``urdf``: ``NAME.yaml`` (or ``.yml``) for ``NAME.urdf``, else ``robot.yaml``
    in the same folder; None if there is none."""
    base, _ = os.path.splitext(str(urdf))
    folder = os.path.dirname(str(urdf))
    for cand in (base + ".yaml", base + ".yml", os.path.join(folder, "robot.yaml")):
        if os.path.isfile(cand):
            return cand
    return None


def _names(spec: ClosureSpec, doc, key: str) -> list[Named]:
    v = doc[key]
    line = doc.key_lines.get(key)
    if v is None:
        return []
    if isinstance(v, str) and key == "name_mot":  # name_mot: mot (the joints named ...mot...)
        return [Named(v, line)] if v else []
    if not isinstance(v, list):
        raise spec.error(f"{key}: expected a list of names, got {describe(v)}", line)
    out = []
    for i, x in enumerate(v):
        ln = getattr(v, "item_lines", [line] * len(v))[i]
        if not isinstance(x, str) or not x:
            raise spec.error(f"{key}[{i}]: expected a name, got {describe(x)}", ln)
        out.append(Named(x, ln))
    return out


def _loops(spec: ClosureSpec, doc) -> None:
    pairs = doc.get("closed_loop") or []
    line = doc.key_lines.get("closed_loop")
    if not isinstance(pairs, list):
        raise spec.error(f"closed_loop: expected a list of frame pairs [[A, B], ...], got {describe(pairs)}", line)
    types = doc.get("type") or []
    if not isinstance(types, list):
        raise spec.error(f"type: expected a list of '3d' or '6d', got {describe(types)}", doc.key_lines.get("type"))
    for i, pair in enumerate(pairs):
        ln = getattr(pairs, "item_lines", [line] * len(pairs))[i]
        if not isinstance(pair, list) or len(pair) != 2 or not all(isinstance(x, str) and x for x in pair):
            raise spec.error(f"closed_loop[{i}]: expected two frame names [A, B], got {describe(pair)}", ln)
        if i < len(types):
            t = types[i]
            tl = getattr(types, "item_lines", [ln] * len(types))[i]
            if not isinstance(t, str) or t.lower() not in _kinds("closure"):
                raise spec.error(f"type[{i}]: expected '3d' (a point contact) or '6d' (a weld), got {describe(t)}", tl)
            kind = t.lower()
        else:
            kind, spec.defaulted = "6d", spec.defaulted + 1
        spec.loops.append((Named(pair[0], ln), Named(pair[1], ln), kind))


def read_closures(path: str | os.PathLike) -> ClosureSpec:
    """Read and check a closure file (module docstring)."""
    file = str(path)
    try:
        text = read_text_file(path, "the closure file")
    except FileNotFoundError:
        raise MechanismError("no such file", file=file) from None
    except (OSError, UnicodeDecodeError) as e:
        raise MechanismError(f"cannot read the file: {e}", file=file) from None
    doc = read_yaml(text, file)
    spec = ClosureSpec(file)
    if doc is None:
        return spec
    if not isinstance(doc, dict):
        raise spec.error(f"expected a mapping with closed_loop, type and name_mot, got {describe(doc)}",
                         getattr(doc, "line", None))
    spec.ignored = [str(k) for k in doc if k not in CLOSURE_KEYS]
    _loops(spec, doc)
    if "name_mot" in doc:
        spec.motors = _names(spec, doc, "name_mot")
    if "joint_name" in doc:
        names = _names(spec, doc, "joint_name")
        types = _names(spec, doc, "joint_type") if "joint_type" in doc else []
        if len(types) != len(names):
            raise spec.error(f"joint_type: expected one type per joint_name ({len(names)}), got {len(types)}",
                             doc.key_lines.get("joint_type", doc.key_lines.get("joint_name")))
        for n, t in zip(names, types):
            known = _kinds("closure-yaml")
            if t.name.upper() not in known:
                raise spec.error(f"joint_type: expected one of {', '.join(known)} for joint {n.name!r}, "
                                 f"got {t.name!r}", t.line)
            spec.joint_types.append((n, t.name.upper()))
    return spec
