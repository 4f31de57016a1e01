"""Closed-form kinematics of a planar five-bar (independent test reference).

Uses only numpy and pyyaml; nothing from ``linkopt``.

Geometry (rest pose, world coordinates, mm; z = 0 everywhere):
  motors M_l, M_r (grounded revolutes, axis +z), elbows E_l, E_r, tip T.
  Crank lengths l1_s = |E_s - M_s|, rod lengths l2_s = |T - E_s| (s = l, r),
  rest crank angles a0_s = atan2(E_s - M_s).

Circle-circle intersection (centres C1, C2, radii r1, r2), with
  d = |C2 - C1|, u = (C2 - C1)/d, n = (-u_y, u_x),
  a = (r1^2 - r2^2 + d^2) / (2 d),   h = sqrt(r1^2 - a^2),
  P = C1 + a u + s h n,   s = +1 or -1.
Then (C2 - C1) x (P - C1) = s h d, so s is the sign of that 2-D cross product.
No real solution when h^2 < 0, i.e. d > r1 + r2 or d < |r1 - r2| (or d = 0).

Forward (motor angles theta_s, deg, CCW, relative to rest):
  E_s = M_s + l1_s (cos(a0_s + theta_s), sin(a0_s + theta_s))
  T   = intersection of circles (E_l, l2_l), (E_r, l2_r), with
        s = sign((E_r0 - E_l0) x (T0 - E_l0))   (rest branch).
Backward (tip T):
  E_s = intersection of circles (M_s, l1_s), (T, l2_s), with
        s = sign((T0 - M_s) x (E_s0 - M_s))     (rest branch, per leg),
  theta_s = atan2(E_s - M_s) - a0_s, wrapped to (-180, 180].

Body poses: a point with rest coordinates r sits at x + R r, R = Rz(phi),
x = P - R P0 (P0 any body point at rest, P its current position);
quaternion [w, x, y, z] = [cos(phi/2), 0, 0, sin(phi/2)].
  crank_s: phi = theta_s,                          pivot M_s (x = M_s - R M_s)
  rod_s:   phi = angle(T - E_s) - angle(T0 - E_s0), x = T - R T0

Singularity measures (signed sines, from 2-D cross products):
  forward:  (T - E_l) x (T - E_r) / (|T - E_l| |T - E_r|)   -> 0 when rods collinear
  backward: (E_s - M_s) x (T - E_s) / (|E_s - M_s| |T - E_s|) -> 0 when crank s and
            rod s are collinear (|T - M_s| = l1_s + l2_s or |l1_s - l2_s|,
            the workspace boundary).

Vectorization: angle / coordinate arguments may be scalars or broadcastable
arrays; points have a trailing axis of size 2 (positions of poses: 3).
Non-assemblable / unreachable entries are NaN; for a fully scalar call that
is not assemblable / reachable, ``forward`` / ``backward`` return None.
Motor ranges are read (``range_l``, ``range_r``) but never applied.
"""
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
import yaml

__all__ = ["Geometry", "geometry_from_points", "load_geometry", "forward",
           "backward", "tip_jacobian", "static_torques", "forward_singularity_measure",
           "backward_singularity_measure", "forward_singular_points",
           "workspace_boundary_points"]


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _angle(v):
    return np.arctan2(v[..., 1], v[..., 0])


def _wrap_deg(a):
    """Wrap degrees to (-180, 180]."""
    w = np.mod(a + 180.0, 360.0) - 180.0
    return np.where(w == -180.0, 180.0, w)


