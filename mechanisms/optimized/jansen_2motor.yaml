# Optimized by linkopt 0.1.0 from mechanisms/jansen_2motor.yaml (seed 0) on 2026-12-15T04:43:17+00:00.
# f_design 68.3416 -> 3.01842e-16 (reachability 3.02e-16, singularity 0); passes; 18 iterations, 360 evaluations, 772 s.
# singularity: holds the initial design's reference length and alpha_minus.
# tolerance certificate (linkopt check --tolerance): 200 of 200 copies pass at ±0.25 mm (100.0 %, 95 % interval 98.1–100.0 %; required 95 %); margin ±0.438 mm.
# Written by linkopt bench --table.
linkopt: 1
name: jansen-2motor
description: >
  The design of mechanisms/jansen_2motor.yaml, optimized by linkopt (18
  iterations); it passes linkopt check --tolerance (at its fabrication
  tolerance). What follows describes the initial design. Theo Jansen's leg with
  a second motor. Planar, every joint revolute about z. Jansen's link lengths
  ("holy numbers", mm): crank m = 15 about O (origin), main pivot A at (-a, -l)
  = (-38, -7.8) from O; j = 50 (crank tip M to B), k = 61.9 (M to C), b = 41.5
  (A to B), c = 39.3 (A to C), rocker triangle A-B-D with BD = e = 55.8, AD = d
  = 40.1; f = 39.4 (D to E); foot triangle C-E-F with CE = g = 36.7, EF = h =
  65.7, CF = i = 49. The rest pose is Jansen's standard assembly at crank angle
  0 (M at (15, 0)), computed by circle intersections in
  scripts/jansen_geometry.py. In the 1-DOF leg A is grounded; here it is moved,
  naively, onto a second crank: motor2 sits 15 mm straight above A. The foot
  point F (x, y) is the end effector, with a 33 x 18 mm box around its rest
  position (-43.2, -91.8). What the initial design gets wrong: at rest both
  motors move the foot along the ground line (near rest motor2 swings A
  sideways), and that line, the flat bottom of Jansen's foot path, is the bottom
  edge of the foot's workspace, so a backward singularity runs across the box at
  y = -93 and the targets below it are out of reach; turning motor2 clockwise
  swings A away from the crank (towards -x) and straightens link f against the
  foot triangle's side CE (D, E, C nearly in line), a forward singularity along
  the top left of the box (y = -81, x = -57 to -51); the upper right corner is
  out of reach too. Design parameters (12): x and y of motor2's pivot P, of A
  (both joints there), B, C (both joints there), D and E; the crank O-M and the
  foot point stay. Sizes match the paper: |s| = 63 (eight moving bodies and the
  ground), |p| = 12, 16 targets (4 per dimension).
units: {length: mm, angle: deg}
bodies: [ground, crank, crank2, link_j, link_k, link_c, rocker, link_f, foot]
ground: ground
joints:
  motor: {type: revolute, bodies: [ground, crank], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-180, 180]}}
  motor2: {type: revolute, bodies: [ground, crank2], at: [-18.6369820608, -0.956815798657, 0], axis: [0, 0, 1], motor: {range: [-120, 120]}}
  crank_j: {type: revolute, bodies: [crank, link_j], at: [15, 0, 0], axis: [0, 0, 1]}
  crank_k: {type: revolute, bodies: [crank, link_k], at: [15, 0, 0], axis: [0, 0, 1]}
  pivot_rocker: {type: revolute, bodies: [crank2, rocker], at: [-39.2859031144, -3.96955300012, 0], axis: [0, 0, 1]}
  pivot_c: {type: revolute, bodies: [crank2, link_c], at: [-39.2859031144, -3.96955300012, 0], axis: [0, 0, 1]}
  top: {type: revolute, bodies: [link_j, rocker], at: [-24.3060513255, 28.961883392, 0], axis: [0, 0, 1]}
  knee: {type: revolute, bodies: [link_k, link_c], at: [-21.1026063993, -44.0170805072, 0], axis: [0, 0, 1]}
  knee_foot: {type: revolute, bodies: [link_c, foot], at: [-21.1026063993, -44.0170805072, 0], axis: [0, 0, 1]}
  hip: {type: revolute, bodies: [rocker, link_f], at: [-77.7833713749, 8.31632938383, 0], axis: [0, 0, 1]}
  ankle: {type: revolute, bodies: [link_f, foot], at: [-51.2315, -31.9635283593, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: foot, at: [-43.1601, -91.7569, 0]}, coordinate: x, range: [-58, -25]}
  y: {point: {body: foot, at: [-43.1601, -91.7569, 0]}, coordinate: y, range: [-98, -80]}
design:
  P_x: {value: -18.6369820608, bounds: [-58, -18], moves: [{joint: motor2, field: at.x}]}
  P_y: {value: -0.956815798657, bounds: [-12.8, 27.2], moves: [{joint: motor2, field: at.y}]}
  A_x: {value: -39.2859031144, bounds: [-46, -30], moves: [{joint: pivot_rocker, field: at.x}, {joint: pivot_c, field: at.x}]}
  A_y: {value: -3.96955300012, bounds: [-15.8, 0.2], moves: [{joint: pivot_rocker, field: at.y}, {joint: pivot_c, field: at.y}]}
  B_x: {value: -24.3060513255, bounds: [-32.0135, -16.0135], moves: [{joint: top, field: at.x}]}
  B_y: {value: 28.961883392, bounds: [23.2721, 39.2721], moves: [{joint: top, field: at.y}]}
  C_x: {value: -21.1026063993, bounds: [-34.9521, -18.9521], moves: [{joint: knee, field: at.x}, {joint: knee_foot, field: at.x}]}
  C_y: {value: -44.0170805072, bounds: [-53.5152, -37.5152], moves: [{joint: knee, field: at.y}, {joint: knee_foot, field: at.y}]}
  D_x: {value: -77.7833713749, bounds: [-82.7944, -66.7944], moves: [{joint: hip, field: at.x}]}
  D_y: {value: 8.31632938383, bounds: [0.1432, 16.1432], moves: [{joint: hip, field: at.y}]}
  E_x: {value: -51.2315, bounds: [-67.2315, -51.2315], moves: [{joint: ankle, field: at.x}]}
  E_y: {value: -31.9635283593, bounds: [-36.0529, -20.0529], moves: [{joint: ankle, field: at.y}]}
singularity: {reference_length: 124.509947926, alpha_minus: 136.42967502}
tolerance: {position: 0.25}
config: {sampling: {per_dimension: 4}}
