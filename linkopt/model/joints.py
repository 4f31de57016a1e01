r"""Joint types: one `JointSpec` per type in the registry `JOINT_SPECS`.

Everything that depends on a joint's type is read from here: the loader (keys,
axes, motor, angles, movable fields, limits), the constraint builder (rows, angle
readings), the topology (which joints a spanning tree takes first), the exports
(its MuJoCo and URDF joints, how a cut one closes its loop), the drawings (planarity,
drawn axes, marker) and ``info``'s wording (what it allows). Adding a joint type means
one entry (`register_joint_type`); a type that is not registered is refused everywhere
(`joint_spec`).

Vectors of a joint are named by symbols (`joint_vector`): ``a`` its axis
(``axes[0]``), ``a0 a1 a2`` its axes, ``u w`` the basis perpendicular to ``a``
(``(u, w, a)`` right-handed, `perpendicular_basis`), ``n = a0 × a1``, ``x y z``
the world axes; a leading ``-`` negates.

Constraint rows (format spec, table "Joints"; see `linkopt.kinematics` for the
primitives): ``("coincide",)`` is P1 (3 rows), ``("dot", v, w)`` P2
``(R_A v)·(R_B w) − v·w``, ``("slide", u)`` P3 along ``u`` (target 0).

Angles of R = R_Aᵀ R_B (`AngleReading`): ``slide`` is the displacement along a
vector fixed in A (a length); ``atan2`` is ``sign · atan2((R_A vy)·(R_B wy), X)``
with ``X = (R_A vx)·(R_B wx)``, or ``X = √(X² + ((R_A vx2)·(R_B wx2))²)`` when six
vectors are given; ``sign = "handed"`` is +1 if ``a0 × a1 · a2 > 0`` else −1.

Limits (``limit_key``): ``range`` limits angle 0 (revolute: an angle, prismatic: a length),
``ranges`` each angle in order (universal: θ0, θ1; cylindrical: the slide, then the angle),
``cone`` the tilt τ of a spherical joint's third axis a2 (the ball joint's shank: turning about
a2 does not tilt it), τ = ∠(R_A a2, R_B a2) ∈ [0, π], read as (`cone_reading`)

    e = atan2((R_A a2)·(R_B a2), √(((R_A a0)·(R_B a2))² + ((R_A a1)·(R_B a2))²)),  τ = π/2 − e.   (C1)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .spatial import perpendicular_basis

if TYPE_CHECKING:
    from .mechanism import Joint

__all__ = [
    "AngleReading",
    "SimJoint",
    "JointSpec",
    "JOINT_SPECS",
    "joint_spec",
    "register_joint_type",
    "JOINT_ROWS",
    "JOINT_TYPES",
    "AT_FIELDS",
    "AXIS_FIELDS",
    "joint_vector",
    "joint_angle",
    "cone_reading",
    "LIMIT_KEYS",
    "is_planar_joint",
]

#: design fields that move a joint's (or a point's) location, and that rotate a joint's axes
AT_FIELDS = ("at.x", "at.y", "at.z")
AXIS_FIELDS = ("axis.rx", "axis.ry", "axis.rz")

_ROW_COUNTS = {"coincide": 3, "dot": 1, "slide": 1}
_WORLD = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class AngleReading:
    """How one angle (or displacement) of a joint is read (see module docstring)."""

    kind: str  # "atan2" | "slide"
    vectors: tuple[str, ...]  # slide: (u,); atan2: (vy, wy, vx, wx) or (vy, wy, vx, wx, vx2, wx2)
    sign: float | str = 1.0  # or "handed"

    @property
    def is_length(self) -> bool:
        return self.kind == "slide"


@dataclass(frozen=True)
class SimJoint:
    """One simulator joint of a linkopt joint: its ``kind`` (MJCF: ``hinge``, ``slide``, ``ball``; URDF:
    ``revolute``, ``prismatic``, ``continuous``, ``fixed``) and the symbol of its axis (`joint_vector`;
    None: none). The joint's own axes are negated where a tree runs from body B to A; world axes
    (``x y z``) are not."""

    kind: str
    axis: str | None = None


@dataclass(frozen=True)
class JointSpec:
    """One joint type.

    ``constraints``: its rows, in order (module docstring). ``axes_key``: the
    file key giving its axes (``axis``: one vector, ``axes``: a list, ``None``:
    none), ``n_axes`` the number of axes in the model and ``axes_required``
    whether the file must give them (else the world axes). ``motor``: whether it
    may carry a motor (which drives angle 0). ``angles``: its angles in order.
    ``planar``: when it keeps a drawing in the z plane: ``"normal"`` (axis ±z),
    ``"in_plane"`` (axis ⟂ z), ``"any"`` or ``"never"``. ``drawn_axes``: the axes
    drawn in 3-D views, ``"a"``/``"b"`` for the body each turns with (axis i).
    ``allows``: what it lets body B do relative to A, in words (``info``); ``rotations``,
    ``translations``: how many. ``tree_priority``: lower joins a spanning tree first (spherical
    last, so that they are the cut joints). ``marker``: (marker, colour, size) of its drawing.
    ``mjcf``: its MuJoCo joints (`SimJoint`), in order (``mjcf_cross``: the first on an
    intermediate body ``NAME_cross``); ``mjcf_closure``: how a cut one closes its loop
    (``"connect"`` at its centre, ``"2 connect"`` on its axis, ``"weld"``; None: its MuJoCo joints
    on a body ``NAME_closure`` welded to body B). ``urdf``: its URDF joints (through intermediate
    links); ``urdf_free``: the URDF kind its first joint takes without a motor range (a revolute
    without limits is ``continuous``), None: keep it. ``imports``: the (source, kind) pairs a
    reader of another format imports as this type (``("urdf", "continuous")``, ``("mjcf", "ball")``,
    a URDF loop closure's ``("closure", "3d")``, its YAML's ``("closure-yaml", "CARDAN")``;
    `linkopt.io.imported.JOINT_TYPES`).
    """

    name: str
    constraints: tuple[tuple[str, ...], ...]
    axes_key: str | None
    n_axes: int
    axes_required: bool
    motor: bool
    angles: tuple[AngleReading, ...]
    planar: str
    drawn_axes: tuple[str, ...]
    limit_key: str | None = None  # "range" | "ranges" | "cone" (module docstring) or None
    allows: str = ""
    rotations: int = 0
    translations: int = 0
    tree_priority: int = 1
    marker: tuple[str, str, int] = ("o", "k", 7)
    mjcf: tuple[SimJoint, ...] = ()
    mjcf_cross: bool = False
    mjcf_closure: str | None = None
    urdf: tuple[SimJoint, ...] = (SimJoint("fixed"),)
    urdf_free: str | None = None
    imports: tuple[tuple[str, str], ...] = ()

    @property
    def rows(self) -> int:
        """Number of constraint rows."""
        return sum(_ROW_COUNTS[c[0]] for c in self.constraints)

    @property
    def keys(self) -> tuple[str, ...]:
        """The keys a joint of this type may have in a file, in the order messages list them."""
        return ("type", "bodies", "at") + ((self.axes_key,) if self.axes_key else ()) + (
            ("motor",) if self.motor else ()) + ((self.limit_key,) if self.limit_key else ())

    @property
    def required(self) -> tuple[str, ...]:
        """The keys a joint of this type must have in a file."""
        return ("type", "bodies", "at") + ((self.axes_key,) if self.axes_required else ())

    @property
    def fields(self) -> tuple[str, ...]:
        """The design fields that may move it (its axes turn only if it has some)."""
        return AT_FIELDS + (AXIS_FIELDS if self.n_axes else ())

    @property
    def n_angles(self) -> int:
        return len(self.angles)

    @property
    def motor_kind(self) -> str | None:
        """``"angle"`` or ``"displacement"`` (what angle 0 measures) if it may carry a motor."""
        if not self.motor:
            return None
        return "displacement" if self.angles[0].is_length else "angle"

    def is_length(self, angle: int) -> bool:
        """Whether angle ``angle`` is a length (a displacement)."""
        return self.angles[angle].is_length

    @property
    def is_hinge(self) -> bool:
        """One rotation about one axis and nothing else (a revolute joint): what a loop's axes are judged by."""
        return self.rotations == 1 and self.translations == 0 and self.n_axes == 1