def _circle_intersection(c1, r1, c2, r2, s):
    """Intersection point of circles (c1, r1), (c2, r2) on side s (see module doc).
    NaN where there is no intersection."""
    dv = c2 - c1
    d = np.hypot(dv[..., 0], dv[..., 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        u = dv / d[..., None]
        a = (r1 ** 2 - r2 ** 2 + d ** 2) / (2 * d)
        h2 = r1 ** 2 - a ** 2
        h = np.sqrt(np.where(h2 >= 0, h2, np.nan))
    n = np.stack([-u[..., 1], u[..., 0]], axis=-1)
    return c1 + a[..., None] * u + (s * h)[..., None] * n


@dataclass(frozen=True)
class Geometry:
    M_l: np.ndarray
    M_r: np.ndarray
    E_l0: np.ndarray
    E_r0: np.ndarray
    T0: np.ndarray
    l1_l: float
    l1_r: float
    l2_l: float
    l2_r: float
    a0_l: float          # rest crank angle, rad
    a0_r: float
    fk_sign: float       # sign((E_r0-E_l0) x (T0-E_l0))
    bk_sign_l: float     # sign((T0-M_l) x (E_l0-M_l))
    bk_sign_r: float     # sign((T0-M_r) x (E_r0-M_r))
    range_l: Optional[Tuple[float, float]] = None   # informational only (deg)
    range_r: Optional[Tuple[float, float]] = None


def geometry_from_points(M_l, M_r, E_l, E_r, T, range_l=None, range_r=None):
    """Geometry from rest-pose points (2- or 3-vectors, z ignored)."""
    M_l, M_r, E_l, E_r, T = (np.asarray(p, float)[:2] for p in (M_l, M_r, E_l, E_r, T))
    sgn = lambda v: float(np.sign(v))
    g = Geometry(M_l, M_r, E_l, E_r, T,
                 float(np.linalg.norm(E_l - M_l)), float(np.linalg.norm(E_r - M_r)),
                 float(np.linalg.norm(T - E_l)), float(np.linalg.norm(T - E_r)),
                 float(_angle(E_l - M_l)), float(_angle(E_r - M_r)),
                 sgn(_cross(E_r - E_l, T - E_l)),
                 sgn(_cross(T - M_l, E_l - M_l)), sgn(_cross(T - M_r, E_r - M_r)),
                 None if range_l is None else tuple(map(float, range_l)),
                 None if range_r is None else tuple(map(float, range_r)))
    if 0.0 in (g.fk_sign, g.bk_sign_l, g.bk_sign_r):
        raise ValueError("rest pose is singular: branch sign undefined")
    return g


def load_geometry(path_or_dict):
    """Geometry from a YAML path, a parsed mechanism dict (with ``joints``), or a
    dict {joint_name: [x, y, z] or {'at': [...]}} for motor_l, motor_r, elbow_l,
    elbow_r, tip."""
    d = path_or_dict
    if not isinstance(d, dict):
        with open(d) as f:
            d = yaml.safe_load(f)
    joints = d.get("joints", d)
    at = lambda j: joints[j]["at"] if isinstance(joints[j], dict) else joints[j]
    rng = lambda j: (joints[j].get("motor", {}) or {}).get("range") \
        if isinstance(joints[j], dict) else None
    return geometry_from_points(at("motor_l"), at("motor_r"), at("elbow_l"),
                                at("elbow_r"), at("tip"), rng("motor_l"), rng("motor_r"))


def _pose(phi, P, P0):
    """(position 3-vector, quaternion [w,x,y,z]) of a body rotated by phi (rad)
    about z, with body point P0 (rest) now at P."""
    c, s = np.cos(phi), np.sin(phi)
    x = P[..., 0] - (c * P0[..., 0] - s * P0[..., 1])
    y = P[..., 1] - (s * P0[..., 0] + c * P0[..., 1])
    z = np.zeros_like(x)
    return {"position": np.stack([x, y, z], -1),
            "quaternion": np.stack([np.cos(phi / 2), z, z, np.sin(phi / 2)], -1)}


def _bodies(g, th_l, th_r, E_l, E_r, T):
    """Body poses; th_* crank rotations (rad)."""
    b = lambda a: np.broadcast_to(a, T.shape)
    return {"crank_l": _pose(th_l, b(g.M_l), b(g.M_l)),
            "crank_r": _pose(th_r, b(g.M_r), b(g.M_r)),
            "rod_l": _pose(_angle(T - E_l) - _angle(g.T0 - g.E_l0), T, b(g.T0)),
            "rod_r": _pose(_angle(T - E_r) - _angle(g.T0 - g.E_r0), T, b(g.T0))}


def forward(g, theta_l_deg, theta_r_deg):
    """Tip from motor angles (deg, relative to rest, CCW), on the rest FK branch.

    Returns {'tip': (...,2), 'elbow_l': (...,2), 'elbow_r': (...,2),
    'bodies': {crank_l|crank_r|rod_l|rod_r: {'position': (...,3),
    'quaternion': (...,4) [w,x,y,z]}}}; NaN where not assemblable,
    None for a non-assemblable scalar call."""
    tl, tr = np.broadcast_arrays(np.radians(np.asarray(theta_l_deg, float)),
                                 np.radians(np.asarray(theta_r_deg, float)))
    E_l = g.M_l + g.l1_l * np.stack([np.cos(g.a0_l + tl), np.sin(g.a0_l + tl)], -1)
    E_r = g.M_r + g.l1_r * np.stack([np.cos(g.a0_r + tr), np.sin(g.a0_r + tr)], -1)
    T = _circle_intersection(E_l, g.l2_l, E_r, g.l2_r, g.fk_sign)
    if tl.ndim == 0 and np.isnan(T).any():
        return None
    return {"tip": T, "elbow_l": E_l, "elbow_r": E_r,
            "bodies": _bodies(g, tl, tr, E_l, E_r, T)}


def backward(g, x, y):
    """Motor angles from tip (x, y) in mm, on the rest BK branch of each leg.

    Returns {'motor_l', 'motor_r': deg relative to rest in (-180, 180],
    'elbow_l', 'elbow_r': (...,2), 'bodies': as in forward}; NaN where
    unreachable, None for an unreachable scalar call."""
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    T = np.stack([x, y], -1)
    Ml, Mr = np.broadcast_to(g.M_l, T.shape), np.broadcast_to(g.M_r, T.shape)
    E_l = _circle_intersection(Ml, g.l1_l, T, g.l2_l, g.bk_sign_l)
    E_r = _circle_intersection(Mr, g.l1_r, T, g.l2_r, g.bk_sign_r)
    tl = _angle(E_l - g.M_l) - g.a0_l
    tr = _angle(E_r - g.M_r) - g.a0_r
    if x.ndim == 0 and (np.isnan(tl) or np.isnan(tr)):
        return None
    return {"motor_l": _wrap_deg(np.degrees(tl)), "motor_r": _wrap_deg(np.degrees(tr)),
            "elbow_l": E_l, "elbow_r": E_r, "bodies": _bodies(g, tl, tr, E_l, E_r, T)}


def tip_jacobian(g, theta_l_deg, theta_r_deg):
    """dT/dtheta (2 x 2, mm per rad) at motor angles (deg), on the rest FK branch.

    Differentiating the rod constraints |T - E_s|^2 = l2_s^2 with E_s moving on its crank,
    dE_s = z x (E_s - M_s) dtheta_s:
        (T - E_s) . dT = (T - E_s) . (z x (E_s - M_s)) dtheta_s,   s = l, r,
    i.e. A dT = B dtheta with A = [(T - E_l)^T; (T - E_r)^T] and B = diag(b_l, b_r):
        dT/dtheta = A^-1 B.
    A is singular when the rods are collinear (forward singularity); b_s = 0 when crank s and
    rod s are collinear (backward singularity, workspace boundary). None if not assemblable."""
    f = forward(g, theta_l_deg, theta_r_deg)
    if f is None:
        return None
    T, El, Er = f["tip"], f["elbow_l"], f["elbow_r"]
    perp = lambda v: np.array([-v[1], v[0]])   # z x v
    A = np.array([T - El, T - Er])
    B = np.diag([(T - El) @ perp(El - g.M_l), (T - Er) @ perp(Er - g.M_r)])
    return np.linalg.solve(A, B)


def static_torques(g, theta_l_deg, theta_r_deg, force):
    """Motor torques (N mm if the geometry is in mm, force in N) that hold ``force`` (2,) at the tip:
    virtual work tau . dtheta + F . dT = 0, so tau = -(dT/dtheta)^T F."""
    J = tip_jacobian(g, theta_l_deg, theta_r_deg)
    return None if J is None else -J.T @ np.asarray(force, float)[:2]


def forward_singularity_measure(g, tip, elbow_l, elbow_r):
    """Signed sine of the angle between the rods; 0 at a forward singularity."""
    a, b = np.asarray(tip) - elbow_l, np.asarray(tip) - elbow_r
    return _cross(a, b) / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1))


