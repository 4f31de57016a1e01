# Optimized by linkopt 0.1.0 from mechanisms/five_bar.yaml (seed 0) on 2026-12-13T04:46:34+00:00.
# f_design 19.6467 -> 2.35588e-19 (reachability 2.36e-19, singularity 0); passes; 15 iterations, 300 evaluations, 125 s.
# singularity: holds the initial design's reference length and alpha_minus.
# Written by linkopt bench --table.
# tolerance certificate (linkopt check --tolerance, measured on this design, optimized without a tolerance): 200 of 200 copies pass at ±0.25 mm (100.0 %, 95 % interval 98.1–100.0 %; required 95 %); margin ±0.5 mm.
linkopt: 1
name: five-bar
description: >
  The design of mechanisms/five_bar.yaml, optimized by linkopt (15 iterations);
  it passes linkopt check. What follows describes the initial design. Symmetric
  planar five-bar. Two grounded motors drive cranks; two rods meet at the tip,
  whose x and y are the end-effector variables. The initial design has a forward
  singularity (the rods become collinear) crossing the target box, and the top
  corners of the box are out of reach. Three symmetric design parameters move
  the motors, the elbows and the tip.
units: {length: mm, angle: deg}
bodies: [ground, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [-34.0904427728, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150]}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [34.0904427728, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150]}}
  elbow_l: {type: revolute, bodies: [crank_l, rod_l], at: [-40, 52.9039450525, 0], axis: [0, 0, 1]}
  elbow_r: {type: revolute, bodies: [crank_r, rod_r], at: [40, 52.9039450525, 0], axis: [0, 0, 1]}
  tip: {type: revolute, bodies: [rod_l, rod_r], at: [0, 117.391625524, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: rod_l, joint: tip}, coordinate: x, range: [-30, 30]}
  y: {point: {body: rod_l, joint: tip}, coordinate: y, range: [50, 110]}
design:
  half_base: {value: 34.0904427728, bounds: [15, 80], moves: [{joint: motor_l, field: at.x, scale: -1}, {joint: motor_r, field: at.x}]}
  elbow_y: {value: 52.9039450525, bounds: [20, 100], moves: [{joint: elbow_l, field: at.y}, {joint: elbow_r, field: at.y}]}
  tip_y: {value: 117.391625524, bounds: [60, 160], moves: [{joint: tip, field: at.y}]}
singularity: {reference_length: 107.703296143, alpha_minus: 31.1001427151}
tolerance: {position: 0.25}   # each coordinate of each joint location within ±0.25 mm (a printer, a mill)
