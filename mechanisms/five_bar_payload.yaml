linkopt: 1
name: five-bar-payload
description: >
  The repaired five-bar (mechanisms/optimized/five_bar.yaml, rounded) with a payload: its tip holds
  20 N straight down (2 kg under gravity) and its motors give at most 1.5 N·m. As a skeleton it
  passes: every target reached, no singularity within alpha-. Its motors do not: near the bottom
  edge of the box the rods approach a forward singularity (sigma_min FK 0.07 at x=0, y=50, f_sing
  21 against alpha- 31), the transmission is poor, and holding the load there needs 2.13 N·m.
  The three symmetric design parameters of the five-bar move the motors, the elbows and the tip.
units: {length: mm, angle: deg}
bodies: [ground, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [-34, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150], effort: 1.5}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [34, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150], effort: 1.5}}
  elbow_l: {type: revolute, bodies: [crank_l, rod_l], at: [-40, 53, 0], axis: [0, 0, 1]}
  elbow_r: {type: revolute, bodies: [crank_r, rod_r], at: [40, 53, 0], axis: [0, 0, 1]}
  tip:     {type: revolute, bodies: [rod_l, rod_r], at: [0, 117.4, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: rod_l, joint: tip}, coordinate: x, range: [-30, 30]}
  y: {point: {body: rod_l, joint: tip}, coordinate: y, range: [50, 110]}
design:
  half_base: {value: 34, bounds: [15, 80],
              moves: [{joint: motor_l, field: at.x, scale: -1}, {joint: motor_r, field: at.x}]}
  elbow_y:   {value: 53, bounds: [20, 100], moves: [{joint: elbow_l, field: at.y}, {joint: elbow_r, field: at.y}]}
  tip_y:     {value: 117.4, bounds: [60, 160], moves: [{joint: tip, field: at.y}]}
singularity: {reference_length: 107.703296143, alpha_minus: 31.1001427151}   # the five-bar's yardstick
tolerance: {position: 0.25}   # each coordinate of each joint location within ±0.25 mm (a printer, a mill)
load: {force: [0, -20, 0]}   # newtons at the tip: a 2 kg payload under gravity
