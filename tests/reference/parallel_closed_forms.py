"""Closed-form kinematics of four classic parallel mechanisms (independent test references).

Uses only numpy and pyyaml; nothing from ``linkopt``. Geometry is read from the mechanism
files' joint locations and axes (rest pose, file units mm / deg). Motor values are relative
to rest (deg for revolute, mm for prismatic), as linkopt's.

Planar 3-RRR (mechanisms/planar_3rrr.yaml): leg i = motor A_i, elbow B_i, platform joint C_i.
  l1 = |B_i − A_i|, l2 = |C_i − B_i|, platform point c_i = C_i (platform origin at rest = 0).
  IK (x, y, φ): C_i = (x, y) + Rz(φ) c_i; B_i = A_i + l1 (cos t, sin t) on the circle (C_i, l2):
  circle–circle intersection, branch s = sign((C_i0 − A_i) × (B_i0 − A_i)) of the rest pose,
  motor θ_i = t − t_i0.
  Type I (leg singular): (B_i − A_i) × (C_i − B_i) = 0.
  Type II (platform singular): the three rod lines through C_i along n_i = (C_i − B_i)/l2 are
  concurrent or parallel: det [n_i,x  n_i,y  ((C_i − p) × n_i)_z]_i = 0.
  FK of the 3-RRR has no closed form (up to 6 assembly modes); it is checked by the IK.

Planar 3-RPR (tests/reference/planar_3rpr.yaml): leg i = base pivot A_i (revolute), prismatic motor
  along A_i → C_i, platform joint C_i (platform origin at rest = 0, c_i = C_i0).
  IK (x, y, φ): C_i = (x, y) + Rz(φ) c_i, motor d_i = |C_i − A_i| − |C_i0 − A_i| (unique).
  Type II: the leg lines through C_i along n_i = (C_i − A_i)/|C_i − A_i| concurrent or parallel:
  det [n_i,x  n_i,y  ((C_i − p) × n_i)_z]_i = 0.

Delta (mechanisms/delta.yaml): motor i at A_i about t_i (its axis), upper-arm elbow midpoint
  E_i (midpoint of the two universal joints), effector ball midpoint P_i, platform point p0.
  With the platform translating only, the parallelogram keeps |E_i − P_i| = l2:
  E_i(θ) = A_i + Rot(t_i, θ)(E_i0 − A_i);  P_i = p + (P_i0 − p0).
  IK per leg: |E_i(θ) − P_i|² = l2², i.e. a cos θ + b sin θ = c (branch nearest rest).
  FK (three spheres): p = intersection of the spheres (E_i(θ_i) − (P_i0 − p0), l2), the
  solution on the rest side of their plane (trilateration).

Spherical wrist (mechanisms/spherical_wrist.yaml): every axis through one centre. Leg i: motor
  axis u_i (ground), elbow axis w_i (turns with the proximal link about u_i), platform axis v_i
  (fixed in the platform). IK: platform R; v_i = R v_i0; w_i(θ) = Rot(u_i, θ) w_i0 with
  w_i(θ) · v_i = w_i0 · v_i0: a cos θ + b sin θ = c, branch nearest rest.
  R = Rz(yaw) Ry(pitch) Rx(roll).

Stewart–Gough (mechanisms/stewart.yaml): base universal joints B_i, platform ball joints P_i
  (platform point p0), prismatic axis a_i (unit, turning with the lower leg about B_i). The upper
  leg slides by s along a_i, so |P_i − B_i| = |d_i + s a_i| with d_i = P_i0 − B_i: given
  l_i = |p + R (P_i0 − p0) − B_i|, s = −a_i·d_i + √((a_i·d_i)² − |d_i|² + l_i²) (the root near 0);
  for a straight leg (a_i ∥ d_i) this is l_i − l_i0.
  Jacobian: l̇ = J (ṗ, ω), row i = [n_iᵀ, ((R (P_i0 − p0)) × n_i)ᵀ], n_i the unit leg
  direction, and ṡ = l_i l̇_i / (s + a_i·d_i); ω = E(roll, pitch, yaw) (roll̇, pitcḣ, yaẇ) with
  E = [Rz Ry e_x, Rz e_y, e_z] (Z-Y-X angles about the world axes).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

__all__ = ["joints_of", "rot_zyx", "rrr_ik", "rrr_type1", "rrr_type2", "rrr_bodies", "rpr_ik", "rpr_type2",
           "delta_ik", "delta_fk",
           "wrist_ik", "stewart_ik", "stewart_jacobian"]


def joints_of(path: Path) -> dict:
    """name -> (at (3,), axes (k, 3) unit) from the file (pyyaml)."""
    doc = yaml.safe_load(Path(path).read_text())
    out = {}
    for name, j in doc["joints"].items():
        ax = j.get("axes") or ([j["axis"]] if "axis" in j else [])
        ax = np.array(ax, float).reshape(-1, 3)
        out[name] = (np.array(j["at"], float), ax / np.linalg.norm(ax, axis=1, keepdims=True) if len(ax) else ax)
    return out


def _rot(axis, t):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K


def rot_zyx(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll) (radians)."""
    return _rot([0, 0, 1], yaw) @ _rot([0, 1, 0], pitch) @ _rot([1, 0, 0], roll)


