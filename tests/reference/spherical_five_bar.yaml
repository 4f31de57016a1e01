linkopt: 1
name: spherical-five-bar
description: >
  A spherical five-bar: two grounded motors and three passive revolute joints, every axis through
  the centre (0, 0, 0); the tip's x and y (a point 60 mm out along the tip axis) are the end effector.
  Its initial design passes check; a built copy with its joints a little off cannot move at all
  (its axes miss the centre), which the tolerance certificate must say (issue 23, item 17).
units: {length: mm, angle: deg}
bodies: [ground, crank_l, crank_r, link_l, link_r]
ground: ground
joints:
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [60, 0, 0], axis: [1, 0, 0], motor: {range: [-90, 90]}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [0, 60, 0], axis: [0, 1, 0], motor: {range: [-90, 90]}}
  elbow_l: {type: revolute, bodies: [crank_l, link_l], at: [40, 20, 40], axis: [0.666666666667, 0.333333333333, 0.666666666667]}
  elbow_r: {type: revolute, bodies: [crank_r, link_r], at: [20, 40, 40], axis: [0.333333333333, 0.666666666667, 0.666666666667]}
  tip:     {type: revolute, bodies: [link_l, link_r], at: [0, 0, 60], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: link_l, joint: tip}, coordinate: x, range: [-5, 5]}
  y: {point: {body: link_l, joint: tip}, coordinate: y, range: [-5, 5]}
tolerance: {position: 0.25}
config: {robustness: {trials: 30}}
design:
  tip_z: {value: 60, bounds: [50, 70], moves: [{joint: tip, field: at.z}]}