def _spec(name, constraints, axes_key, n_axes, angles, planar, drawn_axes, *, axes_required=True, motor=False,
          limit=None, **kw):
    return JointSpec(name, constraints, axes_key, n_axes, axes_required, motor, angles, planar, drawn_axes, limit,
                     **kw)


_HINGE = AngleReading("atan2", ("w", "u", "u", "u"))
_SLIDE = AngleReading("slide", ("a",))

_S = SimJoint

JOINT_SPECS: dict[str, JointSpec] = {s.name: s for s in (
    _spec("revolute", (("coincide",), ("dot", "u", "a"), ("dot", "w", "a")), "axis", 1,
          (_HINGE,), "normal", ("a",), motor=True, limit="range",
          allows="1 rotation about its axis", rotations=1, tree_priority=2, marker=("o", "#1f77b4", 7),
          mjcf=(_S("hinge", "a"),), mjcf_closure="2 connect", urdf=(_S("revolute", "a"),), urdf_free="continuous",
          imports=(("urdf", "revolute"), ("urdf", "continuous"), ("mjcf", "hinge"))),
    _spec("prismatic", (("slide", "u"), ("slide", "w"), ("dot", "a", "u"), ("dot", "a", "w"), ("dot", "u", "w")),
          "axis", 1, (_SLIDE,), "in_plane", ("a",), motor=True, limit="range",
          allows="1 translation along its axis", translations=1, marker=("s", "#2ca02c", 7),
          mjcf=(_S("slide", "a"),), urdf=(_S("prismatic", "a"),), imports=(("urdf", "prismatic"), ("mjcf", "slide"))),
    _spec("cylindrical", (("slide", "u"), ("slide", "w"), ("dot", "u", "a"), ("dot", "w", "a")), "axis", 1,
          (_SLIDE, _HINGE), "normal", ("a",), limit="ranges",
          allows="1 translation along and 1 rotation about its axis", rotations=1, translations=1,
          marker=("D", "#17becf", 7), mjcf=(_S("slide", "a"), _S("hinge", "a")),
          urdf=(_S("prismatic", "a"), _S("continuous", "a"))),
    _spec("universal", (("coincide",), ("dot", "a0", "a1")), "axes", 2,
          (AngleReading("atan2", ("n", "a1", "a1", "a1")), AngleReading("atan2", ("a0", "n", "a0", "a0"))),
          "never", ("a", "b"), limit="ranges",
          allows="2 rotations, about its two axes", rotations=2, marker=("^", "#ff7f0e", 8),
          mjcf=(_S("hinge", "a0"), _S("hinge", "a1")), mjcf_cross=True,
          urdf=(_S("continuous", "a0"), _S("continuous", "a1")),
          imports=(("closure-yaml", "CARDAN"),  # two hinges about its frame's x then y; UJOINT_AB: A then B
                   *(("closure-yaml", f"UJOINT_{a}{b}") for a in "XYZ" for b in "XYZ" if a != b))),
    _spec("spherical", (("coincide",),), "axes", 3,
          (AngleReading("atan2", ("-a1", "n", "n", "n")),
           AngleReading("atan2", ("a0", "n", "a0", "a0", "a0", "a1")),
           AngleReading("atan2", ("-a0", "a1", "a0", "a0"), "handed")),
          "never", (), axes_required=False, limit="cone",
          allows="3 rotations about its centre", rotations=3, tree_priority=3, marker=("o", "#d62728", 9),
          mjcf=(_S("ball"),), mjcf_closure="connect",
          urdf=(_S("continuous", "x"), _S("continuous", "y"), _S("continuous", "z")),
          imports=(("closure", "3d"),  # a point contact: the two frames' origins coincide
                   ("closure-yaml", "SPHERICAL"), ("mjcf", "ball"), ("mjcf", "connect"))),
    _spec("fixed", (("coincide",), ("dot", "z", "x"), ("dot", "z", "y"), ("dot", "x", "y")), None, 0,
          (), "any", (), axes_required=False,
          allows="no motion (the bodies are welded)", marker=("X", "#333333", 8), mjcf_closure="weld",
          imports=(("urdf", "fixed"), ("closure", "6d"), ("closure-yaml", "FIXED"), ("mjcf", "weld"))),
)}

