# Optimized by linkopt 0.1.0 from mechanisms/neck_2dof.yaml (seed 0) on 2026-12-15T03:29:14+00:00.
# f_design 15.1497 -> 1.85709e-15 (reachability 1.86e-15, singularity 0); passes; 11 iterations, 220 evaluations, 852 s.
# singularity: holds the initial design's reference length and alpha_minus.
# tolerance certificate (linkopt check --tolerance): 200 of 200 copies pass at ±0.25 mm (100.0 %, 95 % interval 98.1–100.0 %; required 95 %); margin ≥ ±4 mm
linkopt: 1
name: neck-2dof
description: >
  The design of mechanisms/neck_2dof.yaml, optimized by linkopt (11 iterations);
  it passes linkopt check --tolerance (at its fabrication tolerance). What
  follows describes the initial design. Two-motor neck. The head sits on a
  universal joint (pitch about x, then roll about y); two grounded motors turn
  cranks about x, and each crank pushes the head through a rod with a ball joint
  at the crank and a universal joint at the head (the universal joint stops the
  rod spinning about its own axis). Pitch and roll of the neck joint are the
  end-effector variables. The initial design has a forward singularity when
  tilting forward: towards pitch 45 deg with the head rolled, the rods lose
  their lever on the head and the motors no longer hold it. Six symmetric design
  parameters move the motors, the cranks' ball joints and the rods' attachments
  on the head (the left and right legs stay mirrored).
units: {length: mm, angle: deg}
bodies: [ground, crank_l, crank_r, rod_l, rod_r, head]
ground: ground
joints:
  neck: {type: universal, bodies: [ground, head], at: [0, 0, 100], axes: [[1, 0, 0], [0, 1, 0]]}
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [-26.8960317873, -58.0911787006, 14.5733604569], axis: [1, 0, 0], motor: {range: [-90, 90]}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [26.8960317873, -58.0911787006, 14.5733604569], axis: [1, 0, 0], motor: {range: [-90, 90]}}
  ball_l: {type: spherical, bodies: [crank_l, rod_l], at: [-26.8960317873, -12.3710264607, 14.5733604569]}
  ball_r: {type: spherical, bodies: [crank_r, rod_r], at: [26.8960317873, -12.3710264607, 14.5733604569]}
  hinge_l: {type: universal, bodies: [rod_l, head], at: [-26.8960317873, -26.113563059, 104.341365705], axes: [[1, 0, 0], [0, 1, 0]]}
  hinge_r: {type: universal, bodies: [rod_r, head], at: [26.8960317873, -26.113563059, 104.341365705], axes: [[1, 0, 0], [0, 1, 0]]}
end_effector:
  pitch: {joint: neck, angle: 0, range: [-20, 45]}
  roll: {joint: neck, angle: 1, range: [-20, 20]}
design:
  half_width: {value: 26.8960317873, bounds: [15, 50], moves: [{joint: motor_l, field: at.x, scale: -1}, {joint: motor_r, field: at.x}, {joint: ball_l, field: at.x, scale: -1}, {joint: ball_r, field: at.x}, {joint: hinge_l, field: at.x, scale: -1}, {joint: hinge_r, field: at.x}]}
  motor_y: {value: -58.0911787006, bounds: [-70, -30], moves: [{joint: motor_l, field: at.y}, {joint: motor_r, field: at.y}]}
  motor_z: {value: 14.5733604569, bounds: [0, 50], moves: [{joint: motor_l, field: at.z}, {joint: motor_r, field: at.z}, {joint: ball_l, field: at.z}, {joint: ball_r, field: at.z}]}
  crank_y: {value: -12.3710264607, bounds: [-35, -5], moves: [{joint: ball_l, field: at.y}, {joint: ball_r, field: at.y}]}
  hinge_y: {value: -26.113563059, bounds: [-40, -5], moves: [{joint: hinge_l, field: at.y}, {joint: hinge_r, field: at.y}]}
  hinge_z: {value: 104.341365705, bounds: [80, 110], moves: [{joint: hinge_l, field: at.z}, {joint: hinge_r, field: at.z}]}
singularity: {reference_length: 99.2471662064, alpha_minus: 42.6038687118}
tolerance: {position: 0.25}
