# Optimized by linkopt 0.1.0 from mechanisms/five_bar_payload.yaml (seed 0) on 2026-12-18T09:08:24+00:00.
# f_design 0.0226465 -> 4.81376e-17 (reachability 4.81e-17, singularity 0, effort 0); passes; 15 iterations, 300 evaluations, 532 s.
# singularity: holds the initial design's reference length and alpha_minus.
# tolerance certificate (linkopt check --tolerance): 200 of 200 copies pass at ±0.25 mm (100.0 %, 95 % interval 98.1–100.0 %; required 95 %); margin ±1 mm.
linkopt: 1
name: five-bar-payload
description: >
  The design of mechanisms/five_bar_payload.yaml, optimized by linkopt (15
  iterations); it passes linkopt check --tolerance (at its fabrication
  tolerance). What follows describes the initial design. The repaired five-bar
  (mechanisms/optimized/five_bar.yaml, rounded) with a payload: its tip holds 20
  N straight down (2 kg under gravity) and its motors give at most 1.5 N·m. As a
  skeleton it passes: every target reached, no singularity within alpha-. Its
  motors do not: near the bottom edge of the box the rods approach a forward
  singularity (sigma_min FK 0.07 at x=0, y=50, f_sing 21 against alpha- 31), the
  transmission is poor, and holding the load there needs 2.13 N·m. The three
  symmetric design parameters of the five-bar move the motors, the elbows and
  the tip.
units: {length: mm, angle: deg}
bodies: [ground, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [-32.9670410109, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150], effort: 1.5}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [32.9670410109, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150], effort: 1.5}}
  elbow_l: {type: revolute, bodies: [crank_l, rod_l], at: [-40, 42.3880472472, 0], axis: [0, 0, 1]}
  elbow_r: {type: revolute, bodies: [crank_r, rod_r], at: [40, 42.3880472472, 0], axis: [0, 0, 1]}
  tip: {type: revolute, bodies: [rod_l, rod_r], at: [0, 119.302669412, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: rod_l, joint: tip}, coordinate: x, range: [-30, 30]}
  y: {point: {body: rod_l, joint: tip}, coordinate: y, range: [50, 110]}
design:
  half_base: {value: 32.9670410109, bounds: [15, 80], moves: [{joint: motor_l, field: at.x, scale: -1}, {joint: motor_r, field: at.x}]}
  elbow_y: {value: 42.3880472472, bounds: [20, 100], moves: [{joint: elbow_l, field: at.y}, {joint: elbow_r, field: at.y}]}
  tip_y: {value: 119.302669412, bounds: [60, 160], moves: [{joint: tip, field: at.y}]}
singularity: {reference_length: 107.703296143, alpha_minus: 31.1001427151}
tolerance: {position: 0.25}
load: {force: [0, -20, 0]}