#: joint type -> number of constraint rows (format spec, "Joints"); kept up to date by `register_joint_type`
JOINT_ROWS: dict[str, int] = {}
#: the joint types, in registration order
JOINT_TYPES: list[str] = []
#: the keys that limit a joint's motion, and the joint types that take each
LIMIT_KEYS: dict[str, tuple[str, ...]] = {}


def _derive() -> None:
    JOINT_ROWS.clear()
    JOINT_ROWS.update({name: s.rows for name, s in JOINT_SPECS.items()})
    JOINT_TYPES[:] = list(JOINT_SPECS)
    LIMIT_KEYS.clear()
    LIMIT_KEYS.update({k: tuple(t for t, s in JOINT_SPECS.items() if s.limit_key == k)
                       for k in ("range", "ranges", "cone")})


def register_joint_type(spec: JointSpec) -> JointSpec:
    """Add (or replace) a joint type: the loader, the constraints, the exports and the drawings read it from here."""
    for c in spec.constraints:
        if c[0] not in _ROW_COUNTS:
            raise ValueError(f"joint type {spec.name!r}: unknown constraint primitive {c[0]!r}")
    JOINT_SPECS[spec.name] = spec
    _derive()
    return spec


def joint_spec(name: str) -> JointSpec:
    """The `JointSpec` of joint type ``name``; a type that is not registered is an error naming the known ones."""
    try:
        return JOINT_SPECS[name]
    except KeyError:
        raise ValueError(f"unknown joint type {name!r}; linkopt knows {', '.join(JOINT_SPECS)}") from None


