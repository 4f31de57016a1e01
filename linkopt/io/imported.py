"""What `linkopt import` reads from a robot description, before it is a mechanism file.

A reader (`linkopt.io.urdf_import`, `linkopt.io.mjcf_import`) turns its format into an
`ImportedModel`: rigid bodies (links or MuJoCo bodies joined by fixed joints merged into one),
joints between two bodies at their rest location in world coordinates (metres; unit axes), the
motors in order, the loop closures it made joints of, the named frames a user may pick as the end
effector, and notes on what it changed or left out. `to_mechanism` builds the `Mechanism` (the
file's units are mm and degrees); it is the one place that knows the model layer's constructors.

`JOINT_TYPES` maps each source's joint kinds to linkopt's joint types (None: refused): it reads
each registered joint type's `linkopt.model.JointSpec.imports`, so that a joint type is one entry.

Rest geometry is cleaned the same way for every source (`clean`): coordinates within 1e-9 L of
zero become zero and axis components within 2e-5 of zero become zero (then renormalized), so that
the rounding noise of a CAD export neither prints nor breaks the parallelism a planar loop needs
(`linkopt.model.is_planar_joint` allows 1e-9): 2.8e-17 m in a 17-digit Onshape export, and the
3.7e-6 of an axis turned by ``rpy="1.5708 0 1.5708"`` in one written to 6 digits (a 5-bar whose
axes are 4e-6 rad from parallel is rigid in space: its planar mobility is the design's).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from ..model import (
    GROUND,
    EndEffectorVar,
    Joint,
    JointLimit,
    Mechanism,
    Motor,
    Units,
    frozen_array,
    JOINT_SPECS,
)

__all__ = ["JOINT_TYPES", "REFUSED_KINDS", "ImportJoint", "Frame", "Closure", "ImportedModel", "to_mechanism", "clean",
           "EeChoice", "prune"]

#: the kinds a source may name that linkopt refuses (a floating base has no place in a linkage fixed to
#: its ground); every other kind is imported as the joint type whose `JointSpec.imports` lists it
REFUSED_KINDS = frozenset({("urdf", "floating"), ("urdf", "planar"), ("mjcf", "free")})


class _ImportTable(Mapping):
    """(source, kind) -> linkopt joint type, or None for a refused kind: read from the registered
    joint types' `JointSpec.imports` at each look-up (a type registered later is found); a kind
    neither registered nor refused is a KeyError."""

    def __getitem__(self, key: tuple[str, str]) -> str | None:
        for name, spec in JOINT_SPECS.items():
            if key in spec.imports:
                return name
        if key in REFUSED_KINDS:
            return None
        raise KeyError(key)

    def __iter__(self):
        seen = [k for spec in JOINT_SPECS.values() for k in spec.imports] + sorted(REFUSED_KINDS)
        return iter(dict.fromkeys(seen))

    def __len__(self) -> int:
        return sum(1 for _ in self)


#: (source, kind) -> linkopt joint type, or None for a kind linkopt refuses
JOINT_TYPES: Mapping[tuple[str, str], str | None] = _ImportTable()


@dataclass
class ImportJoint:
    """A joint of the import: ``b`` moves relative to ``a`` (body names); ``at`` (m) and unit ``axes``
    in world coordinates at rest; ``limits`` of a passive joint (SI); ``motor``: actuated, with
    ``motor_range`` (SI) or None; ``origin``: where it comes from (for messages and comments);
    ``closure``: index of the loop closure it makes (`ImportedModel.closures`), or None."""

    name: str
    type: str
    a: str
    b: str
    at: np.ndarray
    axes: np.ndarray
    limits: tuple = ()
    motor: bool = False
    motor_range: tuple | None = None
    origin: str = ""
    closure: int | None = None
    comment: str = ""  # what the importer changed about it (written beside it in the file)


@dataclass
class Frame:
    """A named frame a user may give as the end effector: on ``body``, its origin ``position`` (m) and
    ``rotation`` (3, 3) in world coordinates at rest; ``kind``: link, joint, site or body."""

    name: str
    body: str
    position: np.ndarray
    rotation: np.ndarray
    kind: str


@dataclass
class Closure:
    """A loop closure as the description gives it: the two frames, its kind (``3d``/``6d``, ``connect``/
    ``weld``), the distance between the frames' origins at rest (m) and the joint it became."""

    frames: tuple[str, str]
    kind: str
    gap: float
    joint: str
    origin: str = ""


@dataclass
class ImportedModel:
    """A robot description read by `import` (module docstring). Lengths in metres."""

    name: str
    source: str
    ground: str
    bodies: list[str]
    joints: list[ImportJoint]
    frames: dict[str, Frame]
    motor_order: list[str] = field(default_factory=list)  # motor joints, in the description's order
    closures: list[Closure] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # what was left out or changed, one line each
    format: str = ""  # "URDF" or "MJCF"

    def joint(self, name: str) -> ImportJoint:
        return next(j for j in self.joints if j.name == name)

    def size(self) -> float:
        """The rest diameter (m): the largest distance between two joint locations (1 if none)."""
        P = np.array([j.at for j in self.joints]).reshape(-1, 3)
        d = float(np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1)).max()) if len(P) > 1 else 0.0
        return d if d > 0 else 1.0


@dataclass(frozen=True)
class EeChoice:
    """An end-effector variable to build: ``kind`` point (``coordinate`` 0-2 of ``at`` on ``body``) or
    rotation (``angle`` 0 roll, 1 pitch, 2 yaw of ``body``)."""

    name: str
    kind: str
    body: str
    index: int
    at: tuple | None = None


