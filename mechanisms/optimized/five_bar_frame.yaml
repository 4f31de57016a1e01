# Optimized by linkopt 0.1.0 from mechanisms/five_bar_frame.yaml (seed 0) on 2026-12-18T09:05:39+00:00.
# f_design 5.02932 -> 4.76966e-16 (reachability 4.77e-16, singularity 0, clearance 0); passes; 9 iterations, 180 evaluations, 440 s.
# singularity: holds the initial design's reference length and alpha_minus.
# tolerance certificate (linkopt check --tolerance): 200 of 200 copies pass at ±0.25 mm (100.0 %, 95 % interval 98.1–100.0 %; required 95 %); margin ≥ ±2 mm.
linkopt: 1
name: five-bar-frame
description: >
  The design of mechanisms/five_bar_frame.yaml, optimized by linkopt (9
  iterations); it passes linkopt check --tolerance (at its fabrication
  tolerance). What follows describes the initial design. The repaired five-bar
  (mechanisms/optimized/five_bar.yaml, rounded), built: 8 mm cranks, 6 mm rods
  on two layers above them, and mounted in a frame whose uprights stand 90 mm
  either side of the centre. As a skeleton it passes: every target reached, no
  singularity within alpha-. As a physical object it does not: towards the
  bottom corners of the box the cranks swing out to 87 mm from the centre and
  run into the uprights (they overlap by 6.3 mm at x=-30, y=50); clearance.min asks for 2
  mm. The three symmetric design parameters of the five-bar move the motors, the
  elbows and the tip; the uprights stay.
units: {length: mm, angle: deg}
bodies: [ground, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [-18.6870001364, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150]}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [18.6870001364, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150]}}
  elbow_l: {type: revolute, bodies: [crank_l, rod_l], at: [-40, 51.3942708619, 0], axis: [0, 0, 1]}
  elbow_r: {type: revolute, bodies: [crank_r, rod_r], at: [40, 51.3942708619, 0], axis: [0, 0, 1]}
  tip: {type: revolute, bodies: [rod_l, rod_r], at: [0, 125.931037124, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: rod_l, joint: tip}, coordinate: x, range: [-30, 30]}
  y: {point: {body: rod_l, joint: tip}, coordinate: y, range: [50, 110]}
design:
  half_base: {value: 18.6870001364, bounds: [15, 80], moves: [{joint: motor_l, field: at.x, scale: -1}, {joint: motor_r, field: at.x}]}
  elbow_y: {value: 51.3942708619, bounds: [20, 100], moves: [{joint: elbow_l, field: at.y}, {joint: elbow_r, field: at.y}]}
  tip_y: {value: 125.931037124, bounds: [60, 160], moves: [{joint: tip, field: at.y}]}
singularity: {reference_length: 107.703296143, alpha_minus: 31.1001427151}
tolerance: {position: 0.25}
geometry:
  crank_l: {radius: 4}
  crank_r: {radius: 4}
  rod_l: {radius: 3, offset: [0, 0, 12]}
  rod_r: {radius: 3, offset: [0, 0, 24]}
  ground: {radius: 5, capsules: [[[-90, -20, 0], [-90, 60, 0], 5], [[90, -20, 0], [90, 60, 0], 5]]}
clearance: {min: 2}
