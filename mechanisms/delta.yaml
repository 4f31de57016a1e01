linkopt: 1
name: delta-clavel
description: >
  Clavel delta. Three grounded motors (revolute, axes tangent to a 100 mm
  circle, 120 deg apart) turn 80 mm upper arms; each arm carries a parallelogram
  forearm of two 200 mm rods 50 mm apart, each rod with a universal joint at the
  arm (which stops it spinning about its own axis) and a ball joint at the
  platform, so that the platform translates without turning. End-effector
  variables: x, y, z of the platform centre (132.3 mm below the motors at rest).
  What the initial design gets wrong: the top layer of the box (z = -92.3) is
  above the workspace: near z = -98 the upper arms and forearms line up (a
  backward singularity, the workspace boundary), so its 9 targets are out of
  reach (the closed-form per-leg IK has no solution there). At rest each
  forearm leans 41 deg from the vertical (150 mm in, 132 mm down), only 41 deg
  from folding onto its arm, so the workspace ends 34 mm above the rest pose.
  Design parameters: the platform radius (its ball joints move radially), the
  base radius (each motor moves radially with its arm), and each elbow's drop
  below the motor plane and its reach along the arm (the rest pose keeps the
  platform where it is; the forearm length follows from the joints).
units: {length: mm, angle: deg}
bodies: [ground, arm_a, arm_b, arm_c, rod_a1, rod_a2, rod_b1, rod_b2, rod_c1, rod_c2, platform]
ground: ground
joints:
  motor_a: {type: revolute, bodies: [ground, arm_a], at: [0, 100, 0], axis: [-1, 0, 0], motor: {range: [-90, 90]}}
  elbow_a1: {type: universal, bodies: [arm_a, rod_a1], at: [-25, 180, 0], axes: [[-1, 0, 0], [0, 0.661437828, -0.75]]}
  ball_a1: {type: spherical, bodies: [rod_a1, platform], at: [-25, 30, -132.287565553]}
  elbow_a2: {type: universal, bodies: [arm_a, rod_a2], at: [25, 180, 0], axes: [[-1, 0, 0], [0, 0.661437828, -0.75]]}
  ball_a2: {type: spherical, bodies: [rod_a2, platform], at: [25, 30, -132.287565553]}
  motor_b: {type: revolute, bodies: [ground, arm_b], at: [-86.602540378, -50, 0], axis: [0.5, -0.866025404, 0], motor: {range: [-90, 90]}}
  elbow_b1: {type: universal, bodies: [arm_b, rod_b1], at: [-143.384572681, -111.650635095, 0], axes: [[0.5, -0.866025404, 0], [-0.572821962, -0.330718914, -0.75]]}
  ball_b1: {type: spherical, bodies: [rod_b1, platform], at: [-13.480762114, -36.650635095, -132.287565553]}
  elbow_b2: {type: universal, bodies: [arm_b, rod_b2], at: [-168.384572681, -68.349364905, 0], axes: [[0.5, -0.866025404, 0], [-0.572821962, -0.330718914, -0.75]]}
  ball_b2: {type: spherical, bodies: [rod_b2, platform], at: [-38.480762114, 6.650635095, -132.287565553]}
  motor_c: {type: revolute, bodies: [ground, arm_c], at: [86.602540378, -50, 0], axis: [0.5, 0.866025404, 0], motor: {range: [-90, 90]}}
  elbow_c1: {type: universal, bodies: [arm_c, rod_c1], at: [168.384572681, -68.349364905, 0], axes: [[0.5, 0.866025404, 0], [0.572821962, -0.330718914, -0.75]]}
  ball_c1: {type: spherical, bodies: [rod_c1, platform], at: [38.480762114, 6.650635095, -132.287565553]}
  elbow_c2: {type: universal, bodies: [arm_c, rod_c2], at: [143.384572681, -111.650635095, 0], axes: [[0.5, 0.866025404, 0], [0.572821962, -0.330718914, -0.75]]}
  ball_c2: {type: spherical, bodies: [rod_c2, platform], at: [13.480762114, -36.650635095, -132.287565553]}
end_effector:
  x: {point: {body: platform, at: [0, 0, -132.287565553]}, coordinate: x, range: [-40, 40]}
  y: {point: {body: platform, at: [0, 0, -132.287565553]}, coordinate: y, range: [-40, 40]}
  z: {point: {body: platform, at: [0, 0, -132.287565553]}, coordinate: z, range: [-172.287565553, -92.287565553]}
design:
  effector_radius: {value: 30, bounds: [15, 140], moves: [{joint: ball_a1, field: at.y, scale: 1}, {joint: ball_a2, field: at.y, scale: 1}, {joint: ball_b1, field: at.x, scale: -0.866025404}, {joint: ball_b1, field: at.y, scale: -0.5}, {joint: ball_b2, field: at.x, scale: -0.866025404}, {joint: ball_b2, field: at.y, scale: -0.5}, {joint: ball_c1, field: at.x, scale: 0.866025404}, {joint: ball_c1, field: at.y, scale: -0.5}, {joint: ball_c2, field: at.x, scale: 0.866025404}, {joint: ball_c2, field: at.y, scale: -0.5}]}
  elbow_drop: {value: 0, bounds: [-40, 100], moves: [{joint: elbow_a1, field: at.z, scale: -1}, {joint: elbow_a2, field: at.z, scale: -1}, {joint: elbow_b1, field: at.z, scale: -1}, {joint: elbow_b2, field: at.z, scale: -1}, {joint: elbow_c1, field: at.z, scale: -1}, {joint: elbow_c2, field: at.z, scale: -1}]}
  arm_reach: {value: 0, bounds: [-40, 100], moves: [{joint: elbow_a1, field: at.y, scale: 1}, {joint: elbow_a2, field: at.y, scale: 1}, {joint: elbow_b1, field: at.x, scale: -0.866025404}, {joint: elbow_b1, field: at.y, scale: -0.5}, {joint: elbow_b2, field: at.x, scale: -0.866025404}, {joint: elbow_b2, field: at.y, scale: -0.5}, {joint: elbow_c1, field: at.x, scale: 0.866025404}, {joint: elbow_c1, field: at.y, scale: -0.5}, {joint: elbow_c2, field: at.x, scale: 0.866025404}, {joint: elbow_c2, field: at.y, scale: -0.5}]}
  base_radius: {value: 100, bounds: [50, 160], moves: [{joint: motor_a, field: at.y, scale: 1}, {joint: elbow_a1, field: at.y, scale: 1}, {joint: elbow_a2, field: at.y, scale: 1}, {joint: motor_b, field: at.x, scale: -0.866025404}, {joint: motor_b, field: at.y, scale: -0.5}, {joint: elbow_b1, field: at.x, scale: -0.866025404}, {joint: elbow_b1, field: at.y, scale: -0.5}, {joint: elbow_b2, field: at.x, scale: -0.866025404}, {joint: elbow_b2, field: at.y, scale: -0.5}, {joint: motor_c, field: at.x, scale: 0.866025404}, {joint: motor_c, field: at.y, scale: -0.5}, {joint: elbow_c1, field: at.x, scale: 0.866025404}, {joint: elbow_c1, field: at.y, scale: -0.5}, {joint: elbow_c2, field: at.x, scale: 0.866025404}, {joint: elbow_c2, field: at.y, scale: -0.5}]}
tolerance: {position: 0.25}   # each coordinate of each joint location within ±0.25 mm (a printer, a mill)
