# Test fixture (tests/test_verdicts.py, tests/test_mobility.py): the ideal agile eye over a ±45 deg box,
# whose 8 edge targets are singularity-limited; mechanisms/spherical_wrist.yaml is a bent-leg wrist over ±35 deg.
linkopt: 1
name: spherical-wrist
description: >
  Agile-eye-like spherical wrist. Three legs of three revolute joints whose axes
  all pass through the centre (0, 0, 0): a grounded motor about x, y or z, a
  proximal link to an elbow, a distal link to the platform; at rest each leg's
  three axes are mutually orthogonal (the isotropic home pose). The end-effector
  variables are the platform's roll, pitch and yaw (Z-Y-X angles about the world
  axes). The elbow joints sit at the centre, so turning their axes (design
  parameter elbow_tilt, each about a world axis) keeps every axis through it.
  What the initial design gets wrong, as check says it: 8 targets of the 45 deg
  box (4 corners, 4 mid-edges) are singularity-limited: the closed-form IK
  reaches them and so does solve --ee, but only with f_sing 10.7 to 14 above
  alpha- 10.5 (twice that of the well-conditioned rest pose); none is out of
  reach.
units: {length: mm, angle: deg}
bodies: [ground, proximal_a, distal_a, proximal_b, distal_b, proximal_c, distal_c, platform]
ground: ground
joints:
  motor_a: {type: revolute, bodies: [ground, proximal_a], at: [80, 0, 0], axis: [1, 0, 0], motor: {range: [-120, 120]}}
  elbow_a: {type: revolute, bodies: [proximal_a, distal_a], at: [0, 0, 0], axis: [0, 1, 0]}
  wrist_a: {type: revolute, bodies: [distal_a, platform], at: [0, 0, 80], axis: [0, 0, 1]}
  motor_b: {type: revolute, bodies: [ground, proximal_b], at: [0, 80, 0], axis: [0, 1, 0], motor: {range: [-120, 120]}}
  elbow_b: {type: revolute, bodies: [proximal_b, distal_b], at: [0, 0, 0], axis: [0, 0, 1]}
  wrist_b: {type: revolute, bodies: [distal_b, platform], at: [80, 0, 0], axis: [1, 0, 0]}
  motor_c: {type: revolute, bodies: [ground, proximal_c], at: [0, 0, 80], axis: [0, 0, 1], motor: {range: [-120, 120]}}
  elbow_c: {type: revolute, bodies: [proximal_c, distal_c], at: [0, 0, 0], axis: [1, 0, 0]}
  wrist_c: {type: revolute, bodies: [distal_c, platform], at: [0, 80, 0], axis: [0, 1, 0]}
end_effector:
  roll:  {body: platform, rotation: roll,  range: [-45, 45]}
  pitch: {body: platform, rotation: pitch, range: [-45, 45]}
  yaw:   {body: platform, rotation: yaw,   range: [-45, 45]}
design:
  elbow_tilt: {value: 0, bounds: [-20, 20], moves: [{joint: elbow_a, field: axis.rx}, {joint: elbow_b, field: axis.ry}, {joint: elbow_c, field: axis.rz}]}