def clean(model: ImportedModel) -> None:
    """Snap rounding noise out of the rest geometry (module docstring), in place."""
    L = model.size()
    for j in model.joints:
        j.at = np.where(np.abs(j.at) < 1e-9 * L, 0.0, j.at)
        if len(j.axes):
            ax = np.where(np.abs(j.axes) < 2e-5, 0.0, j.axes)
            j.axes = ax / np.linalg.norm(ax, axis=1, keepdims=True)
    for f in model.frames.values():
        f.position = np.where(np.abs(f.position) < 1e-9 * L, 0.0, f.position)


def prune(model: ImportedModel, keep: set[str]) -> None:
    """Leave out, in place, what does not carry the end effector (``keep``: its bodies): the linkages
    hanging from the ground apart from it (a biped's other leg: the connected parts of the body graph
    without the ground that hold no ``keep`` body), then, repeatedly, a body other than the ground
    and ``keep`` with a single joint, with that joint (a CAD export's loose actuator rod, a tool
    branch). What was removed is noted; a motor removed so is no longer one."""
    if not keep:
        return
    gone, motors = [], []

    def drop(joints_out, bodies_out):
        gone.extend(bodies_out)
        motors.extend(j.name for j in joints_out if j.motor)
        model.joints = [j for j in model.joints if j not in joints_out]
        model.bodies = [b for b in model.bodies if b not in bodies_out]

    reach, todo = set(keep), list(keep)  # the end effector's part, the ground not crossed
    while todo:
        b = todo.pop()
        for j in model.joints:
            if b in (j.a, j.b):
                o = j.b if b == j.a else j.a
                if o != model.ground and o not in reach:
                    reach.add(o)
                    todo.append(o)
    apart = [b for b in model.bodies if b != model.ground and b not in reach]
    drop([j for j in model.joints if j.a in apart or j.b in apart], apart)
    while True:
        degree: dict[str, int] = {}
        for j in model.joints:
            for b in {j.a, j.b}:
                degree[b] = degree.get(b, 0) + 1
        loose = [b for b, n in degree.items() if n == 1 and b != model.ground and b not in keep]
        if not loose:
            break
        drop([j for j in model.joints if loose[0] in (j.a, j.b)], [loose[0]])
    if gone:
        model.motor_order = [m for m in model.motor_order if m not in motors]
        names = {j.name for j in model.joints}
        model.closures = [c for c in model.closures if c.joint in names]
        model.notes.append(f"left out: {', '.join(gone)} (linkages and branches that do not carry the end effector: "
                           "hanging from the ground apart from it, or off it by one joint)" + (
                               f"; so {', '.join(motors)} {'is' if len(motors) == 1 else 'are'} no longer a motor "
                               "(it moved only them)" if motors else ""))


def _ordered(model: ImportedModel) -> list[ImportJoint]:
    """The joints in the description's order, the motors' slots holding them in `motor_order`
    (a file's motor order is the order of its motor joints)."""
    joints = list(model.joints)
    slots = [i for i, j in enumerate(joints) if j.motor]
    order = [n for n in model.motor_order if any(j.name == n and j.motor for j in joints)]
    order += [joints[i].name for i in slots if joints[i].name not in order]
    by_name = {j.name: j for j in joints}
    for i, name in zip(slots, order):
        joints[i] = by_name[name]
    return joints


def to_mechanism(model: ImportedModel, ee: tuple[EeChoice, ...] = (), ranges=None,
                 joints: list[ImportJoint] | None = None) -> Mechanism:
    """The `Mechanism` of ``model`` (mm, degrees), with end-effector variables ``ee`` (ranges SI,
    default ±1 of their unit around 0: a placeholder for analysis); ``joints`` replaces the model's."""
    moving = [b for b in model.bodies if b != model.ground]
    index = {b: i for i, b in enumerate(moving)}
    index[model.ground] = GROUND
    src = _ordered(model if joints is None else replace(model, joints=joints))
    out, motors = [], []
    for k, j in enumerate(src):
        spec = JOINT_SPECS[j.type]
        n_axes = spec.n_axes  # a type whose axes a file may omit (spherical) takes the world axes
        axes = np.eye(3)[:n_axes] if not spec.axes_required else np.asarray(j.axes, dtype=float)[:n_axes]
        limits = tuple(j.limits) if not j.motor else ()
        out.append(Joint(j.name, j.type, index[j.a], index[j.b], frozen_array(j.at),
                         frozen_array(axes.reshape(n_axes, 3)), limits))
        if j.motor:
            kind = JOINT_SPECS[j.type].motor_kind
            motors.append(Motor(j.name, k, kind, j.motor_range))
    variables = []
    for i, v in enumerate(ee):
        rng = tuple(ranges[i]) if ranges is not None else (-1.0, 1.0)
        if v.kind == "point":
            variables.append(EndEffectorVar(v.name, "point", rng, body=index[v.body], at=frozen_array(v.at),
                                            coordinate=v.index, is_length=True))
        else:
            variables.append(EndEffectorVar(v.name, "rotation", rng, body=index[v.body], angle=v.index))
    mech = Mechanism(name=model.name, bodies=tuple(moving), ground=model.ground, joints=tuple(out),
                     motors=tuple(motors), end_effector=tuple(variables), units=Units("mm", "deg"),
                     source=model.source)
    return replace(mech, reference_length=mech.rest_diameter())


def limit(angle: int, lo: float, hi: float, is_length: bool) -> JointLimit | None:
    """A passive joint's range as linkopt takes it (rest inside, an angle within ±π), None if empty."""
    if not is_length:
        lo, hi = max(lo, -np.pi), min(hi, np.pi)
    lo, hi = min(lo, 0.0), max(hi, 0.0)
    return JointLimit("range", angle, float(lo), float(hi), is_length) if hi - lo > 1e-12 else None