_derive()


def joint_vector(joint: Joint, symbol: str) -> np.ndarray:
    """The vector named ``symbol`` (module docstring) of ``joint``, world coordinates at rest, ``(3,)``."""
    if symbol.startswith("-"):
        return -joint_vector(joint, symbol[1:])
    if symbol in ("u", "w"):
        u, w = perpendicular_basis(joint.axis)
        return u if symbol == "u" else w
    if symbol == "a":
        return joint.axis
    if symbol == "n":
        a0, a1 = joint.axes[0], joint.axes[1]
        return np.cross(a0, a1)
    if symbol in _WORLD:
        return np.eye(3)[_WORLD[symbol]]
    return joint.axes[int(symbol[1:])]


def joint_angle(joint: Joint, angle: int):
    """Angle ``angle`` of ``joint`` resolved to vectors: ``("slide", u)`` or ``("atan2", (vy, wy, vx, wx, x2, sign))``.

    ``x2`` is ``(vx2, wx2)`` or None; ``sign`` is ±1.0 (see `AngleReading`).
    """
    readings = joint_spec(joint.type).angles
    if not 0 <= angle < len(readings):
        raise ValueError(f"joint {joint.name!r} of type {joint.type} has no angle {angle}")
    reading = readings[angle]
    v = [joint_vector(joint, s) for s in reading.vectors]
    if reading.kind == "slide":
        return "slide", v[0]
    sign = reading.sign
    if sign == "handed":
        sign = 1.0 if np.dot(np.cross(joint.axes[0], joint.axes[1]), joint.axes[2]) > 0 else -1.0
    return "atan2", (v[0], v[1], v[2], v[3], None if len(v) == 4 else (v[4], v[5]), sign)


def cone_reading(joint: Joint):
    """The elevation e of (C1) as an angle reading ``(vy, wy, vx, wx, (vx2, wx2), 1.0)`` (see
    `joint_angle`): the tilt of a spherical joint's third axis is π/2 − e."""
    a0, a1, a2 = joint.axes[0], joint.axes[1], joint.axes[2]
    return a2, a2, a0, a2, (a1, a2), 1.0


def is_planar_joint(joint: Joint, tol: float = 1e-9) -> bool:
    """Whether ``joint`` keeps motion in planes z = const (its type's ``planar`` rule, axis within ``tol``)."""
    rule = joint_spec(joint.type).planar
    if rule == "normal":
        return bool(abs(abs(joint.axis[2]) - 1.0) <= tol)
    if rule == "in_plane":
        return bool(abs(joint.axis[2]) <= tol)
    return rule == "any"
