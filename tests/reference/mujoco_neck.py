"""Independent MuJoCo reference for the forward kinematics of ``neck_2dof.yaml``.

This module deliberately does NOT import ``linkopt``.  It parses the YAML file
itself, writes an MJCF model (kinematic tree + equality ``connect`` constraints
between sites at the ball joints), and solves the loop closure for given motor
angles by continuation + Gauss-Newton on ``qpos`` (no time stepping).

Model construction (all body frames at the world origin with identity
orientation at qpos = 0, so MuJoCo's ``xpos``/``xquat`` follow the file's
pose convention: a point with rest-world coordinates r sits at x + R(q) r):

* revolute joint  -> one ``hinge`` at ``at`` about ``axis``.
* universal joint -> intermediate near-massless body with a hinge about the
  first axis, child body with a hinge about the second axis, so that
  R_parent^T R_child = Rot(first, t) Rot(second, u).  If the tree traverses
  the joint from A to B (file order) the hinges are (a0, a1) with angles
  (theta0, theta1); if it traverses B to A they are (a1, a0) with angles
  (-theta1, -theta0), since (Rot(a0,t0) Rot(a1,t1))^T = Rot(a1,-t1) Rot(a0,-t0).
* spherical joints close the loops: ``<connect site1 site2>`` between a site
  on each of the two bodies at the ball centre.

Units: the MJCF is written in metres (file mm / 1000); results are in mm/deg.
"""
from __future__ import annotations

import math
from collections import deque

import mujoco
import numpy as np
import yaml

MM = 1e-3  # file length unit (mm) -> metres
TOL_M = 1e-12  # Gauss-Newton convergence on max |residual| (metres)


# --------------------------------------------------------------------------
# YAML -> MJCF
# --------------------------------------------------------------------------
def _fmt(v):
    return " ".join(repr(float(x)) for x in v)


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


