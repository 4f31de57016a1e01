# Optimized by linkopt 0.1.0 from mechanisms/planar_3rrr_elbows.yaml (seed 0) on 2026-12-15T04:28:11+00:00.
# f_design 26.7701 -> 3.89243e-17 (reachability 3.89e-17, singularity 0); passes; 6 iterations, 60 evaluations, 75 s.
# singularity: holds the initial design's reference length and alpha_minus.
linkopt: 1
name: planar-3rrr-elbows
description: >
  The design of mechanisms/planar_3rrr_elbows.yaml, optimized by linkopt (6
  iterations); it passes linkopt check. What follows describes the initial
  design. Planar 3-RRR, the mechanism of planar_3rrr.yaml (same joints, motors,
  end-effector variables and box) with the elbows free to move: three grounded
  motors (revolute about z, on a 100 mm circle, 120 deg apart) turn 50 mm
  cranks; each crank's rod (about 75 mm) reaches a revolute joint on the
  triangular platform (radius 30 mm). End-effector variables: x and y of the
  platform centre and the platform's yaw (its rotation about z). What the
  initial design gets wrong: the box crosses a type II (forward) singularity,
  where the three rods' lines meet in one point, between yaw -25 and -30 deg
  over the whole x, y range (at yaw -28.8 at the centre); the yaw = -30 layer
  lies beyond it and its 9 targets are reported out of reach. The platform
  radius alone cannot remove the crossing (the closed-form type II determinant
  changes sign inside the box for every radius in [15, 45] mm); moving the
  elbows can. Design parameters: the platform radius, and each elbow's offset
  from its rest place along its crank (elbow_radial, lengthening the crank) and
  across it (elbow_tangential, counter-clockwise about the motor), the same for
  the three legs. The closed-form reference (per-leg IK, type I and II
  conditions) is tests/reference/parallel_closed_forms.py.
units: {length: mm, angle: deg}
bodies: [ground, crank_a, rod_a, crank_b, rod_b, crank_c, rod_c, platform]
ground: ground
joints:
  motor_a: {type: revolute, bodies: [ground, crank_a], at: [0, 100, 0], axis: [0, 0, 1], motor: {range: [-120, 120]}}
  elbow_a: {type: revolute, bodies: [crank_a, rod_a], at: [49.0641598971, 44.8958841944, 0], axis: [0, 0, 1]}
  wrist_a: {type: revolute, bodies: [rod_a, platform], at: [0, 35.9881407937, 0], axis: [0, 0, 1]}
  motor_b: {type: revolute, bodies: [ground, crank_b], at: [-86.602540378, -50, 0], axis: [0, 0, 1], motor: {range: [-120, 120]}}
  elbow_b: {type: revolute, bodies: [crank_b, rod_b], at: [-63.4130561867, 20.0428667873, 0], axis: [0, 0, 1]}
  wrist_b: {type: revolute, bodies: [rod_b, platform], at: [-31.1666441641, -17.9940703969, 0], axis: [0, 0, 1]}
  motor_c: {type: revolute, bodies: [ground, crank_c], at: [86.602540378, -50, 0], axis: [0, 0, 1], motor: {range: [-120, 120]}}
  elbow_c: {type: revolute, bodies: [crank_c, rod_c], at: [14.3488962886, -64.9387509807, 0], axis: [0, 0, 1]}
  wrist_c: {type: revolute, bodies: [rod_c, platform], at: [31.1666441641, -17.9940703969, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: platform, at: [0, 0, 0]}, coordinate: x, range: [-15, 15]}
  y: {point: {body: platform, at: [0, 0, 0]}, coordinate: y, range: [-15, 15]}
  yaw: {body: platform, rotation: yaw, range: [-30, 30]}
design:
  platform_radius: {value: 35.9881407937, bounds: [15, 45], moves: [{joint: wrist_a, field: at.y}, {joint: wrist_b, field: at.x, scale: -0.866025404}, {joint: wrist_b, field: at.y, scale: -0.5}, {joint: wrist_c, field: at.x, scale: 0.866025404}, {joint: wrist_c, field: at.y, scale: -0.5}]}
  elbow_radial: {value: 14.9519465718, bounds: [-15, 25], moves: [{joint: elbow_a, field: at.x, scale: 0.939692621}, {joint: elbow_a, field: at.y, scale: -0.342020143}, {joint: elbow_b, field: at.x, scale: -0.173648178}, {joint: elbow_b, field: at.y, scale: 0.984807753}, {joint: elbow_c, field: at.x, scale: -0.766044443}, {joint: elbow_c, field: at.y, scale: -0.64278761}]}
  elbow_tangential: {value: -35, bounds: [-35, 35], moves: [{joint: elbow_a, field: at.x, scale: 0.342020143}, {joint: elbow_a, field: at.y, scale: 0.939692621}, {joint: elbow_b, field: at.x, scale: -0.984807753}, {joint: elbow_b, field: at.y, scale: -0.173648178}, {joint: elbow_c, field: at.x, scale: 0.64278761}, {joint: elbow_c, field: at.y, scale: -0.766044443}]}
singularity: {reference_length: 188.434802156, alpha_minus: 44.1567507075}
