linkopt: 1
name: five-bar-frame
description: >
  The repaired five-bar (mechanisms/optimized/five_bar.yaml, rounded), built: 8 mm cranks, 6 mm rods
  on two layers above them, and mounted in a frame whose uprights stand 90 mm either side of the
  centre. As a skeleton it passes: every target reached, no singularity within alpha-. As a
  physical object it does not: towards the bottom corners of the box the cranks swing out to 87 mm
  from the centre and run into the uprights (they overlap by 6.3 mm at x=-30, y=50); clearance.min asks for
  2 mm. The three symmetric design parameters of the five-bar move the motors, the elbows and the
  tip; the uprights stay.
units: {length: mm, angle: deg}
bodies: [ground, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [-34, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150]}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [34, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150]}}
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
geometry:
  crank_l: {radius: 4}                        # 8 mm wide cranks on the motors' layer
  crank_r: {radius: 4}
  rod_l:   {radius: 3, offset: [0, 0, 12]}    # 6 mm rods, one layer up ...
  rod_r:   {radius: 3, offset: [0, 0, 24]}    # ... and the other one above it
  ground:  {radius: 5,                        # the base between the motors, and the frame's uprights
            capsules: [[[-90, -20, 0], [-90, 60, 0], 5], [[90, -20, 0], [90, 60, 0], 5]]}
clearance: {min: 2}
