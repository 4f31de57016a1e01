linkopt: 1
name: stewart-gough
description: >
  6-6 Stewart-Gough platform. Six legs, each a universal joint on the base
  (radius 100 mm, in pairs 15 deg either side of 0, 120 and 240 deg), a
  prismatic motor along the leg and a ball joint on the platform (radius 60 mm,
  pairs about 60, 180 and 300 deg), the platform 150 mm above the base at rest.
  End-effector variables: x, y, z of the platform centre and its roll, pitch,
  yaw (Z-Y-X angles about the world axes). What the initial design gets wrong:
  the motors' stroke (45 mm either way) is too short for the box: 10 of its 729
  targets need a leg to extend beyond it (up to 49.2 mm by the closed-form leg
  lengths): the platform's tilts swing its wide-set ball joints too far; no
  sample comes within alpha- of a singularity. check takes about two minutes
  for the 729 targets. One design parameter: the platform radius (its ball
  joints move radially, and each leg's prismatic axis turns with them, so the
  legs stay straight to within 0.3 deg over 40..80 mm and 0.7 deg at 30 mm).
units: {length: mm, angle: deg}
bodies: [ground, lower_0, lower_1, lower_2, lower_3, lower_4, lower_5, upper_0, upper_1, upper_2, upper_3, upper_4, upper_5, platform]
ground: ground
joints:
  base_0: {type: universal, bodies: [ground, lower_0], at: [96.592582629, -25.88190451, 0], axes: [[0.292117224, -0.956382522, 0], [0.894728598, 0.273285666, 0.353236012]]}
  leg_0: {type: prismatic, bodies: [lower_0, upper_0], at: [69.50949475, -34.154155691, 75], axis: [-0.337828748, -0.103186323, 0.935534243], motor: {range: [-45, 45]}}
  top_0: {type: spherical, bodies: [upper_0, platform], at: [42.426406871, -42.426406871, 150]}
  base_1: {type: universal, bodies: [ground, lower_1], at: [96.592582629, 25.88190451, 0], axes: [[-0.292117224, -0.956382522, 0], [0.894728598, -0.273285666, 0.353236012]]}
  leg_1: {type: prismatic, bodies: [lower_1, upper_1], at: [69.50949475, 34.154155691, 75], axis: [-0.337828748, 0.103186323, 0.935534243], motor: {range: [-45, 45]}}
  top_1: {type: spherical, bodies: [upper_1, platform], at: [42.426406871, 42.426406871, 150]}
  base_2: {type: universal, bodies: [ground, lower_2], at: [-25.88190451, 96.592582629, 0], axes: [[0.682192948, 0.731172197, 0], [-0.684036628, 0.638214863, 0.353236012]]}
  leg_2: {type: prismatic, bodies: [lower_2, upper_2], at: [-5.176380902, 77.274066103, 75], axis: [0.258276351, -0.240975116, 0.935534243], motor: {range: [-45, 45]}}
  top_2: {type: spherical, bodies: [upper_2, platform], at: [15.529142706, 57.955549577, 150]}
  base_3: {type: universal, bodies: [ground, lower_3], at: [-70.710678119, 70.710678119, 0], axes: [[0.974310171, 0.225210324, 0], [-0.21069197, 0.911500528, 0.353236012]]}
  leg_3: {type: prismatic, bodies: [lower_3, upper_3], at: [-64.333113848, 43.119910412, 75], axis: [0.079552397, -0.34416144, 0.935534243], motor: {range: [-45, 45]}}
  top_3: {type: spherical, bodies: [upper_3, platform], at: [-57.955549577, 15.529142706, 150]}
  base_4: {type: universal, bodies: [ground, lower_4], at: [-70.710678119, -70.710678119, 0], axes: [[-0.974310171, 0.225210324, 0], [-0.21069197, -0.911500528, 0.353236012]]}
  leg_4: {type: prismatic, bodies: [lower_4, upper_4], at: [-64.333113848, -43.119910412, 75], axis: [0.079552397, 0.34416144, 0.935534243], motor: {range: [-45, 45]}}
  top_4: {type: spherical, bodies: [upper_4, platform], at: [-57.955549577, -15.529142706, 150]}
  base_5: {type: universal, bodies: [ground, lower_5], at: [-25.88190451, -96.592582629, 0], axes: [[-0.682192948, 0.731172197, 0], [-0.684036628, -0.638214863, 0.353236012]]}
  leg_5: {type: prismatic, bodies: [lower_5, upper_5], at: [-5.176380902, -77.274066103, 75], axis: [0.258276351, 0.240975116, 0.935534243], motor: {range: [-45, 45]}}
  top_5: {type: spherical, bodies: [upper_5, platform], at: [15.529142706, -57.955549577, 150]}
end_effector:
  x: {point: {body: platform, at: [0, 0, 150]}, coordinate: x, range: [-20, 20]}
  y: {point: {body: platform, at: [0, 0, 150]}, coordinate: y, range: [-20, 20]}
  z: {point: {body: platform, at: [0, 0, 150]}, coordinate: z, range: [130, 170]}
  roll:  {body: platform, rotation: roll,  range: [-10, 10]}
  pitch: {body: platform, rotation: pitch, range: [-10, 10]}
  yaw:   {body: platform, rotation: yaw,   range: [-15, 15]}
design:
  platform_radius: {value: 60, bounds: [30, 80], moves: [{joint: top_0, field: at.x, scale: 0.707106781}, {joint: top_0, field: at.y, scale: -0.707106781}, {joint: leg_0, field: axis.rx, scale: 0.236393621}, {joint: leg_0, field: axis.ry, scale: 0.236393621}, {joint: leg_0, field: axis.rz, scale: 0.111437021}, {joint: top_1, field: at.x, scale: 0.707106781}, {joint: top_1, field: at.y, scale: 0.707106781}, {joint: leg_1, field: axis.rx, scale: -0.236393621}, {joint: leg_1, field: axis.ry, scale: 0.236393621}, {joint: leg_1, field: axis.rz, scale: -0.111437021}, {joint: top_2, field: at.x, scale: 0.258819045}, {joint: top_2, field: at.y, scale: 0.965925826}, {joint: leg_2, field: axis.rx, scale: -0.322919691}, {joint: leg_2, field: axis.ry, scale: 0.086526070}, {joint: leg_2, field: axis.rz, scale: 0.111437021}, {joint: top_3, field: at.x, scale: -0.965925826}, {joint: top_3, field: at.y, scale: 0.258819045}, {joint: leg_3, field: axis.rx, scale: -0.086526070}, {joint: leg_3, field: axis.ry, scale: -0.322919691}, {joint: leg_3, field: axis.rz, scale: -0.111437021}, {joint: top_4, field: at.x, scale: -0.965925826}, {joint: top_4, field: at.y, scale: -0.258819045}, {joint: leg_4, field: axis.rx, scale: 0.086526070}, {joint: leg_4, field: axis.ry, scale: -0.322919691}, {joint: leg_4, field: axis.rz, scale: 0.111437021}, {joint: top_5, field: at.x, scale: 0.258819045}, {joint: top_5, field: at.y, scale: -0.965925826}, {joint: leg_5, field: axis.rx, scale: 0.322919691}, {joint: leg_5, field: axis.ry, scale: 0.086526070}, {joint: leg_5, field: axis.rz, scale: -0.111437021}]}
tolerance: {position: 0.25}   # each coordinate of each joint location within ±0.25 mm (a printer, a mill)
