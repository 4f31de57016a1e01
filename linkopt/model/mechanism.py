"""The mechanism model: an immutable description of one linkage design.

A `Mechanism` is what the loader (`linkopt.io`) builds from a mechanism file.
It never changes; algorithms are functions ``f(mech, state, ...)`` and a new
design is a new model, ``mech.with_parameters(p)``.

Units: everything inside is SI (metres, radians). The file's units are kept in
`Units` so that what is printed can be converted back.

Geometry is given at the rest pose in world coordinates; at rest every body has
the identity rotation and its frame at the world origin, so a joint location
``at`` is also the anchor's local coordinates on both bodies it connects. The
rest pose is therefore assembled by construction for every design. A design's solid
parts (capsules on its bodies, the clearance they keep) and the load its motors hold are
optional (`linkopt.model.geometry`); capsule ends that belong to joints move with them.

Body indices: the moving bodies are numbered ``0 … n_bodies−1`` in file order
(the ground left out); the ground has index ``GROUND = -1``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Callable, ClassVar, Hashable, Mapping, TypeVar

import numpy as np

from .geometry import CapsuleSet, Geometry, Load, capsule_set
from .joints import JointSpec, cone_reading, joint_angle, joint_spec
from .spatial import axis_angle_matrix

_T = TypeVar("_T")

__all__ = [
    "GROUND",
    "LENGTH_UNITS",
    "ANGLE_UNITS",
    "frozen_array",
    "Units",
    "JointLimit",
    "Joint",
    "Motor",
    "EndEffectorVar",
    "Move",
    "DesignParameter",
    "Tolerance",
    "Mechanism",
]

GROUND = -1

LENGTH_UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
ANGLE_UNITS = {"rad": 1.0, "deg": np.pi / 180.0}


def frozen_array(a: Any) -> np.ndarray:
    """A read-only float copy of ``a`` (the model's arrays are never written)."""
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Units:
    """The file's units: ``length`` in m/cm/mm and ``angle`` in deg/rad."""

    length: str = "mm"
    angle: str = "deg"
    #: the length units a file may name (metres per unit), and the angle units (radians per unit)
    LENGTHS: ClassVar[Mapping[str, float]] = LENGTH_UNITS
    ANGLES: ClassVar[Mapping[str, float]] = ANGLE_UNITS

    @property
    def length_scale(self) -> float:
        """Metres per file length unit."""
        return LENGTH_UNITS[self.length]

    @property
    def angle_scale(self) -> float:
        """Radians per file angle unit."""
        return ANGLE_UNITS[self.angle]


@dataclass(frozen=True)
class JointLimit:
    """A limit of a passive joint (SI): ``kind == "range"``: angle ``angle`` of the joint (a length
    if ``is_length``) stays in [``lower``, ``upper``]; ``kind == "cone"``: the tilt of a spherical
    joint's third axis stays in [0, ``upper``] (`linkopt.model.joints` (C1)). Rest (0) is inside."""

    kind: str  # "range" | "cone"
    angle: int
    lower: float
    upper: float
    is_length: bool = False


@dataclass(frozen=True)
class Joint:
    """A joint between bodies ``body_a`` and ``body_b`` (indices; B moves relative to A).

    ``at`` (3,) is the location in metres; ``axes`` (k, 3) the unit axes:
    k = 1 for revolute, prismatic, cylindrical; 2 for universal; 3 for spherical
    (orthonormal, default the world axes); 0 for fixed. ``limits``: its `JointLimit` s (passive
    joints only; a motor's range is the motor's).
    """

    name: str
    type: str
    body_a: int
    body_b: int
    at: np.ndarray
    axes: np.ndarray
    limits: tuple[JointLimit, ...] = ()

    @property
    def axis(self) -> np.ndarray:
        return self.axes[0]

    @property
    def spec(self) -> JointSpec:
        """What its type allows and implies (`linkopt.model.joints`)."""
        return joint_spec(self.type)

    def angle_reading(self, angle: int):
        """Angle ``angle`` resolved to vectors (`linkopt.model.joints.joint_angle`)."""
        return joint_angle(self, angle)

    def cone_reading(self):
        """The elevation of its cone limit (C1) as an angle reading (`linkopt.model.joints.cone_reading`)."""
        return cone_reading(self)


@dataclass(frozen=True)
class Motor:
    """An actuated revolute (angle, rad) or prismatic (displacement, m) joint; ``effort``: the
    largest effort it can exert (N·m for an angle, N for a displacement), None: unlimited."""

    name: str
    joint: int
    kind: str  # "angle" | "displacement"
    range: tuple[float, float] | None = None
    effort: float | None = None


@dataclass(frozen=True)
class EndEffectorVar:
    """One backward-kinematics variable b_k.

    ``kind == "point"``: the world ``coordinate`` (0, 1, 2) of a point on ``body``:
    either the fixed local point ``at`` (m) or the location of ``joint``.
    ``kind == "angle"``: angle ``angle`` of ``joint`` (revolute: 0; universal: 0, 1;
    spherical: 0, 1, 2; cylindrical: 0 = displacement, 1 = angle; prismatic: 0 =
    displacement). ``kind == "rotation"``: the orientation of ``body`` relative to its
    rest orientation (the identity), Z-Y-X Tait–Bryan angle ``angle`` (0 roll, 1 pitch,
    2 yaw; `BODY_ROTATIONS`, `linkopt.model.spatial` (S2)). ``is_length`` tells whether
    the value is a length.
    """

    name: str
    kind: str
    range: tuple[float, float]
    body: int = GROUND
    at: np.ndarray | None = None
    joint: int = -1
    coordinate: int = 0
    angle: int = 0
    is_length: bool = False


@dataclass(frozen=True)
class Move:
    """``field`` of ``target`` changes by ``scale · (p − value)`` (file units)."""

    target: str  # "joint" | "point"
    name: str
    index: int  # joint index or end-effector variable index
    field: str  # at.x|at.y|at.z|axis.rx|axis.ry|axis.rz
    scale: float = 1.0


@dataclass(frozen=True)
class DesignParameter:
    """A design parameter p_i, in the file's units (``value`` is its value in this design)."""

    name: str
    value: float
    bounds: tuple[float, float]
    moves: tuple[Move, ...]


@dataclass(frozen=True)
class Tolerance:
    """How far a built copy may be off (SI): each coordinate of each joint location by up to
    ±``position`` (m), each joint's axes tilted by up to ``axis`` (rad)."""

    position: float = 0.0
    axis: float = 0.0


@dataclass(frozen=True, eq=False)
class Mechanism:
    """An immutable linkage design (see module docstring for conventions)."""

    name: str
    bodies: tuple[str, ...]  # moving bodies, file order
    ground: str
    joints: tuple[Joint, ...]
    motors: tuple[Motor, ...]
    end_effector: tuple[EndEffectorVar, ...]
    design: tuple[DesignParameter, ...] = ()
    reference_length: float = 1.0  # metres
    reference_length_given: bool = False
    alpha_minus: float | None = None
    units: Units = field(default_factory=Units)
    description: str = ""
    config: Mapping[str, Any] = field(default_factory=dict)
    source: str = "<memory>"
    tolerance: Tolerance | None = None  # the file's fabrication tolerance, if it gives one
    geometry: Geometry | None = None  # solid parts and the clearance they keep (`linkopt.model.geometry`)
    load: Load | None = None  # the load the motors hold (`linkopt.model.geometry`)
    #: derived per-model data (`derived`), e.g. compiled constraint layouts; every new model, copy
    #: or unpickled model starts empty
    _cache: dict = field(init=False, default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_cache", {})

    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k != "_cache"}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        object.__setattr__(self, "_cache", {})

    def derived(self, key: Hashable, build: Callable[[], _T]) -> _T:
        """The derived data ``key`` of this model, made by ``build()`` on first use and kept.

        The model is immutable, so data computed from it stays valid; a new design
        (`with_parameters`, `dataclasses.replace`) or a pickled copy starts without any.
        """
        try:
            return self._cache[key]
        except KeyError:
            value = self._cache[key] = build()
            return value

    # -- sizes -------------------------------------------------------------
    @property
    def n_bodies(self) -> int:
        return len(self.bodies)

    @property
    def n_state(self) -> int:
        """Tangent-space dimension, 6 per moving body."""
        return 6 * len(self.bodies)

    @property
    def n_motors(self) -> int:
        return len(self.motors)

    @property
    def joint_limits(self) -> tuple[tuple[int, JointLimit], ...]:
        """Every limit of a passive joint, ``(joint index, limit)``, in file order (empty: none)."""
        return self.derived("joint_limits",
                            lambda: tuple((i, lim) for i, j in enumerate(self.joints) for lim in j.limits))

    def body_name(self, index: int) -> str:
        return self.ground if index == GROUND else self.bodies[index]

    def joint_index(self, name: str) -> int:
        for i, j in enumerate(self.joints):
            if j.name == name:
                return i
        raise KeyError(name)

    # -- target box ----------------------------------------------------------
    @property
    def target_lower(self) -> np.ndarray:
        return np.array([v.range[0] for v in self.end_effector])

    @property
    def target_upper(self) -> np.ndarray:
        return np.array([v.range[1] for v in self.end_effector])

    def motor_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Each motor's range (SI), ±∞ where it has none: ``(lower, upper)``, each ``(n_motors,)``."""
        lo = np.array([m.range[0] if m.range else -np.inf for m in self.motors])
        hi = np.array([m.range[1] if m.range else np.inf for m in self.motors])
        return lo, hi

    # -- unit conversion (SI <-> file) ----------------------------------------
    def motor_scales(self) -> np.ndarray:
        """File units per SI unit, for each motor."""
        u = self.units
        return np.array([1 / u.length_scale if m.kind == "displacement" else 1 / u.angle_scale for m in self.motors])

    def ee_scales(self) -> np.ndarray:
        """File units per SI unit, for each end-effector variable."""
        u = self.units
        return np.array([1 / u.length_scale if v.is_length else 1 / u.angle_scale for v in self.end_effector])

    # -- design parameters ----------------------------------------------------
    @property
    def parameter_values(self) -> np.ndarray:
        return np.array([d.value for d in self.design], dtype=float)

    @property
    def parameter_bounds(self) -> np.ndarray:
        """``(n_params, 2)`` bounds in file units."""
        return np.array([d.bounds for d in self.design], dtype=float).reshape(-1, 2)

    def with_parameters(self, p: np.ndarray) -> "Mechanism":
        """The design with parameters ``p`` (file units): a new Mechanism.

        Each move adds ``scale · (p_i − value_i)`` to its field; axis moves rotate
        all axes of the joint about a world axis. The reference length and α−
        are kept, so designs are compared by one yardstick.
        """
        p = np.asarray(p, dtype=float).reshape(-1)
        if p.shape[0] != len(self.design):
            raise ValueError(f"expected {len(self.design)} parameters, got {p.shape[0]}")
        ls, an = self.units.length_scale, self.units.angle_scale
        at = [j.at.copy() for j in self.joints]
        axes = [j.axes.copy() for j in self.joints]
        points = [None if v.at is None else v.at.copy() for v in self.end_effector]
        for d, pi in zip(self.design, p):
            delta = pi - d.value
            if delta == 0.0:
                continue
            for mv in d.moves:
                kind, comp = mv.field.split(".")
                if kind == "at":
                    k = "xyz".index(comp)
                    target = at[mv.index] if mv.target == "joint" else points[mv.index]
                    target[k] += mv.scale * delta * ls
                else:
                    axis = np.eye(3)["xyz".index(comp[1])]
                    Rm = axis_angle_matrix(axis, mv.scale * delta * an)
                    axes[mv.index] = axes[mv.index] @ Rm.T
        joints = tuple(replace(j, at=frozen_array(a), axes=frozen_array(x)) for j, a, x in zip(self.joints, at, axes))
        ee = tuple(v if pt is None else replace(v, at=frozen_array(pt)) for v, pt in zip(self.end_effector, points))
        design = tuple(replace(d, value=float(pi)) for d, pi in zip(self.design, p))
        return replace(self, joints=joints, end_effector=ee, design=design)

    def perturbed(self, offsets: np.ndarray, tilts: np.ndarray) -> "Mechanism":
        """A built copy of this design: joint i moved by ``offsets[i]`` (m) and its axes turned by
        the rotation vector ``tilts[i]`` (rad), both ``(n_joints, 3)``: a new Mechanism.

        Design parameters, reference length, α− and the tolerance are kept; a move of
        ``with_parameters`` then acts on the copy's geometry (a position move adds to it).
        """
        offsets = np.asarray(offsets, dtype=float).reshape(len(self.joints), 3)
        tilts = np.asarray(tilts, dtype=float).reshape(len(self.joints), 3)
        joints = []
        for j, d, w in zip(self.joints, offsets, tilts):
            angle = float(np.linalg.norm(w))
            axes = j.axes if angle == 0.0 or len(j.axes) == 0 else j.axes @ axis_angle_matrix(w / angle, angle).T
            joints.append(replace(j, at=frozen_array(j.at + d), axes=frozen_array(axes)))
        return replace(self, joints=tuple(joints))

    # -- geometry helpers -----------------------------------------------------
    def capsule_set(self) -> CapsuleSet | None:
        """The design's solid parts resolved at rest and the pairs checked (`linkopt.model.geometry`,
        cached), None without a ``geometry``."""
        return capsule_set(self)

    def rest_points(self) -> np.ndarray:
        """Joint locations and end-effector points at rest, ``(k, 3)`` metres."""
        pts = [j.at for j in self.joints]
        pts += [v.at for v in self.end_effector if v.at is not None]
        return np.array(pts).reshape(-1, 3)

    def rest_diameter(self) -> float:
        """Largest distance between two rest points (the default reference length)."""
        P = self.rest_points()
        if len(P) < 2:
            return 1.0
        d = np.sqrt(((P[:, None, :] - P[None, :, :]) ** 2).sum(-1)).max()
        return float(d) if d > 0 else 1.0
