"""Clearance and motor torques of a planar five-bar from its closed form (independent test reference).

Uses only numpy, pyyaml and five_bar_closed_form; nothing from ``linkopt``. Reads a five-bar file
(joints motor_l, motor_r, elbow_l, elbow_r, tip; bodies crank_l, crank_r, rod_l, rod_r, ground) with
its ``geometry``, ``clearance``, ``load`` and motors' ``effort``, in the file's units (mm, N, N·mm here).

Solid parts (as the format describes them): a body with ``radius: r`` (and ``offset: o``) has a capsule
of radius r around the segment joining its two joint points (the ground: between the motors), shifted
by o; explicit ``capsules: [[p0, p1, r]]`` have ends that are points, or joint names (at that joint's
location). Two capsules of different bodies are checked unless their bodies are ignored, or share a
joint at which both capsules have an end. Clearance = segment distance − both radii, the segment
distance by a golden-section search along one segment of the distance from its point to the other
(exact projection), convex in the parameter.

Torques: the tip Jacobian dT/dθ = A⁻¹ B of five_bar_closed_form.tip_jacobian and virtual work,
τ = −(dT/dθ)ᵀ F (N·mm; /1000 for N·m).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml

import five_bar_closed_form as cf

__all__ = ["load", "segment_distance", "capsules_at", "clearance_at", "box_survey"]

_JOINTS = {"crank_l": ("motor_l", "elbow_l"), "crank_r": ("motor_r", "elbow_r"), "rod_l": ("elbow_l", "tip"),
           "rod_r": ("elbow_r", "tip"), "ground": ("motor_l", "motor_r")}


def load(path) -> dict:
    doc = yaml.safe_load(Path(path).read_text())
    g = cf.load_geometry(doc)
    return {"doc": doc, "g": g}


def _point_segment(p, a, b):
    ab = b - a
    den = float(ab @ ab)
    u = 0.0 if den == 0 else min(1.0, max(0.0, float((p - a) @ ab) / den))
    return float(np.linalg.norm(a + u * ab - p))


def segment_distance(p0, p1, q0, q1) -> float:
    f = lambda s: _point_segment(p0 + s * (p1 - p0), q0, q1)  # noqa: E731
    lo, hi, gr = 0.0, 1.0, (math.sqrt(5) - 1) / 2
    for _ in range(120):
        m1, m2 = hi - gr * (hi - lo), lo + gr * (hi - lo)
        if f(m1) <= f(m2):
            hi = m2
        else:
            lo = m1
    return min(f(0.5 * (lo + hi)), f(0.0), f(1.0))


def _pose_points(g, th_l, th_r):
    """Joint locations (3-D, z = 0) at motor angles (deg), and each body's rotation (rad) and pivot."""
    f = cf.forward(g, th_l, th_r)
    if f is None:
        return None
    z = lambda p: np.array([p[0], p[1], 0.0])  # noqa: E731
    pts = {"motor_l": z(g.M_l), "motor_r": z(g.M_r), "elbow_l": z(f["elbow_l"]), "elbow_r": z(f["elbow_r"]),
           "tip": z(f["tip"])}
    ang = lambda v: math.atan2(v[1], v[0])  # noqa: E731
    rot = {"ground": 0.0, "crank_l": math.radians(th_l), "crank_r": math.radians(th_r),
           "rod_l": ang(f["tip"] - f["elbow_l"]) - ang(g.T0 - g.E_l0),
           "rod_r": ang(f["tip"] - f["elbow_r"]) - ang(g.T0 - g.E_r0)}
    return pts, rot