class _Model:
    """MJCF built from the YAML plus bookkeeping for the solver."""

    def __init__(self, spec: dict):
        self.spec = spec
        bodies = list(spec["bodies"])
        ground = spec["ground"]
        joints = spec["joints"]
        self.joints = joints

        # Spanning tree over revolute/universal joints (BFS from ground);
        # every joint not in the tree closes a loop and must be spherical.
        adj = {b: [] for b in bodies}
        for jn, j in joints.items():
            if j["type"] in ("revolute", "universal"):
                a, b = j["bodies"]
                adj[a].append((jn, b))
                adj[b].append((jn, a))
        parent = {ground: None}
        order = []  # (joint_name, parent_body, child_body)
        q = deque([ground])
        while q:
            p = q.popleft()
            for jn, c in adj[p]:
                if c not in parent:
                    parent[c] = p
                    order.append((jn, p, c))
                    q.append(c)
        missing = set(bodies) - set(parent)
        if missing:
            raise ValueError(f"bodies not reachable through tree joints: {missing}")
        tree_joints = {jn for jn, _, _ in order}
        self.loops = [jn for jn in joints if jn not in tree_joints]
        for jn in self.loops:
            if joints[jn]["type"] != "spherical":
                raise NotImplementedError(f"loop-closing joint {jn} must be spherical")

        # Build nested XML.  mjcf_name of a file body == its name; ground == world.
        children = {b: [] for b in bodies}
        for jn, p, c in order:
            children[p].append((jn, c))

        inertial = '<inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>'
        self.hinges = {}  # file joint -> list of (mjcf hinge name, sign, angle index)

        def site_xml(body):
            out = []
            for jn in self.loops:
                j = joints[jn]
                if body in j["bodies"]:
                    k = j["bodies"].index(body)
                    p = np.asarray(j["at"], float) * MM
                    out.append(f'<site name="{jn}_{k}" pos="{_fmt(p)}" size="0.001"/>')
            return out

        def body_xml(jn, p, c, indent):
            j = joints[jn]
            at = np.asarray(j["at"], float) * MM
            forward = j["bodies"][0] == p  # traversed A -> B as in the file
            pad = "  " * indent
            lines = []
            if j["type"] == "revolute":
                ax = _unit(j["axis"])
                name = f"{jn}"
                self.hinges[jn] = [(name, 1.0 if forward else -1.0, 0)]
                lines.append(f'{pad}<body name="{c}" pos="0 0 0">')
                lines.append(f"{pad}  {inertial}")
                lines.append(f'{pad}  <joint name="{name}" type="hinge" pos="{_fmt(at)}" axis="{_fmt(ax)}"/>')
                close = [f"{pad}</body>"]
                inner_pad = pad + "  "
            else:  # universal
                a0, a1 = (_unit(a) for a in j["axes"])
                if forward:
                    seq = [(a0, 1.0, 0), (a1, 1.0, 1)]
                else:
                    seq = [(a1, -1.0, 1), (a0, -1.0, 0)]
                n0, n1 = f"{jn}_h{seq[0][2]}", f"{jn}_h{seq[1][2]}"
                self.hinges[jn] = [(n0, seq[0][1], seq[0][2]), (n1, seq[1][1], seq[1][2])]
                lines.append(f'{pad}<body name="{jn}_mid" pos="0 0 0">')
                lines.append(f"{pad}  {inertial}")
                lines.append(f'{pad}  <joint name="{n0}" type="hinge" pos="{_fmt(at)}" axis="{_fmt(seq[0][0])}"/>')
                lines.append(f'{pad}  <body name="{c}" pos="0 0 0">')
                lines.append(f"{pad}    {inertial}")
                lines.append(f'{pad}    <joint name="{n1}" type="hinge" pos="{_fmt(at)}" axis="{_fmt(seq[1][0])}"/>')
                close = [f"{pad}  </body>", f"{pad}</body>"]
                inner_pad = pad + "    "
            lines += [inner_pad + s for s in site_xml(c)]
            for jn2, c2 in children[c]:
                lines += body_xml(jn2, c, c2, len(inner_pad) // 2)
            return lines + close

        wb = ["  " * 2 + s for s in site_xml(ground)]
        for jn, c in children[ground]:
            wb += body_xml(jn, ground, c, 2)
        eq = [f'    <connect name="{jn}" site1="{jn}_0" site2="{jn}_1"/>' for jn in self.loops]
        self.xml = "\n".join(
            [
                '<mujoco model="neck_reference">',
                '  <compiler angle="radian" autolimits="true"/>',
                '  <option gravity="0 0 0"><flag contact="disable"/></option>',
                "  <worldbody>",
                *wb,
                "  </worldbody>",
                "  <equality>",
                *eq,
                "  </equality>",
                "</mujoco>",
            ]
        )
        self.m = mujoco.MjModel.from_xml_string(self.xml)
        self.d = mujoco.MjData(self.m)
        m = self.m
        assert m.nq == m.nv, "only hinge joints expected"

        self.motors = [jn for jn, j in joints.items() if "motor" in j]
        for jn in self.motors:
            if joints[jn]["type"] != "revolute" or jn not in self.hinges:
                raise NotImplementedError(f"motor {jn} must be a revolute tree joint")
        motor_dofs = {m.jnt_dofadr[self._jid(self.hinges[jn][0][0])] for jn in self.motors}
        self.free_dofs = np.array([i for i in range(m.nv) if i not in motor_dofs], int)
        self.site_pairs = [
            (mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{jn}_0"),
             mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{jn}_1"))
            for jn in self.loops
        ]

    def _jid(self, name):
        i = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_JOINT, name)
        if i < 0:
            raise KeyError(name)
        return i

    def qadr(self, hinge_name):
        return self.m.jnt_qposadr[self._jid(hinge_name)]

    # ------------------------------------------------------------------
    def residual_and_jac(self):
        """Own residual (site1 - site2, metres) and its Jacobian wrt qvel."""
        m, d = self.m, self.d
        mujoco.mj_fwdPosition(m, d)
        r = np.zeros(3 * len(self.site_pairs))
        J = np.zeros((3 * len(self.site_pairs), m.nv))
        j1 = np.zeros((3, m.nv))
        j2 = np.zeros((3, m.nv))
        for k, (s1, s2) in enumerate(self.site_pairs):
            r[3 * k:3 * k + 3] = d.site_xpos[s1] - d.site_xpos[s2]
            mujoco.mj_jacSite(m, d, j1, None, s1)
            mujoco.mj_jacSite(m, d, j2, None, s2)
            J[3 * k:3 * k + 3] = j1 - j2
        return r, J

    def efc_equality_residual(self):
        """Cross-check: MuJoCo's own equality constraint violation (metres)."""
        mujoco.mj_fwdPosition(self.m, self.d)
        mask = self.d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        return np.asarray(self.d.efc_pos)[mask].copy()

    def gauss_newton(self, max_iter=50):
        fd = self.free_dofs
        r = None
        polish = 0
        for _ in range(max_iter):
            r, J = self.residual_and_jac()
            if np.max(np.abs(r)) < TOL_M:
                polish += 1
                if polish > 1:  # one extra step after tolerance: ~machine precision
                    return r
            dq = np.linalg.lstsq(J[:, fd], -r, rcond=None)[0]
            self.d.qpos[fd] += dq  # hinge-only model: qpos == qvel coordinates
        r, _ = self.residual_and_jac()
        if np.max(np.abs(r)) > 1e-9:
            raise RuntimeError(f"Gauss-Newton did not converge, |r|={np.max(np.abs(r)):.3e} m")
        return r


def build_model(yaml_path) -> _Model:
    with open(yaml_path) as f:
        spec = yaml.safe_load(f)
    return _Model(spec)


# --------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------
def neck_fk_mujoco(yaml_path, motors_deg: dict, steps=None, _model=None) -> dict:
    """Forward kinematics of the neck mechanism by MuJoCo.

    motors_deg: {"motor_l": deg, "motor_r": deg} (missing motors = 0).
    steps: continuation steps from rest; default ceil(max|motor| / 0.5 deg), >= 1.
    Returns {"pitch", "roll" (deg), "bodies": {name: {"position" mm,
    "quaternion" [w,x,y,z]}}, "residual" (max constraint violation, mm)}.
    """
    M = _model if _model is not None else build_model(yaml_path)
    m, d = M.m, M.d
    unknown = set(motors_deg) - set(M.motors)
    if unknown:
        raise KeyError(f"unknown motors {unknown}")
    target = {jn: math.radians(float(motors_deg.get(jn, 0.0))) for jn in M.motors}
    if steps is None:
        big = max([abs(v) for v in target.values()] + [0.0])
        steps = max(1, math.ceil(big / math.radians(0.5)))
    mujoco.mj_resetData(m, d)  # qpos = 0: assembled rest pose
    d.qpos[:] = 0.0
    r = M.gauss_newton()
    for s in range(1, steps + 1):
        t = s / steps
        for jn, val in target.items():
            name, sign, _ = M.hinges[jn][0]
            d.qpos[M.qadr(name)] = sign * t * val
        r = M.gauss_newton()

    ee = M.spec.get("end_effector", {})
    out = {}
    for var in ("pitch", "roll"):
        e = ee[var]
        for name, sign, idx in M.hinges[e["joint"]]:
            if idx == e.get("angle", 0):
                out[var] = math.degrees(sign * d.qpos[M.qadr(name)])
    bodies = {}
    for b in M.spec["bodies"]:
        if b == M.spec["ground"]:
            continue
        bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b)
        bodies[b] = {
            "position": (d.xpos[bid] / MM).tolist(),
            "quaternion": d.xquat[bid].tolist(),
        }
    out["bodies"] = bodies
    out["residual"] = float(np.max(np.abs(r)) / MM) if r.size else 0.0
    return out


