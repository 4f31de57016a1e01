r"""Solid parts and loads of a design: capsules on the bodies, the clearance they keep, the load the
motors hold (issue 22).

A *capsule* is the set of points within ``radius`` of a segment [P0, P1] fixed on a body; a
segment of length 0 is a sphere. At rest every body frame is the world frame, so a capsule's end
points are given in world coordinates at rest, which are also its local coordinates on the body;
at a state with body pose (x_B, R_B) the end point P is at x_B + R_B P (the ground does not move).

A body's capsules (`BodyGeometry`) are

* with ``radius`` r: one capsule of radius r around the segment joining each pair of its distinct
  joint points (the locations of the joints that touch it), shifted by ``offset``; a body with one
  distinct joint point is a sphere of radius r around it;
* its explicit ``capsules`` [P0, P1, r]: an end point is a point or a joint of the body.

Ends *belong to joints* (`CapsuleEnd`): an end at a joint point (given by the joint's name, or by
coordinates within `COINCIDE` of the joint's location at rest, or made from it with an offset)
moves with that joint when the design changes (``Mechanism.with_parameters``) and when a built
copy is off (``Mechanism.perturbed``): its rest location is the joint's location plus its offset.

Pairs checked (`capsule_set`): capsules of two different bodies A, B, except

* two capsules that both have an end belonging to one joint connecting A and B (they touch at
  the joint by construction), and
* pairs of bodies listed in ``clearance.ignore``.

So a crank is still checked against a post on the frame it turns in, and links that share a pin
are not checked against each other. The *clearance* of a pair is the distance between the two
segments minus both radii (`linkopt.analysis.clearance`).

The load (`Load`): a force F (N) at a point of a body, or a torque T (N·m) on a body; the motors'
efforts that hold it come from `linkopt.analysis.efforts`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .mechanism import Mechanism

__all__ = ["COINCIDE", "CapsuleEnd", "Capsule", "BodyGeometry", "Geometry", "Load", "CapsuleSet", "capsule_set",
           "load_point"]

#: two points closer than this (m) at rest are one point (a capsule end at a joint, coincident joints)
COINCIDE = 1e-9


@dataclass(frozen=True)
class CapsuleEnd:
    """One end of a capsule: ``joint`` ≥ 0: the location of that joint plus ``point`` (an offset,
    m); ``joint`` = −1: the fixed point ``point`` of the body (m, rest coordinates)."""

    joint: int
    point: np.ndarray

    def rest(self, mech: Mechanism) -> np.ndarray:
        """Its location at rest in design ``mech`` (m)."""
        return self.point if self.joint < 0 else mech.joints[self.joint].at + self.point


@dataclass(frozen=True)
class Capsule:
    """An explicit capsule of a body: its two ends and its radius (m)."""

    ends: tuple[CapsuleEnd, CapsuleEnd]
    radius: float


@dataclass(frozen=True)
class BodyGeometry:
    """The solid parts of body ``body`` (model index, `GROUND` for the ground): capsules of
    ``radius`` (m) around its joint points shifted by ``offset`` (m) if ``radius`` is not None,
    and its explicit ``capsules``."""

    body: int
    radius: float | None = None
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    capsules: tuple[Capsule, ...] = ()


@dataclass(frozen=True)
class Geometry:
    """The design's solid parts and the clearance they must keep: ``clearance_min`` (m) between
    the parts of any two bodies, except the body pairs in ``ignore`` (model indices, sorted)."""

    bodies: tuple[BodyGeometry, ...]
    clearance_min: float = 0.0
    ignore: tuple[tuple[int, int], ...] = ()

    # the parts a geometry is made of, reachable through the model's seam as Geometry.Body, ...
    Body = BodyGeometry
    Capsule = Capsule
    End = CapsuleEnd
    COINCIDE = COINCIDE


@dataclass(frozen=True)
class Load:
    """The load the motors hold: ``kind`` "force" (``vector`` in N at a point of ``body``: the
    end-effector point ``variable`` ≥ 0, else joint ``joint`` ≥ 0, else the fixed point ``at``)
    or "torque" (``vector`` in N·m on ``body``)."""

    kind: str  # "force" | "torque"
    vector: np.ndarray
    body: int
    variable: int = -1
    joint: int = -1
    at: np.ndarray | None = None

    def point(self, mech: Mechanism) -> np.ndarray:
        """Where a force acts at rest (m), in design ``mech`` (`load_point`)."""
        return load_point(mech, self)


def load_point(mech: Mechanism, load: Load) -> np.ndarray:
    """Where a force acts at rest (m), in design ``mech``."""
    if load.variable >= 0:
        v = mech.end_effector[load.variable]
        return v.at if v.at is not None else mech.joints[v.joint].at
    if load.joint >= 0:
        return mech.joints[load.joint].at
    return load.at


@dataclass(frozen=True, eq=False)
class CapsuleSet:
    """Every capsule of a design, resolved at rest, as arrays (K capsules, P checked pairs).

    ``body`` (K,) model indices; ``p0``, ``p1`` (K, 3) rest end points (m); ``radius`` (K,);
    ``touch`` the joints each capsule has an end at (K frozensets); ``pairs`` (P, 2) capsule
    indices of the checked pairs (module docstring), ``body_pairs`` (P, 2) their bodies.
    """

    body: np.ndarray
    p0: np.ndarray
    p1: np.ndarray
    radius: np.ndarray
    touch: tuple[frozenset, ...]
    pairs: np.ndarray
    body_pairs: np.ndarray


def _at_joints(mech: Mechanism, body: int, p: np.ndarray) -> frozenset:
    """The joints touching ``body`` located at ``p`` at rest (within `COINCIDE`)."""
    return frozenset(i for i, j in enumerate(mech.joints) if body in (j.body_a, j.body_b)
                     and float(np.linalg.norm(j.at - p)) <= COINCIDE)


def _joint_point_capsules(mech: Mechanism, bg: BodyGeometry):
    """(p0, p1, touch) of the capsules of ``radius`` around the body's distinct joint points."""
    points: list[tuple[np.ndarray, frozenset]] = []
    for i, j in enumerate(mech.joints):
        if bg.body not in (j.body_a, j.body_b):
            continue
        for k, (p, js) in enumerate(points):
            if float(np.linalg.norm(p - j.at)) <= COINCIDE:
                points[k] = (p, js | {i})
                break
        else:
            points.append((j.at, frozenset({i})))
    if len(points) == 1:
        p, js = points[0]
        return [(p + bg.offset, p + bg.offset, js)]
    return [(p + bg.offset, q + bg.offset, a | b) for k, (p, a) in enumerate(points) for q, b in points[k + 1:]]