def capsules_at(doc, g, th_l, th_r):
    """[(body, p0, p1, radius, joints at its ends)] at the pose (mm), or None if not assemblable."""
    got = _pose_points(g, th_l, th_r)
    if got is None:
        return None
    pts, rot = got
    rest = {n: np.array(doc["joints"][n]["at"], float) for n in _JOINTS["crank_l"] + _JOINTS["crank_r"] + ("tip",)}
    out = []
    for body, shape in (doc.get("geometry") or {}).items():
        a, b = _JOINTS[body]
        c, s = math.cos(rot[body]), math.sin(rot[body])
        R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        move = lambda p: pts[a] + R @ (np.asarray(p, float) - rest[a])  # noqa: E731  (a rest point of the body)
        if "radius" in shape:
            off = np.array(shape.get("offset", [0, 0, 0]), float)
            out.append((body, pts[a] + R @ off, pts[b] + R @ off, float(shape["radius"]), {a, b}))
        for p0, p1, r in shape.get("capsules", []):
            ends, joints = [], set()
            for e in (p0, p1):
                if isinstance(e, str):
                    ends.append(pts[e])
                    joints.add(e)
                else:
                    hit = [n for n in (a, b) if np.linalg.norm(np.asarray(e, float) - rest[n]) < 1e-6]
                    joints.update(hit)
                    ends.append(move(e))
            out.append((body, ends[0], ends[1], float(r), joints))
    return out


def _shared(b1, b2):
    return set(_JOINTS[b1]) & set(_JOINTS[b2])


def clearance_at(doc, g, th_l, th_r):
    """(clearance mm, {body, body}) of the closest checked pair at the pose; None if not assemblable."""
    caps = capsules_at(doc, g, th_l, th_r)
    if caps is None:
        return None
    ignore = [set(p) for p in (doc.get("clearance") or {}).get("ignore", [])]
    best = (math.inf, None)
    for i in range(len(caps)):
        for k in range(i + 1, len(caps)):
            (b1, p0, p1, r1, j1), (b2, q0, q1, r2, j2) = caps[i], caps[k]
            if b1 == b2 or {b1, b2} in ignore or (j1 & j2 & _shared(b1, b2)):
                continue
            c = segment_distance(p0, p1, q0, q1) - r1 - r2
            if c < best[0]:
                best = (c, {b1, b2})
    return best


def box_survey(path, n=13):
    """Over an n × n grid of the target box: reached (on the rest branch of both legs and of the FK, no
    forward singularity between: the FK side of the rest pose), the smallest clearance and its pair and
    target, and the largest torque ratio |τ|/effort with its motor and target (if the file has a load); the
    counts of cells not reached, closer than clearance.min and with a motor over its effort limit."""
    ref = load(path)
    doc, g = ref["doc"], ref["g"]
    ee = doc["end_effector"]
    xs = np.linspace(*ee["x"]["range"], n)
    ys = np.linspace(*ee["y"]["range"], n)
    load_ = doc.get("load")
    F = None if load_ is None else np.array(load_["force"][:2], float)
    effort = {m: (doc["joints"][m].get("motor") or {}).get("effort") for m in ("motor_l", "motor_r")}
    c_min = float((doc.get("clearance") or {}).get("min", 0.0))
    out = {"reached": True, "clearance": (math.inf, None, None), "ratio": (0.0, None, None), "cells": n * n,
           "colliding": 0, "overloaded": 0, "unreached": 0}
    for x in xs:
        for y in ys:
            bk = cf.backward(g, x, y)
            if bk is None:
                out["reached"] = False
                out["unreached"] += 1
                continue
            side = cf._cross(bk["elbow_r"] - bk["elbow_l"], np.array([x, y]) - bk["elbow_l"])
            if np.sign(side) != g.fk_sign:
                out["reached"] = False
                out["unreached"] += 1
                continue
            th = (float(bk["motor_l"]), float(bk["motor_r"]))
            if doc.get("geometry"):
                c, pair = clearance_at(doc, g, *th)
                out["colliding"] += c < c_min
                if c < out["clearance"][0]:
                    out["clearance"] = (c, pair, (x, y))
            if F is not None:
                tau = cf.static_torques(g, *th, F) / 1000.0
                out["overloaded"] += any(effort[m] and abs(t) > effort[m] for t, m in zip(tau, ("motor_l", "motor_r")))
                for k, m in enumerate(("motor_l", "motor_r")):
                    if effort[m] and abs(tau[k]) / effort[m] > out["ratio"][0]:
                        out["ratio"] = (abs(tau[k]) / effort[m], m, (x, y))
    return out
