# Optimized by linkopt 0.1.0 from mechanisms/neck_3dof.yaml (seed 0) on 2026-12-15T04:55:15+00:00.
# f_design 13.7008 -> 6.10696e-16 (reachability 6.11e-16, singularity 0); passes; 10 iterations, 100 evaluations, 714 s.
# singularity: holds the initial design's reference length and alpha_minus.
# tolerance certificate (linkopt check --tolerance): 200 of 200 copies pass at ±0.25 mm (100.0 %, 95 % interval 98.1–100.0 %; required 95 %); margin ±0.75 mm.
# Written by linkopt bench --table.
linkopt: 1
name: neck-3dof
description: >
  The design of mechanisms/neck_3dof.yaml, optimized by linkopt (10 iterations);
  it passes linkopt check --tolerance (at its fabrication tolerance). What
  follows describes the initial design. Three-motor neck: the two-motor neck
  (neck_2dof.yaml) with a third motor for yaw. The head sits on a spherical
  joint at (0, 0, 100) with the default axes, so its angles are pitch (0, about
  x), roll (1, about y) and yaw (2, about z), in that intrinsic order. Each
  motor turns a crank; each crank pushes the head through a rod with a ball
  joint at the crank and a universal joint at the head (which stops the rod
  spinning about its own axis). The two front legs are those of the two-motor
  neck: cranks about x under the head, vertical rods to the front of the head,
  pushing together for pitch and against each other for roll. The yaw leg sits
  behind the head at its height: a crank about z whose horizontal rod pulls
  sideways on a lever behind the neck joint. What the initial design gets wrong:
  5 of the 27 targets, corners of combined pitch, roll and yaw, are out of
  reach, and there are singularities inside the range. Backward: the yaw crank
  is short (20 mm for a 25 mm lever) and reaches its dead point (crank and rod
  in line) near yaw = -30; the right front crank nears its own at pitch -25,
  roll -20, yaw 30. Forward: towards pitch 25, roll 20, yaw 30 the three rods'
  lines of action become nearly dependent, so with the motors locked the head
  can still turn about a mixed pitch-roll-yaw axis. The front rods are hinged
  below the neck joint (z = 95) with a 20 mm lever and 25 mm cranks, as in the
  two-motor neck. Design parameters (6, the front legs mirrored about x = 0):
  the half width of the front legs, their cranks' ball y (crank length), their
  head hinges' y and z, the yaw lever (y of the yaw leg) and the yaw crank's
  length. Sizes match the paper: |s| = 56 (seven moving bodies and the ground),
  |p| = 6, 27 targets.
units: {length: mm, angle: deg}
bodies: [ground, head, crank_l, crank_r, crank_yaw, rod_l, rod_r, rod_yaw]
ground: ground
joints:
  neck: {type: spherical, bodies: [ground, head], at: [0, 0, 100]}
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [-23.4404841127, -45, 20], axis: [1, 0, 0], motor: {range: [-90, 90]}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [23.4404841127, -45, 20], axis: [1, 0, 0], motor: {range: [-90, 90]}}
  motor_yaw: {type: revolute, bodies: [ground, crank_yaw], at: [-45, 43.6008411716, 95], axis: [0, 0, 1], motor: {range: [-90, 90]}}
  ball_l: {type: spherical, bodies: [crank_l, rod_l], at: [-23.4404841127, -11.8716855925, 20]}
  ball_r: {type: spherical, bodies: [crank_r, rod_r], at: [23.4404841127, -11.8716855925, 20]}
  ball_yaw: {type: spherical, bodies: [crank_yaw, rod_yaw], at: [-45, 21.0014660517, 95]}
  hinge_l: {type: universal, bodies: [rod_l, head], at: [-23.4404841127, -30.4923253514, 104.039174192], axes: [[1, 0, 0], [0, 1, 0]]}
  hinge_r: {type: universal, bodies: [rod_r, head], at: [23.4404841127, -30.4923253514, 104.039174192], axes: [[1, 0, 0], [0, 1, 0]]}
  hinge_yaw: {type: universal, bodies: [rod_yaw, head], at: [0, 21.0014660517, 95], axes: [[0, 1, 0], [0, 0, 1]]}
end_effector:
  pitch: {joint: neck, angle: 0, range: [-25, 25]}
  roll: {joint: neck, angle: 1, range: [-20, 20]}
  yaw: {joint: neck, angle: 2, range: [-30, 30]}
design:
  half_width: {value: 23.4404841127, bounds: [15, 50], moves: [{joint: motor_l, field: at.x, scale: -1}, {joint: motor_r, field: at.x}, {joint: ball_l, field: at.x, scale: -1}, {joint: ball_r, field: at.x}, {joint: hinge_l, field: at.x, scale: -1}, {joint: hinge_r, field: at.x}]}
  crank_y: {value: -11.8716855925, bounds: [-35, -5], moves: [{joint: ball_l, field: at.y}, {joint: ball_r, field: at.y}]}
  hinge_y: {value: -30.4923253514, bounds: [-40, -5], moves: [{joint: hinge_l, field: at.y}, {joint: hinge_r, field: at.y}]}
  hinge_z: {value: 104.039174192, bounds: [80, 110], moves: [{joint: hinge_l, field: at.z}, {joint: hinge_r, field: at.z}]}
  yaw_lever: {value: 21.0014660517, bounds: [10, 45], moves: [{joint: hinge_yaw, field: at.y}, {joint: ball_yaw, field: at.y}, {joint: motor_yaw, field: at.y}]}
  yaw_crank: {value: 22.59937512, bounds: [8, 35], moves: [{joint: motor_yaw, field: at.y}]}
singularity: {reference_length: 139.104277432, alpha_minus: 75.030134475}
tolerance: {position: 0.25}