def backward_singularity_measure(g, tip, elbow_l, elbow_r):
    """(sin_l, sin_r): signed sine of the crank-rod angle per leg; 0 at a
    backward singularity (workspace boundary)."""
    out = []
    for M, E in ((g.M_l, elbow_l), (g.M_r, elbow_r)):
        a, b = np.asarray(E) - M, np.asarray(tip) - E
        out.append(_cross(a, b) / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1)))
    return tuple(out)


def _fwd_measure_at_tip(g, P):
    bk = backward(g, P[..., 0], P[..., 1])
    return forward_singularity_measure(g, P, bk["elbow_l"], bk["elbow_r"])


def forward_singular_points(g, x_range, y_range, n_lines=41, n_samples=400, iters=60):
    """Points (k,2) of the forward-singular curve inside the box x_range x y_range.

    In tip space, with both legs on their rest BK branch, the forward measure
    changes sign across the curve. Along n_lines horizontal and n_lines vertical
    lines, sign changes between consecutive reachable samples are bisected."""
    pts = []
    xs, ys = np.linspace(*x_range, n_lines), np.linspace(*y_range, n_lines)
    lines = [((x_range[0], yv), (x_range[1], yv)) for yv in ys] + \
            [((xv, y_range[0]), (xv, y_range[1])) for xv in xs]
    for A, B in lines:
        A, B = np.asarray(A, float), np.asarray(B, float)
        t = np.linspace(0.0, 1.0, n_samples)
        m = _fwd_measure_at_tip(g, A + t[:, None] * (B - A))
        idx = np.nonzero(np.isfinite(m[:-1]) & np.isfinite(m[1:]) &
                         (np.sign(m[:-1]) * np.sign(m[1:]) < 0))[0]
        for i in idx:
            lo, hi, mlo = t[i], t[i + 1], m[i]
            for _ in range(iters):
                mid = 0.5 * (lo + hi)
                mm = _fwd_measure_at_tip(g, A + mid * (B - A))
                if np.sign(mm) == np.sign(mlo):
                    lo, mlo = mid, mm
                else:
                    hi = mid
            pts.append(A + 0.5 * (lo + hi) * (B - A))
    return np.array(pts).reshape(-1, 2)


