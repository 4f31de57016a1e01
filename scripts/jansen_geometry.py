"""Rest-pose joint coordinates of Theo Jansen's leg from his link lengths ("holy numbers").

Used to write ``mechanisms/jansen_2motor.yaml``; not part of the linkopt package.
Coordinates in mm, crank centre O at the origin, the main pivot A at (-a, -l).
Each joint is a circle intersection on the standard assembly branch:

  M = O + m (cos θ, sin θ)           crank tip
  B = circles (M, j) ∩ (A, b), upper  top of the rocker triangle A-B-D
  C = circles (M, k) ∩ (A, c), lower  knee, on link c from A
  D = circles (B, e) ∩ (A, d), left   outer corner of triangle A-B-D
  E = circles (D, f) ∩ (C, g), left   upper corner of the foot triangle C-E-F
  F = circles (E, h) ∩ (C, i), lower  the foot

Run ``python scripts/jansen_geometry.py [crank angle in degrees]``; with
``--yaml`` it prints the ``joints:`` block of ``mechanisms/jansen_2motor.yaml``
(the main pivot A on a second crank whose motor sits 15 mm straight above A).
"""

from __future__ import annotations

import math
import sys

HOLY = dict(a=38.0, b=41.5, c=39.3, d=40.1, e=55.8, f=39.4, g=36.7, h=65.7, i=49.0, j=50.0, k=61.9, l=7.8, m=15.0)


def circles(p, r, q, s, pick):
    """Intersections of circle (p, r) and circle (q, s); ``pick(list) -> point``."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    d = math.hypot(dx, dy)
    if not abs(r - s) < d < r + s:
        raise ValueError(f"circles do not intersect (d={d:.3f}, r={r}, s={s})")
    a = (r * r - s * s + d * d) / (2 * d)
    h = math.sqrt(max(r * r - a * a, 0.0))
    mx, my = p[0] + a * dx / d, p[1] + a * dy / d
    return pick([(mx + h * dy / d, my - h * dx / d), (mx - h * dy / d, my + h * dx / d)])


def upper(pts):
    return max(pts, key=lambda t: t[1])


def lower(pts):
    return min(pts, key=lambda t: t[1])


def left(pts):
    return min(pts, key=lambda t: t[0])


def leg(theta_deg: float = 0.0, L: dict = HOLY, A=None) -> dict:
    """Joint coordinates of the leg at crank angle ``theta_deg`` (A may be moved, e.g. onto a second crank)."""
    O = (0.0, 0.0)
    A = (-L["a"], -L["l"]) if A is None else A
    t = math.radians(theta_deg)
    M = (O[0] + L["m"] * math.cos(t), O[1] + L["m"] * math.sin(t))
    B = circles(M, L["j"], A, L["b"], upper)
    C = circles(M, L["k"], A, L["c"], lower)
    D = circles(B, L["e"], A, L["d"], left)
    E = circles(D, L["f"], C, L["g"], left)
    F = circles(E, L["h"], C, L["i"], lower)
    return dict(O=O, A=A, M=M, B=B, C=C, D=D, E=E, F=F)


JOINTS = [  # name, bodies, point
    ("motor", "ground, crank", "O"), ("motor2", "ground, crank2", "P"),
    ("crank_j", "crank, link_j", "M"), ("crank_k", "crank, link_k", "M"),
    ("pivot_rocker", "crank2, rocker", "A"), ("pivot_c", "crank2, link_c", "A"),
    ("top", "link_j, rocker", "B"), ("knee", "link_k, link_c", "C"), ("knee_foot", "link_c, foot", "C"),
    ("hip", "rocker, link_f", "D"), ("ankle", "link_f, foot", "E"),
]


def yaml_joints(theta_deg: float = 0.0, crank2=(0.0, 15.0)) -> str:
    pts = dict(leg(theta_deg))
    pts["P"] = (pts["A"][0] + crank2[0], pts["A"][1] + crank2[1])
    lines = ["joints:"]
    for name, bodies, p in JOINTS:
        x, y = pts[p]
        lines.append(f"  {name + ':':13s} {{type: revolute, bodies: [{bodies}], at: [{x:.4f}, {y:.4f}, 0], "
                     f"axis: [0, 0, 1]}}  # {p}")
    x, y = pts["F"]
    lines.append(f"# foot F: [{x:.4f}, {y:.4f}, 0]")
    return "\n".join(lines)


def main(argv):
    if "--yaml" in argv:
        argv = [a for a in argv if a != "--yaml"]
        print(yaml_joints(float(argv[1]) if len(argv) > 1 else 0.0))
        return
    theta = float(argv[1]) if len(argv) > 1 else 0.0
    pts = leg(theta)
    for k, (x, y) in pts.items():
        print(f"{k}: [{x:.4f}, {y:.4f}, 0]")
    # sanity: every link length is the holy number
    dist = lambda p, q: math.hypot(p[0] - q[0], p[1] - q[1])
    L = HOLY
    for (p, q, n) in [("M", "B", "j"), ("A", "B", "b"), ("M", "C", "k"), ("A", "C", "c"), ("B", "D", "e"),
                      ("A", "D", "d"), ("D", "E", "f"), ("C", "E", "g"), ("E", "F", "h"), ("C", "F", "i"),
                      ("O", "M", "m")]:
        assert abs(dist(pts[p], pts[q]) - L[n]) < 1e-9, (p, q, n)


if __name__ == "__main__":
    main(sys.argv)
