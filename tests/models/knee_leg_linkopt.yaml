linkopt: 1
name: knee-leg
description: >
  A leg whose knee is driven through a four-bar: the hip motor turns the thigh, the knee motor
  (coaxial with it) turns a crank whose rod pushes a lever on the shin. Planar, every joint about
  z; the foot's x and the shin's yaw are the end effector (straight at rest, the foot cannot
  move up or down there). Written by hand for tests/test_import.py (its URDF
  and MJCF twins are knee_leg.urdf and knee_leg.xml).
units: {length: mm, angle: deg}
bodies: [ground, thigh, shin, crank, rod]
ground: ground
joints:
  hip:     {type: revolute, bodies: [ground, thigh], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-60, 60]}}
  knee_m:  {type: revolute, bodies: [ground, crank], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-60, 60]}}
  knee:    {type: revolute, bodies: [thigh, shin], at: [0, -100, 0], axis: [0, 0, 1]}
  lever:   {type: revolute, bodies: [shin, rod], at: [20, -100, 0], axis: [0, 0, 1]}
  rod_top: {type: revolute, bodies: [crank, rod], at: [25, 0, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: shin, at: [0, -180, 0]}, coordinate: x, range: [-10, 10]}
  yaw: {body: shin, rotation: yaw, range: [-10, 10]}
