linkopt: 1
name: spherical-wrist
description: >
  Agile-eye-like spherical wrist. Three legs of three revolute joints whose axes
  all pass through the centre (0, 0, 0): a grounded motor about x, y or z, a
  proximal link to an elbow, a distal link to the platform. In the agile eye
  each leg's three axes are mutually orthogonal at rest (the isotropic home
  pose); in this design the elbow axes are turned 20 deg about their motor axes
  (elbow_tilt = 20), so that each distal link spans 70 deg instead of 90 (a
  more compact leg). The end-effector variables are the platform's roll, pitch
  and yaw (Z-Y-X angles about the world axes), each over +-35 deg. What the
  initial design gets wrong, as check says it: 4 targets of the box, three
  corners (-35, -35, 35), (-35, 35, -35), (35, -35, -35) and the mid-edge
  (35, 0, -35), are singularity-limited: the closed-form IK reaches them and so does solve --ee,
  but only with f_sing 11.5 to 13.8 above alpha- 10.9 (twice that of the rest
  pose); none is out of reach. The elbow and platform joints all sit at the
  centre, so turning their axes about world axes keeps every axis through it;
  design parameters: elbow_tilt (each elbow axis about its motor axis),
  elbow_lean (about the leg's platform axis), and the platform axes' turn and
  lean. No fabrication tolerance is given: an error in any joint location takes
  its axis off the common centre, and a rigid wrist whose nine axes do not meet
  in one point cannot move at all (it binds; only compliance lets a built one
  work), which a rigid-body certificate cannot judge.
units: {length: mm, angle: deg}
bodies: [ground, proximal_a, distal_a, proximal_b, distal_b, proximal_c, distal_c, platform]
ground: ground
joints:
  motor_a: {type: revolute, bodies: [ground, proximal_a], at: [80, 0, 0], axis: [1, 0, 0], motor: {range: [-120, 120]}}
  elbow_a: {type: revolute, bodies: [proximal_a, distal_a], at: [0, 0, 0], axis: [0, 0.939692620786, 0.342020143326]}
  wrist_a: {type: revolute, bodies: [distal_a, platform], at: [0, 0, 0], axis: [0, 0, 1]}
  motor_b: {type: revolute, bodies: [ground, proximal_b], at: [0, 80, 0], axis: [0, 1, 0], motor: {range: [-120, 120]}}
  elbow_b: {type: revolute, bodies: [proximal_b, distal_b], at: [0, 0, 0], axis: [0.342020143326, 0, 0.939692620786]}
  wrist_b: {type: revolute, bodies: [distal_b, platform], at: [0, 0, 0], axis: [1, 0, 0]}
  motor_c: {type: revolute, bodies: [ground, proximal_c], at: [0, 0, 80], axis: [0, 0, 1], motor: {range: [-120, 120]}}
  elbow_c: {type: revolute, bodies: [proximal_c, distal_c], at: [0, 0, 0], axis: [0.939692620786, 0.342020143326, 0]}
  wrist_c: {type: revolute, bodies: [distal_c, platform], at: [0, 0, 0], axis: [0, 1, 0]}
end_effector:
  roll: {body: platform, rotation: roll, range: [-35, 35]}
  pitch: {body: platform, rotation: pitch, range: [-35, 35]}
  yaw: {body: platform, rotation: yaw, range: [-35, 35]}
design:
  elbow_tilt: {value: 20, bounds: [-20, 30], moves: [{joint: elbow_a, field: axis.rx}, {joint: elbow_b, field: axis.ry}, {joint: elbow_c, field: axis.rz}]}
  elbow_lean: {value: 0, bounds: [-20, 20], moves: [{joint: elbow_a, field: axis.rz}, {joint: elbow_b, field: axis.rx}, {joint: elbow_c, field: axis.ry}]}
  wrist_turn: {value: 0, bounds: [-20, 20], moves: [{joint: wrist_a, field: axis.rx}, {joint: wrist_b, field: axis.ry}, {joint: wrist_c, field: axis.rz}]}
  wrist_lean: {value: 0, bounds: [-20, 20], moves: [{joint: wrist_a, field: axis.ry}, {joint: wrist_b, field: axis.rz}, {joint: wrist_c, field: axis.rx}]}
