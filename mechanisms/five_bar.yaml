linkopt: 1
name: five-bar
description: >
  Symmetric planar five-bar. Two grounded motors drive cranks; two rods meet at
  the tip, whose x and y are the end-effector variables. The initial design has a
  forward singularity (the rods become collinear) crossing the target box, and the
  top corners of the box are out of reach. Three symmetric design parameters move
  the motors, the elbows and the tip.
units: {length: mm, angle: deg}
bodies: [ground, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [-40, 0, 0], axis: [0, 0, 1],
            motor: {range: [-150, 150]}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [40, 0, 0], axis: [0, 0, 1],
            motor: {range: [-150, 150]}}
  elbow_l: {type: revolute, bodies: [crank_l, rod_l], at: [-40, 60, 0], axis: [0, 0, 1]}
  elbow_r: {type: revolute, bodies: [crank_r, rod_r], at: [40, 60, 0], axis: [0, 0, 1]}
  tip:     {type: revolute, bodies: [rod_l, rod_r], at: [0, 100, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: rod_l, joint: tip}, coordinate: x, range: [-30, 30]}
  y: {point: {body: rod_l, joint: tip}, coordinate: y, range: [50, 110]}
design:
  half_base: {value: 40, bounds: [15, 80],
              moves: [{joint: motor_l, field: at.x, scale: -1}, {joint: motor_r, field: at.x}]}
  elbow_y:   {value: 60, bounds: [20, 100], moves: [{joint: elbow_l, field: at.y}, {joint: elbow_r, field: at.y}]}
  tip_y:     {value: 100, bounds: [60, 160], moves: [{joint: tip, field: at.y}]}
tolerance: {position: 0.25}   # each coordinate of each joint location within ±0.25 mm (a printer, a mill)
