linkopt: 1
name: finger-mcp
description: >
  Two-motor drive of a finger's metacarpophalangeal (MCP) joint. The palm is the
  ground (x across the hand, y along the fingers, z out of the back of the
  hand); the proximal phalanx sits on a universal joint at the MCP, flexion
  (angle 0, about -x, positive curls the finger towards the palm) then
  abduction (angle 1, about the phalanx's z). Two motors in the back of the
  palm turn 12 mm cranks about x; each crank pushes the phalanx through a rod
  with a ball joint at the crank and a universal joint on the phalanx (the
  universal joint keeps the rod from spinning about its own axis). Pulling
  both rods extends the finger, pushing both flexes it, pushing one and
  pulling the other abducts it. The two sides are not mirror images (the
  right motor sits further forward and higher, its rod is shorter). What the
  initial design gets wrong: the rods attach low on the phalanx (6-7 mm above
  the joint axis) and run level from cranks at the height of the joint, so
  as the finger flexes the rod lines swing through the flexion axis (the left
  one at about 32 deg, the right one at about 43 deg) and lose their lever
  arm: a forward singularity (the locked motors no longer hold the finger)
  that stops the flexion at about 25 deg; targets from 35 deg on are out of
  reach and the adversarial samples find the singularity. Design
  parameters (12, independent, no symmetry): x, y, z of each motor (the motor
  and its crank's ball move together, so the crank stays 12 mm long) and x,
  y, z of each rod's attachment on the phalanx. Raising the motors and the
  attachments moves the singularity out of the range. Sizes: |s| = 42 (five
  moving bodies and the palm) where the paper's finger has 49; we model only
  the two crank-and-rod legs and the phalanx and invent no sixth body.
units: {length: mm, angle: deg}
bodies: [ground, phalanx, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  mcp:     {type: universal, bodies: [ground, phalanx], at: [0, 0, 0], axes: [[-1, 0, 0], [0, 0, 1]]}
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [-8, -35, -6], axis: [1, 0, 0],
            motor: {range: [-90, 90]}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [8, -31, -4], axis: [1, 0, 0],
            motor: {range: [-90, 90]}}
  ball_l:  {type: spherical, bodies: [crank_l, rod_l], at: [-8, -35, 6]}
  ball_r:  {type: spherical, bodies: [crank_r, rod_r], at: [8, -31, 8]}
  tip_l:   {type: universal, bodies: [rod_l, phalanx], at: [-8, 15, 6], axes: [[1, 0, 0], [0, 0, 1]]}
  tip_r:   {type: universal, bodies: [rod_r, phalanx], at: [8, 13, 7], axes: [[1, 0, 0], [0, 0, 1]]}
end_effector:
  flexion:   {joint: mcp, angle: 0, range: [0, 70]}
  abduction: {joint: mcp, angle: 1, range: [-15, 15]}
design:
  motor_l_x: {value: -8, bounds: [-14, -2], moves: [{joint: motor_l, field: at.x}, {joint: ball_l, field: at.x}]}
  motor_l_y: {value: -35, bounds: [-50, -20], moves: [{joint: motor_l, field: at.y}, {joint: ball_l, field: at.y}]}
  motor_l_z: {value: -6, bounds: [-30, 20], moves: [{joint: motor_l, field: at.z}, {joint: ball_l, field: at.z}]}
  motor_r_x: {value: 8, bounds: [2, 14], moves: [{joint: motor_r, field: at.x}, {joint: ball_r, field: at.x}]}
  motor_r_y: {value: -31, bounds: [-46, -16], moves: [{joint: motor_r, field: at.y}, {joint: ball_r, field: at.y}]}
  motor_r_z: {value: -4, bounds: [-28, 22], moves: [{joint: motor_r, field: at.z}, {joint: ball_r, field: at.z}]}
  tip_l_x:   {value: -8, bounds: [-13, -3], moves: [{joint: tip_l, field: at.x}]}
  tip_l_y:   {value: 15, bounds: [3, 27], moves: [{joint: tip_l, field: at.y}]}
  tip_l_z:   {value: 6, bounds: [-6, 20], moves: [{joint: tip_l, field: at.z}]}
  tip_r_x:   {value: 8, bounds: [3, 13], moves: [{joint: tip_r, field: at.x}]}
  tip_r_y:   {value: 13, bounds: [1, 25], moves: [{joint: tip_r, field: at.y}]}
  tip_r_z:   {value: 7, bounds: [-5, 21], moves: [{joint: tip_r, field: at.z}]}
tolerance: {position: 0.25}   # each coordinate of each joint location within ±0.25 mm (a printer, a mill)