def _resolve(mech: Mechanism) -> CapsuleSet:
    rows: list[tuple[int, np.ndarray, np.ndarray, float, frozenset]] = []
    geo = mech.geometry
    for bg in geo.bodies:
        if bg.radius is not None:
            rows += [(bg.body, p, q, bg.radius, t) for p, q, t in _joint_point_capsules(mech, bg)]
        for c in bg.capsules:
            p, q = (e.rest(mech) for e in c.ends)
            touch = frozenset().union(*(_at_joints(mech, bg.body, mech.joints[e.joint].at)
                                        for e in c.ends if e.joint >= 0))
            rows.append((bg.body, p, q, c.radius, touch))
    ignore = set(geo.ignore)
    pairs = []
    for a in range(len(rows)):
        for b in range(a + 1, len(rows)):
            A, B = rows[a][0], rows[b][0]
            if A == B or (min(A, B), max(A, B)) in ignore:
                continue
            shared = rows[a][4] & rows[b][4]
            if any({mech.joints[j].body_a, mech.joints[j].body_b} == {A, B} for j in shared):
                continue
            pairs.append((a, b))
    body = np.array([r[0] for r in rows], dtype=np.int64)
    P = np.array(pairs, dtype=np.int64).reshape(-1, 2)
    return CapsuleSet(body, np.array([r[1] for r in rows], dtype=float).reshape(-1, 3),
                      np.array([r[2] for r in rows], dtype=float).reshape(-1, 3),
                      np.array([r[3] for r in rows], dtype=float), tuple(r[4] for r in rows), P,
                      body[P] if len(P) else np.zeros((0, 2), dtype=np.int64))


def capsule_set(mech: Mechanism) -> CapsuleSet | None:
    """The design's capsules and checked pairs (cached on the model), None without a ``geometry``."""
    if mech.geometry is None:
        return None
    return mech.derived("capsule_set", lambda: _resolve(mech))