def workspace_boundary_points(g, n_rays=360, r_max=None, iters=60, center=None):
    """Points (k,2) on the boundary of the reachable tip set (both legs' BK
    defined; motor ranges ignored), found by bisecting reachability along rays
    from ``center`` (default T0) to the first loss of reachability.
    At each point one leg's backward measure is ~0."""
    c = g.T0 if center is None else np.asarray(center, float)
    def reach(P):
        b = backward(g, np.atleast_1d(P[..., 0]), np.atleast_1d(P[..., 1]))
        return np.isfinite(b["motor_l"]) & np.isfinite(b["motor_r"])

    if r_max is None:
        r_max = 2 * (max(g.l1_l + g.l2_l, g.l1_r + g.l2_r) + np.linalg.norm(g.M_r - g.M_l))
    pts = []
    for phi in np.linspace(0, 2 * np.pi, n_rays, endpoint=False):
        u = np.array([np.cos(phi), np.sin(phi)])
        r = np.linspace(0, r_max, 2000)
        ok = reach(c + r[:, None] * u)
        if not ok[0] or ok.all():
            continue
        j = int(np.argmin(ok))            # first unreachable sample
        lo, hi = r[j - 1], r[j]
        for _ in range(iters):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if reach(c + mid * u)[0] else (lo, mid)
        pts.append(c + lo * u)
    return np.array(pts).reshape(-1, 2)


