# Optimized by linkopt 0.1.0 from mechanisms/finger.yaml (seed 0) on 2026-12-15T04:33:26+00:00.
# f_design 28.9247 -> 2.31102e-16 (reachability 2.31e-16, singularity 0); passes; 24 iterations, 480 evaluations, 286 s.
# singularity: holds the initial design's reference length and alpha_minus.
# tolerance certificate (linkopt check --tolerance): 200 of 200 copies pass at ±0.25 mm (100.0 %, 95 % interval 98.1–100.0 %; required 95 %); margin ±0.75 mm.
linkopt: 1
name: finger-mcp
description: >
  The design of mechanisms/finger.yaml, optimized by linkopt (24 iterations); it
  passes linkopt check --tolerance (at its fabrication tolerance). What follows
  describes the initial design. Two-motor drive of a finger's
  metacarpophalangeal (MCP) joint. The palm is the ground (x across the hand, y
  along the fingers, z out of the back of the hand); the proximal phalanx sits
  on a universal joint at the MCP, flexion (angle 0, about -x, positive curls
  the finger towards the palm) then abduction (angle 1, about the phalanx's z).
  Two motors in the back of the palm turn 12 mm cranks about x; each crank
  pushes the phalanx through a rod with a ball joint at the crank and a
  universal joint on the phalanx (the universal joint keeps the rod from
  spinning about its own axis). Pulling both rods extends the finger, pushing
  both flexes it, pushing one and pulling the other abducts it. The two sides
  are not mirror images (the right motor sits further forward and higher, its
  rod is shorter). What the initial design gets wrong: the rods attach low on
  the phalanx (6-7 mm above the joint axis) and run level from cranks at the
  height of the joint, so as the finger flexes the rod lines swing through the
  flexion axis (the left one at about 32 deg, the right one at about 43 deg) and
  lose their lever arm: a forward singularity (the locked motors no longer hold
  the finger) that stops the flexion at about 25 deg; targets from 35 deg on are
  out of reach and the adversarial samples find the singularity. Design
  parameters (12, independent, no symmetry): x, y, z of each motor (the motor
  and its crank's ball move together, so the crank stays 12 mm long) and x, y, z
  of each rod's attachment on the phalanx. Raising the motors and the
  attachments moves the singularity out of the range. Sizes: |s| = 42 (five
  moving bodies and the palm) where the paper's finger has 49; we model only the
  two crank-and-rod legs and the phalanx and invent no sixth body.
units: {length: mm, angle: deg}
bodies: [ground, phalanx, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  mcp: {type: universal, bodies: [ground, phalanx], at: [0, 0, 0], axes: [[-1, 0, 0], [0, 0, 1]]}
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [-7.17934473297, -30.0563289658, 11.9264473229], axis: [1, 0, 0], motor: {range: [-90, 90]}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [7.78842265074, -26.5189411225, 18.0507825545], axis: [1, 0, 0], motor: {range: [-90, 90]}}
  ball_l: {type: spherical, bodies: [crank_l, rod_l], at: [-7.17934473297, -30.0563289658, 23.9264473229]}
  ball_r: {type: spherical, bodies: [crank_r, rod_r], at: [7.78842265074, -26.5189411225, 30.0507825545]}
  tip_l: {type: universal, bodies: [rod_l, phalanx], at: [-7.3433839544, 9.67847288411, 8.89215746254], axes: [[1, 0, 0], [0, 0, 1]]}
  tip_r: {type: universal, bodies: [rod_r, phalanx], at: [9.41954292581, 5.62520253086, 8.64239861378], axes: [[1, 0, 0], [0, 0, 1]]}
end_effector:
  flexion: {joint: mcp, angle: 0, range: [0, 70]}
  abduction: {joint: mcp, angle: 1, range: [-15, 15]}
design:
  motor_l_x: {value: -7.17934473297, bounds: [-14, -2], moves: [{joint: motor_l, field: at.x}, {joint: ball_l, field: at.x}]}
  motor_l_y: {value: -30.0563289658, bounds: [-50, -20], moves: [{joint: motor_l, field: at.y}, {joint: ball_l, field: at.y}]}
  motor_l_z: {value: 11.9264473229, bounds: [-30, 20], moves: [{joint: motor_l, field: at.z}, {joint: ball_l, field: at.z}]}
  motor_r_x: {value: 7.78842265074, bounds: [2, 14], moves: [{joint: motor_r, field: at.x}, {joint: ball_r, field: at.x}]}
  motor_r_y: {value: -26.5189411225, bounds: [-46, -16], moves: [{joint: motor_r, field: at.y}, {joint: ball_r, field: at.y}]}
  motor_r_z: {value: 18.0507825545, bounds: [-28, 22], moves: [{joint: motor_r, field: at.z}, {joint: ball_r, field: at.z}]}
  tip_l_x: {value: -7.3433839544, bounds: [-13, -3], moves: [{joint: tip_l, field: at.x}]}
  tip_l_y: {value: 9.67847288411, bounds: [3, 27], moves: [{joint: tip_l, field: at.y}]}
  tip_l_z: {value: 8.89215746254, bounds: [-6, 20], moves: [{joint: tip_l, field: at.z}]}
  tip_r_x: {value: 9.41954292581, bounds: [3, 13], moves: [{joint: tip_r, field: at.x}]}
  tip_r_y: {value: 5.62520253086, bounds: [1, 25], moves: [{joint: tip_r, field: at.y}]}
  tip_r_z: {value: 8.64239861378, bounds: [-5, 21], moves: [{joint: tip_r, field: at.z}]}
singularity: {reference_length: 52.2398315464, alpha_minus: 51.5626574455}
tolerance: {position: 0.25}
