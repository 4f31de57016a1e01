linkopt: 1
name: planar-3rpr
description: >
  Planar 3-RPR: three legs from grounded pivots on a 100 mm circle (90, 210, 330 deg) to a platform
  of radius 30 mm, each a prismatic motor between two revolute joints; the platform's joints sit
  20 deg ahead of the pivots, so the three legs' lines meet at the centre (a type II singularity)
  at yaw -20 deg there, inside the box.
units: {length: mm, angle: deg}
bodies: [ground, pivot_a, piston_a, pivot_b, piston_b, pivot_c, piston_c, platform]
ground: ground
joints:
  base_a: {type: revolute, bodies: [ground, pivot_a], at: [0, 100, 0], axis: [0, 0, 1]}
  leg_a: {type: prismatic, bodies: [pivot_a, piston_a], at: [0, 100, 0], axis: [-0.141450323, -0.989945355, 0], motor: {range: [-40, 40]}}
  top_a: {type: revolute, bodies: [piston_a, platform], at: [-10.2606043, 28.190778624, 0], axis: [0, 0, 1]}
  base_b: {type: revolute, bodies: [ground, pivot_b], at: [-86.602540378, -50, 0], axis: [0, 0, 1]}
  leg_b: {type: prismatic, bodies: [pivot_b, piston_b], at: [-86.602540378, -50, 0], axis: [0.928042987, 0.372473104, 0], motor: {range: [-40, 40]}}
  top_b: {type: revolute, bodies: [piston_b, platform], at: [-19.283628291, -22.981333294, 0], axis: [0, 0, 1]}
  base_c: {type: revolute, bodies: [ground, pivot_c], at: [86.602540378, -50, 0], axis: [0, 0, 1]}
  leg_c: {type: prismatic, bodies: [pivot_c, piston_c], at: [86.602540378, -50, 0], axis: [-0.786592664, 0.617472251, 0], motor: {range: [-40, 40]}}
  top_c: {type: revolute, bodies: [piston_c, platform], at: [29.54423259, -5.20944533, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: platform, at: [0, 0, 0]}, coordinate: x, range: [-5, 5]}
  y: {point: {body: platform, at: [0, 0, 0]}, coordinate: y, range: [-5, 5]}
  yaw: {body: platform, rotation: yaw, range: [-30, 30]}