if __name__ == "__main__":
    import os
    path = os.path.join(os.path.dirname(__file__), "..", "..", "mechanisms", "five_bar.yaml")
    g = load_geometry(path)
    print(f"l1=({g.l1_l:.6g},{g.l1_r:.6g}) l2=({g.l2_l:.6g},{g.l2_r:.6g}) "
          f"signs fk={g.fk_sign:+.0f} bk=({g.bk_sign_l:+.0f},{g.bk_sign_r:+.0f})")
    ok = True

    def check(name, cond, info=""):
        global ok
        ok &= bool(cond)
        print(f"[{'PASS' if cond else 'FAIL'}] {name} {info}")

    # 1. rest pose
    f0 = forward(g, 0.0, 0.0)
    b0 = backward(g, *g.T0)
    check("forward(0,0) == T0", np.allclose(f0["tip"], g.T0, atol=1e-12), f0["tip"])
    check("backward(T0) == (0,0)", abs(b0["motor_l"]) < 1e-12 and abs(b0["motor_r"]) < 1e-12,
          (float(b0["motor_l"]), float(b0["motor_r"])))
    poses = list(f0["bodies"].values()) + list(b0["bodies"].values())
    check("rest poses identity", all(np.allclose(p["position"], 0, atol=1e-12) and
                                     np.allclose(p["quaternion"], [1, 0, 0, 0]) for p in poses))

    # 2. round trip forward -> backward on a motor grid
    tl, tr = np.meshgrid(np.arange(-150, 151, 5.0), np.arange(-150, 151, 5.0))
    fk = forward(g, tl, tr)
    T = fk["tip"]
    sl, sr = (np.sign(_cross(T - M, E - M)) for M, E in
              ((g.M_l, fk["elbow_l"]), (g.M_r, fk["elbow_r"])))
    sel = np.isfinite(T[..., 0]) & (sl == g.bk_sign_l) & (sr == g.bk_sign_r)
    bl, br = backward_singularity_measure(g, T, fk["elbow_l"], fk["elbow_r"])
    sel &= (np.abs(bl) > 1e-4) & (np.abs(br) > 1e-4)  # acos ill-conditioned at boundary
    bk = backward(g, T[..., 0], T[..., 1])
    err = max(np.abs(_wrap_deg(bk["motor_l"] - tl))[sel].max(),
              np.abs(_wrap_deg(bk["motor_r"] - tr))[sel].max())
    perr = max(np.abs(bk["bodies"][k]["position"] - fk["bodies"][k]["position"])[sel].max()
               for k in fk["bodies"])
    check("round trip FK->BK", err < 1e-9 and perr < 1e-9,
          f"({sel.sum()} of {sel.size} grid points on rest branches; "
          f"max angle err {err:.2e} deg, pose err {perr:.2e} mm)")
    # body poses move every rest point of the body to its current place
    Rz = lambda q: 2 * np.arctan2(q[..., 3], q[..., 0])
    def moved(p, P0):
        c, s_ = np.cos(Rz(p["quaternion"])), np.sin(Rz(p["quaternion"]))
        return p["position"][..., :2] + np.stack([c * P0[0] - s_ * P0[1], s_ * P0[0] + c * P0[1]], -1)
    B = fk["bodies"]
    perr = max(np.abs(v)[sel].max() for v in (
        moved(B["crank_l"], g.E_l0) - fk["elbow_l"], moved(B["crank_r"], g.E_r0) - fk["elbow_r"],
        moved(B["rod_l"], g.E_l0) - fk["elbow_l"], moved(B["rod_r"], g.E_r0) - fk["elbow_r"],
        moved(B["rod_l"], g.T0) - T, moved(B["rod_r"], g.T0) - T,
        moved(B["crank_l"], g.M_l) - g.M_l))
    check("body poses consistent with joint points", perr < 1e-9, f"(max err {perr:.1e} mm)")
    # and BK -> FK on a tip grid (target box); tips on the rest FK side must be reproduced
    X, Y = np.meshgrid(np.linspace(-30, 30, 31), np.linspace(70, 110, 21))
    P = np.stack([X, Y], -1)
    bk = backward(g, X, Y)
    fk = forward(g, bk["motor_l"], bk["motor_r"])
    side = np.sign(_cross(bk["elbow_r"] - bk["elbow_l"], P - bk["elbow_l"])) == g.fk_sign
    e2 = np.abs(fk["tip"] - P)[side].max()
    check("round trip BK->FK", e2 < 1e-9,
          f"({side.sum()} of {X.size} box points reachable on rest FK side, max err {e2:.1e} mm)")

    # 3. forward singularity: symmetric spread theta_l = t, theta_r = -t
    lo, hi = 0.0, 90.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if forward(g, mid, -mid) is not None else (lo, mid)
    vals = []
    for eps in (1e-1, 1e-3, 1e-5, 1e-7):
        f = forward(g, lo - eps, -(lo - eps))
        vals.append(abs(float(forward_singularity_measure(g, f["tip"], f["elbow_l"], f["elbow_r"]))))
    check("forward measure -> 0 (rods collinear)",
          all(a > b for a, b in zip(vals, vals[1:])) and vals[-1] < 1e-3,
          f"t*={lo:.9f} deg: " + ", ".join(f"{v:.1e}" for v in vals))
    for box in (((-30, 30), (70, 110)), ((-60, 60), (20, 110))):
        fs = forward_singular_points(g, *box)
        fsm = np.abs(_fwd_measure_at_tip(g, fs)).max() if len(fs) else 0.0
        check("forward-singular curve points", fsm < 1e-9,
              f"box {box}: {len(fs)} points, max |measure| {fsm:.1e}"
              + (f", y in [{fs[:, 1].min():.2f}, {fs[:, 1].max():.2f}]" if len(fs) else ""))

    # 4. backward singularity: tip along a ray towards the left leg's outer circle
    u = np.array([1.0, 1.0]) / np.sqrt(2)
    R = g.l1_l + g.l2_l
    vals = []
    for eps in (1e-1, 1e-3, 1e-5, 1e-7):
        P = g.M_l + (R - eps) * u
        b = backward(g, *P)
        vals.append(abs(float(backward_singularity_measure(g, P, b["elbow_l"], b["elbow_r"])[0])))
    check("backward measure -> 0 (crank/rod collinear)",
          all(a > b for a, b in zip(vals, vals[1:])) and vals[-1] < 1e-3,
          ", ".join(f"{v:.1e}" for v in vals))
    wb = workspace_boundary_points(g, n_rays=90)
    bk = backward(g, wb[:, 0], wb[:, 1])
    bm = np.minimum(*(np.abs(v) for v in backward_singularity_measure(g, wb, bk["elbow_l"], bk["elbow_r"])))
    check("workspace boundary points", len(wb) > 0 and bm.max() < 1e-5,
          f"({len(wb)} points, max min-leg |measure| {bm.max():.1e})")
    print("ALL PASS" if ok else "SOME CHECKS FAILED")
    raise SystemExit(0 if ok else 1)
