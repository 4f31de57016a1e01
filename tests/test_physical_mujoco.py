"""The exported solid parts are linkopt's capsules (issue 22): MuJoCo's own collision distances
(``mj_geomDistance``) between the exported geoms, posed at linkopt's FK states, are linkopt's clearances."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from linkopt.analysis import clearance
from linkopt.io import mjcf_document, parse_mechanism
from linkopt.kinematics import solve_forward_path
from linkopt.model.geometry import capsule_set

mujoco = pytest.importorskip("mujoco")

ROOT = Path(__file__).resolve().parents[1]
FIVE = (ROOT / "mechanisms" / "five_bar.yaml").read_text(encoding="utf-8")
SOLID = FIVE + """geometry:
  crank_l: {radius: 4}
  crank_r: {radius: 4}
  rod_l:   {radius: 3, offset: [0, 0, 8]}
  rod_r:   {radius: 3, offset: [0, 0, 16]}
  ground:  {radius: 5, capsules: [[[-60, 40, 0], [-20, 40, 0], 5], [motor_r, [60, -20, 0], 3]]}
clearance: {min: 2, ignore: [[crank_l, rod_r]]}
"""


def _yaw(q) -> float:
    return 2.0 * float(np.arctan2(q[3], q[0]))


def test_mujoco_geom_distances_are_linkopts_clearances(tmp_path):
    mech = parse_mechanism(SOLID, "solid.yaml")
    xml, _ = mjcf_document(mech)
    (tmp_path / "solid.xml").write_text(xml)
    m = mujoco.MjModel.from_xml_path(str(tmp_path / "solid.xml"))
    d = mujoco.MjData(m)
    cs = capsule_set(mech)
    names = []
    for k, b in enumerate(cs.body):  # BODY_part_K, K counting the body's capsules in order
        body = mech.body_name(int(b))
        names.append(f"{body}_part_{sum(1 for j in range(k) if cs.body[j] == b)}")
    geom = [m.geom(n).id for n in names]
    rng = np.random.default_rng(5)
    worst, seen = 0.0, set()
    for _ in range(15):
        res = solve_forward_path(mech, np.radians(rng.uniform(-60, 60, 2)))
        if not res.success:
            continue
        s = res.x
        yaw = {mech.ground: 0.0, **{n: _yaw(s.quaternions[i]) for i, n in enumerate(mech.bodies)}}
        for j in mech.joints:  # the tree's hinges: qpos is the joint's angle φ_B − φ_A (the tip is cut)
            if j.name in [m.joint(i).name for i in range(m.njnt)]:
                d.qpos[m.joint(j.name).qposadr[0]] = yaw[mech.body_name(j.body_b)] - yaw[mech.body_name(j.body_a)]
        mujoco.mj_kinematics(m, d)
        for i, n in enumerate(mech.bodies):  # MuJoCo's bodies sit where linkopt's do
            np.testing.assert_allclose(d.xpos[m.body(n).id], s.positions[i], atol=1e-12)
        dist = np.array([mujoco.mj_geomDistance(m, d, geom[a], geom[b], 1.0, None) for a, b in cs.pairs])
        c = clearance(mech, s)
        i = int(np.argmin(dist))
        worst = max(worst, abs(dist[i] - c.value) / mech.reference_length)
        assert {mech.body_name(int(x)) for x in cs.body_pairs[i]} == {mech.body_name(x) for x in c.bodies}
        seen.add(tuple(sorted(mech.body_name(x) for x in c.bodies)))
    assert worst <= 1e-9, worst
    assert len(seen) >= 2  # more than one pair was the closest: not a single case