def _cross2(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _trig(a, b, c, t0=0.0):
    """Solutions of a cos t + b sin t = c, the one nearest t0 (None if none)."""
    r = np.hypot(a, b)
    if abs(c) > r:
        return None
    base, d = np.arctan2(b, a), np.arccos(np.clip(c / r, -1, 1))
    sols = np.array([base + d, base - d])
    wrapped = (sols - t0 + np.pi) % (2 * np.pi) - np.pi
    return float(t0 + wrapped[np.argmin(np.abs(wrapped))])


# ------------------------------------------------------------------ planar 3-RRR
def _rrr_legs(J):
    return [(J[f"motor_{n}"][0][:2], J[f"elbow_{n}"][0][:2], J[f"wrist_{n}"][0][:2]) for n in "abc"]


def _rrr_pose(J, x, y, phi):
    c, s = np.cos(phi), np.sin(phi)
    R = np.array([[c, -s], [s, c]])
    out = []
    for A, B0, C0 in _rrr_legs(J):
        l1, l2 = np.linalg.norm(B0 - A), np.linalg.norm(C0 - B0)
        C = np.array([x, y]) + R @ C0
        d = np.linalg.norm(C - A)
        a = (l1 ** 2 - l2 ** 2 + d ** 2) / (2 * d)
        h2 = l1 ** 2 - a ** 2
        if h2 < 0:
            return None
        u = (C - A) / d
        n = np.array([-u[1], u[0]])
        side = np.sign(_cross2(C0 - A, B0 - A))
        # (C − A) × (B − A) = s h d for B = A + a u + s h n: s has the rest sign
        B = A + a * u + side * np.sqrt(h2) * n
        out.append((A, B, C, B0))
    return out


def rrr_ik(J, x, y, phi_deg):
    """Motor angles (deg, relative to rest) at platform (x, y mm, φ deg), or None."""
    legs = _rrr_pose(J, x, y, np.radians(phi_deg))
    if legs is None:
        return None
    th = [np.arctan2(*(B - A)[::-1]) - np.arctan2(*(B0 - A)[::-1]) for A, B, C, B0 in legs]
    return np.degrees((np.array(th) + np.pi) % (2 * np.pi) - np.pi)


def rrr_type1(J, x, y, phi_deg):
    """Per-leg signed sine between crank and rod (0: type I singularity)."""
    legs = _rrr_pose(J, x, y, np.radians(phi_deg))
    return np.array([_cross2(B - A, C - B) / (np.linalg.norm(B - A) * np.linalg.norm(C - B))
                     for A, B, C, B0 in legs])


def rrr_type2(J, x, y, phi_deg):
    """det of the rods' line coordinates (0: type II singularity), rods as unit vectors."""
    legs = _rrr_pose(J, x, y, np.radians(phi_deg))
    p = np.array([x, y])
    rows = []
    for A, B, C, B0 in legs:
        n = (C - B) / np.linalg.norm(C - B)
        rows.append([n[0], n[1], _cross2(C - p, n) / 100.0])
    return float(np.linalg.det(np.array(rows)))


# ------------------------------------------------------------------ delta
def _delta_legs(J, p0):
    legs = []
    for n in "abc":
        A, t = J[f"motor_{n}"][0], J[f"motor_{n}"][1][0]
        E0 = 0.5 * (J[f"elbow_{n}1"][0] + J[f"elbow_{n}2"][0])
        P0 = 0.5 * (J[f"ball_{n}1"][0] + J[f"ball_{n}2"][0])
        legs.append((A, t, E0, P0 - p0, np.linalg.norm(E0 - P0)))
    return legs


def delta_ik(J, p0, p):
    """Motor angles (deg) placing the platform point (rest p0) at p (mm), or None."""
    out = []
    for A, t, E0, dP, l2 in _delta_legs(J, p0):
        e = E0 - A  # E(θ) − A = Rot(t, θ) e = e cos θ + (t × e) sin θ + t (t·e)(1 − cos θ)
        q = np.asarray(p) + dP - A
        ep, te = e - t * (t @ e), np.cross(t, e)
        k = t * (t @ e) - q
        # |ep cos + te sin + k|² = l2²  ->  2 ep·k cos + 2 te·k sin = l2² − |ep|² − |k|²
        th = _trig(2 * ep @ k, 2 * te @ k, l2 ** 2 - ep @ ep - k @ k)
        if th is None:
            return None
        out.append(th)
    return np.degrees(out)


def delta_fk(J, p0, theta_deg):
    """Platform point (mm) at motor angles (deg): three-sphere intersection, rest side."""
    c, rest = [], []
    for (A, t, E0, dP, l2), th in zip(_delta_legs(J, p0), np.radians(theta_deg)):
        c.append(A + _rot(t, th) @ (E0 - A) - dP)
        rest.append(E0 - dP)
    c, l2 = np.array(c), _delta_legs(J, p0)[0][4]
    ex = (c[1] - c[0]) / np.linalg.norm(c[1] - c[0])
    i = ex @ (c[2] - c[0])
    ey = c[2] - c[0] - i * ex
    ey /= np.linalg.norm(ey)
    ez = np.cross(ex, ey)
    d, j = np.linalg.norm(c[1] - c[0]), ey @ (c[2] - c[0])
    x = d / 2  # equal radii
    y = (i ** 2 + j ** 2) / (2 * j) - i * x / j
    z2 = l2 ** 2 - x ** 2 - y ** 2
    if z2 < 0:
        return None
    base = c[0] + x * ex + y * ey
    # the rest branch: the platform on the side of the centres' plane where it is at rest
    side = np.sign(np.cross(rest[1] - rest[0], rest[2] - rest[0]) @ (p0 - rest[0]))
    sgn = side * np.sign(np.cross(c[1] - c[0], c[2] - c[0]) @ ez)
    return base + sgn * np.sqrt(z2) * ez


# ------------------------------------------------------------------ spherical wrist
def wrist_ik(J, roll_deg, pitch_deg, yaw_deg):
    """Motor angles (deg) at platform rotation Rz(yaw) Ry(pitch) Rx(roll), or None."""
    R = rot_zyx(*np.radians([roll_deg, pitch_deg, yaw_deg]))
    out = []
    for n in "abc":
        u, w0, v0 = J[f"motor_{n}"][1][0], J[f"elbow_{n}"][1][0], J[f"wrist_{n}"][1][0]
        v = R @ v0
        wp, uw = w0 - u * (u @ w0), np.cross(u, w0)
        th = _trig(wp @ v, uw @ v, w0 @ v0 - (u @ w0) * (u @ v))
        if th is None:
            return None
        out.append(th)
    return np.degrees(out)


# ------------------------------------------------------------------ Stewart–Gough
def _stewart(J, p0, p, rpy_deg):
    R = rot_zyx(*np.radians(rpy_deg))
    for i in range(6):
        B, P0 = J[f"base_{i}"][0], J[f"top_{i}"][0]
        yield B, P0, R @ (P0 - p0), np.asarray(p, float) + R @ (P0 - p0), J[f"leg_{i}"][1][0]


def _slide(a, d, length):
    """s with |d + s a| = length (a unit): the root of s² + 2 (a·d) s + |d|² − length² near 0."""
    ad = a @ d
    return -ad + np.sqrt(ad ** 2 - d @ d + length ** 2)


def stewart_ik(J, p0, p, rpy_deg):
    """Leg displacements (mm) at platform point p (mm) and (roll, pitch, yaw) (deg)."""
    return np.array([_slide(a, P0 - B, np.linalg.norm(P - B)) for B, P0, r, P, a in _stewart(J, p0, p, rpy_deg)])


def stewart_jacobian(J, p0, p, rpy_deg):
    """∂l/∂(x, y, z, roll, pitch, yaw) (mm/mm and mm/rad), 6×6."""
    rows = []
    for B, P0, r, P, a in _stewart(J, p0, p, rpy_deg):
        length = np.linalg.norm(P - B)
        n = (P - B) / length
        ds_dl = length / (_slide(a, P0 - B, length) + a @ (P0 - B))  # 1 for a straight leg
        rows.append(ds_dl * np.concatenate([n, np.cross(r, n)]))
    roll, pitch, yaw = np.radians(rpy_deg)
    Rz, Ry = _rot([0, 0, 1], yaw), _rot([0, 1, 0], pitch)
    E = np.column_stack([Rz @ Ry @ [1, 0, 0], Rz @ [0, 1, 0], [0, 0, 1]])
    T = np.block([[np.eye(3), np.zeros((3, 3))], [np.zeros((3, 3)), E]])
    return np.array(rows) @ T


def rrr_bodies(J, x, y, phi_deg):
    """Each body's planar pose (rotation angle rad, translation (2,) mm; a rest point r sits at
    t + Rz(angle) r) in file order crank_a, rod_a, crank_b, rod_b, crank_c, rod_c, platform."""
    phi = np.radians(phi_deg)
    out = []
    for A, B, C, B0 in _rrr_pose(J, x, y, phi):
        C0 = next(c0 for a, b0, c0 in _rrr_legs(J) if np.allclose(a, A))
        crank = np.arctan2(*(B - A)[::-1]) - np.arctan2(*(B0 - A)[::-1])
        rod = np.arctan2(*(C - B)[::-1]) - np.arctan2(*(C0 - B0)[::-1])
        for ang, r, r0 in ((crank, A, A), (rod, B, B0)):
            c, s = np.cos(ang), np.sin(ang)
            out.append((ang, r - np.array([[c, -s], [s, c]]) @ r0))
    out.append((phi, np.array([x, y], float)))
    return out


def _rpr(J, x, y, phi_deg):
    """Per leg (A_i, C_i at the pose, C_i0) of the 3-RPR (legs a, b, c)."""
    R = _rot([0, 0, 1], np.radians(phi_deg))
    p = np.array([x, y, 0.0])
    return [(J[f"base_{k}"][0], p + R @ J[f"top_{k}"][0], J[f"top_{k}"][0]) for k in "abc"]


def rpr_ik(J, x, y, phi_deg):
    """The three prismatic motors (mm, from rest) of the 3-RPR at (x, y, φ)."""
    return np.array([np.linalg.norm(C - A) - np.linalg.norm(C0 - A) for A, C, C0 in _rpr(J, x, y, phi_deg)])


def rpr_type2(J, x, y, phi_deg):
    """The type II determinant of the 3-RPR at (x, y, φ) (zero: the leg lines concurrent or parallel)."""
    p = np.array([x, y, 0.0])
    rows = []
    for A, C, _ in _rpr(J, x, y, phi_deg):
        n = (C - A) / np.linalg.norm(C - A)
        rows.append([n[0], n[1], _cross2(C - p, n)])
    return float(np.linalg.det(np.array(rows)))
