linkopt: 1
name: planar-3rrr
description: >
  Planar 3-RRR. Three grounded motors (revolute about z, on a 100 mm circle, 120
  deg apart) turn 50 mm cranks; each crank's rod (about 75 mm) reaches a revolute
  joint on the triangular platform (radius 30 mm). End-effector variables: x and y
  of the platform centre and the platform's yaw (its rotation about z). What the
  initial design gets wrong: the box crosses a type II (forward) singularity,
  where the three rods' lines meet in one point, between yaw -25 and -30 deg over
  the whole x, y range (at yaw -28.8 at the centre); the yaw = -30 layer lies
  beyond it and its 9 targets are reported out of reach. The platform radius
  alone cannot remove the crossing (the closed-form type II determinant changes
  sign inside the box for every radius in [15, 45] mm); moving the elbows can.
  Design parameters: the platform radius, and each elbow's offset from its rest
  place along its crank (elbow_radial, lengthening the crank) and across it
  (elbow_tangential, counter-clockwise about the motor), the same for the three
  legs. The closed-form reference (per-leg IK, type I and II conditions) is
  tests/reference/parallel_closed_forms.py.
units: {length: mm, angle: deg}
bodies: [ground, crank_a, rod_a, crank_b, rod_b, crank_c, rod_c, platform]
ground: ground
joints:
  motor_a: {type: revolute, bodies: [ground, crank_a], at: [0, 100, 0], axis: [0, 0, 1], motor: {range: [-120, 120]}}
  elbow_a: {type: revolute, bodies: [crank_a, rod_a], at: [46.984631039, 82.898992834, 0], axis: [0, 0, 1]}
  wrist_a: {type: revolute, bodies: [rod_a, platform], at: [0, 30, 0], axis: [0, 0, 1]}
  motor_b: {type: revolute, bodies: [ground, crank_b], at: [-86.602540378, -50, 0], axis: [0, 0, 1], motor: {range: [-120, 120]}}
  elbow_b: {type: revolute, bodies: [crank_b, rod_b], at: [-95.284949262, -0.759612349, 0], axis: [0, 0, 1]}
  wrist_b: {type: revolute, bodies: [rod_b, platform], at: [-25.980762114, -15, 0], axis: [0, 0, 1]}
  motor_c: {type: revolute, bodies: [ground, crank_c], at: [86.602540378, -50, 0], axis: [0, 0, 1], motor: {range: [-120, 120]}}
  elbow_c: {type: revolute, bodies: [crank_c, rod_c], at: [48.300318222, -82.139380484, 0], axis: [0, 0, 1]}
  wrist_c: {type: revolute, bodies: [rod_c, platform], at: [25.980762114, -15, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: platform, at: [0, 0, 0]}, coordinate: x, range: [-15, 15]}
  y: {point: {body: platform, at: [0, 0, 0]}, coordinate: y, range: [-15, 15]}
  yaw: {body: platform, rotation: yaw, range: [-30, 30]}
design:
  platform_radius: {value: 30, bounds: [15, 45], moves: [{joint: wrist_a, field: at.y, scale: 1}, {joint: wrist_b, field: at.x, scale: -0.866025404}, {joint: wrist_b, field: at.y, scale: -0.5}, {joint: wrist_c, field: at.x, scale: 0.866025404}, {joint: wrist_c, field: at.y, scale: -0.5}]}
  elbow_radial: {value: 0, bounds: [-15, 25], moves: [{joint: elbow_a, field: at.x, scale: 0.939692621}, {joint: elbow_a, field: at.y, scale: -0.342020143}, {joint: elbow_b, field: at.x, scale: -0.173648178}, {joint: elbow_b, field: at.y, scale: 0.984807753}, {joint: elbow_c, field: at.x, scale: -0.766044443}, {joint: elbow_c, field: at.y, scale: -0.642787610}]}
  elbow_tangential: {value: 0, bounds: [-35, 35], moves: [{joint: elbow_a, field: at.x, scale: 0.342020143}, {joint: elbow_a, field: at.y, scale: 0.939692621}, {joint: elbow_b, field: at.x, scale: -0.984807753}, {joint: elbow_b, field: at.y, scale: -0.173648178}, {joint: elbow_c, field: at.x, scale: 0.642787610}, {joint: elbow_c, field: at.y, scale: -0.766044443}]}
tolerance: {position: 0.25}   # each coordinate of each joint location within ±0.25 mm (a printer, a mill)