# --------------------------------------------------------------------------
# self-check
# --------------------------------------------------------------------------
def _quat_to_mat(q):
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _rot(axis, ang):
    a = _unit(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(ang) * K + (1 - math.cos(ang)) * K @ K


def _geometric_check(spec, res):
    """Independent numpy checks of a solved pose.  Returns max error (mm or -)."""
    J = spec["joints"]
    B = res["bodies"]
    pose = {b: (np.array(v["position"]), _quat_to_mat(v["quaternion"])) for b, v in B.items()}
    pose[spec["ground"]] = (np.zeros(3), np.eye(3))
    world = lambda b, r: pose[b][0] + pose[b][1] @ np.asarray(r, float)
    errs = {}
    # every joint's location coincides on both of its bodies
    for jn, j in J.items():
        a, b = j["bodies"]
        errs[f"coincide {jn} (mm)"] = np.linalg.norm(world(a, j["at"]) - world(b, j["at"]))
    # rod length (ball -> hinge) preserved, using crank for the ball and head for the hinge
    for side in ("l", "r"):
        ball, hinge = J[f"ball_{side}"], J[f"hinge_{side}"]
        L0 = np.linalg.norm(np.subtract(hinge["at"], ball["at"]))
        L = np.linalg.norm(world("head", hinge["at"]) - world(f"crank_{side}", ball["at"]))
        errs[f"rod_{side} length (mm)"] = abs(L - L0)
    # universal perpendicularity R_A a0 . R_B a1 = 0 and full composition check
    for jn in ("neck", "hinge_l", "hinge_r"):
        j = J[jn]
        a, b = j["bodies"]
        a0, a1 = (_unit(x) for x in j["axes"])
        errs[f"perp {jn}"] = abs(np.dot(pose[a][1] @ a0, pose[b][1] @ a1))
        # angles from R_rel = Rot(a0,t0) Rot(a1,t1) for the x/y axes of this file
        Rrel = pose[a][1].T @ pose[b][1]
        t0 = math.atan2(Rrel[2, 1], Rrel[1, 1])
        t1 = math.atan2(Rrel[0, 2], Rrel[0, 0])
        errs[f"compose {jn}"] = np.max(np.abs(Rrel - _rot(a0, t0) @ _rot(a1, t1)))
    # neck angles agree with the head rotation; crank rotations = Rot(x, motor)
    Rh = _rot(J["neck"]["axes"][0], math.radians(res["pitch"])) @ _rot(
        J["neck"]["axes"][1], math.radians(res["roll"]))
    errs["head R vs pitch/roll"] = np.max(np.abs(Rh - pose["head"][1]))
    for k, v in errs.items():
        print(f"    {k:24s} {v:.3e}")
    return max(errs.values())


def _main():
    import os
    import sys

    here = os.path.dirname(os.path.abspath(__file__))
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        here, "..", "..", "mechanisms", "neck_2dof.yaml")
    with open(path) as f:
        spec = yaml.safe_load(f)
    M = build_model(path)
    ok = True

    def check(name, cond):
        nonlocal ok
        ok &= bool(cond)
        print(f"[{'PASS' if cond else 'FAIL'}] {name}")

    # rest pose: raw MuJoCo at qpos = 0
    mujoco.mj_resetData(M.m, M.d)
    mujoco.mj_fwdPosition(M.m, M.d)
    xe = np.max(np.abs(M.d.xpos))
    qe = np.max(np.abs(M.d.xquat - np.array([1.0, 0, 0, 0])))
    print(f"rest: max|xpos|={xe:.1e} m, max|xquat-1|={qe:.1e}, "
          f"efc eq residual={np.max(np.abs(M.efc_equality_residual())):.1e} m")
    check("rest qpos=0: all xpos zero, xquat identity, constraints satisfied",
          xe < 1e-15 and qe < 1e-15 and np.max(np.abs(M.efc_equality_residual())) < 1e-15)
    res = neck_fk_mujoco(path, {"motor_l": 0.0, "motor_r": 0.0}, _model=M)
    check(f"rest via API: pitch={res['pitch']:.1e} roll={res['roll']:.1e}",
          abs(res["pitch"]) < 1e-12 and abs(res["roll"]) < 1e-12)

    for ml, mr in [(20.0, 20.0), (15.0, -10.0), (-30.0, 10.0)]:
        res = neck_fk_mujoco(path, {"motor_l": ml, "motor_r": mr}, _model=M)
        efc = np.max(np.abs(M.efc_equality_residual())) / MM
        print(f"motors=({ml:+g},{mr:+g}) deg -> pitch={res['pitch']:+.9f} roll={res['roll']:+.9f} deg,"
              f" residual={res['residual']:.2e} mm (MuJoCo efc_pos {efc:.2e} mm)")
        for b, v in res["bodies"].items():
            print(f"    {b:8s} x=[{', '.join(f'{c:+.6f}' for c in v['position'])}] "
                  f"q=[{', '.join(f'{c:+.9f}' for c in v['quaternion'])}]")
        check("  loop closure residual < 1e-9 mm", res["residual"] < 1e-9 and efc < 1e-9)
        g = _geometric_check(spec, res)
        check("  geometric checks < 1e-9", g < 1e-9)
        # crank orientation = Rot(axis, motor)
        for jn, side, val in (("motor_l", "crank_l", ml), ("motor_r", "crank_r", mr)):
            Rc = _quat_to_mat(res["bodies"][side]["quaternion"])
            e = np.max(np.abs(Rc - _rot(spec["joints"][jn]["axis"], math.radians(val))))
            check(f"  {side} rotation = Rot(axis, {val:g} deg)  ({e:.1e})", e < 1e-12)
        if ml == mr:
            check(f"  symmetric motors -> roll = {res['roll']:.2e} deg ~ 0", abs(res["roll"]) < 1e-9)
        # path independence: different continuation step count gives same answer
        res2 = neck_fk_mujoco(path, {"motor_l": ml, "motor_r": mr}, steps=7, _model=M)
        dd = max(abs(res2["pitch"] - res["pitch"]), abs(res2["roll"] - res["roll"]))
        check(f"  steps=7 gives the same pitch/roll ({dd:.1e} deg)", dd < 1e-9)

    print("ALL PASS" if ok else "SOME CHECKS FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(_main())
