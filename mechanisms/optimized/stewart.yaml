# Optimized by linkopt 0.1.0 from mechanisms/stewart.yaml (seed 0) on 2026-12-15T06:45:02+00:00.
# f_design 6.93266e-06 -> 3.2707e-17 (reachability 3.27e-17, singularity 0); passes; 4 iterations, 24 evaluations, 505 s.
# singularity: holds the initial design's reference length and alpha_minus.
# tolerance certificate (linkopt check --tolerance): 50 of 50 copies pass at ±0.25 mm (100.0 %, 95 % interval 92.9–100.0 %; required 95 %).
# and `linkopt check --tolerance --config stewart --trials 200` (each copy judged on the box's 64 corners, 17 min on 2 busy cores): 200 of 200 copies pass at ±0.25 mm (100.0 %, 95 % interval 98.1–100.0 %).
linkopt: 1
name: stewart-gough
description: >
  The design of mechanisms/stewart.yaml, optimized by linkopt (4
  iterations, configs/stewart.yaml); it passes linkopt check (all 729 targets)
  and linkopt check --tolerance --config stewart (its copies judged on the 64
  corners of the box). What follows describes the initial design. 6-6 Stewart-Gough
  platform. Six legs, each a universal joint on the base (radius 100 mm, in
  pairs 15 deg either side of 0, 120 and 240 deg), a prismatic motor along the
  leg and a ball joint on the platform (radius 60 mm, pairs about 60, 180 and
  300 deg), the platform 150 mm above the base at rest. End-effector variables:
  x, y, z of the platform centre and its roll, pitch, yaw (Z-Y-X angles about
  the world axes). What the initial design gets wrong: the motors' stroke (45 mm
  either way) is too short for the box: 10 of its 729 targets need a leg to
  extend beyond it (up to 49.2 mm by the closed-form leg lengths): the
  platform's tilts swing its wide-set ball joints too far; no sample comes
  within alpha- of a singularity. check takes about two minutes for the 729
  targets. One design parameter: the platform radius (its ball joints move
  radially, and each leg's prismatic axis turns with them, so the legs stay
  straight to within 0.3 deg over 40..80 mm and 0.7 deg at 30 mm).
units: {length: mm, angle: deg}
bodies: [ground, lower_0, lower_1, lower_2, lower_3, lower_4, lower_5, upper_0, upper_1, upper_2, upper_3, upper_4, upper_5, platform]
ground: ground
joints:
  base_0: {type: universal, bodies: [ground, lower_0], at: [96.592582629, -25.88190451, 0], axes: [[0.292117223862, -0.956382521548, 0], [0.894728598283, 0.273285665883, 0.353236012089]]}
  leg_0: {type: prismatic, bodies: [lower_0, upper_0], at: [69.50949475, -34.154155691, 75], axis: [-0.391801690052, -0.0394778815503, 0.91920233493], motor: {range: [-45, 45]}}
  top_0: {type: spherical, bodies: [upper_0, platform], at: [32.6983363326, -32.6983363326, 150]}
  base_1: {type: universal, bodies: [ground, lower_1], at: [96.592582629, 25.88190451, 0], axes: [[-0.292117223862, -0.956382521548, 0], [0.894728598283, -0.273285665883, 0.353236012089]]}
  leg_1: {type: prismatic, bodies: [lower_1, upper_1], at: [69.50949475, 34.154155691, 75], axis: [-0.391801690052, 0.0394778815503, 0.91920233493], motor: {range: [-45, 45]}}
  top_1: {type: spherical, bodies: [upper_1, platform], at: [32.6983363326, 32.6983363326, 150]}
  base_2: {type: universal, bodies: [ground, lower_2], at: [-25.88190451, 96.592582629, 0], axes: [[0.682192948011, 0.731172197012, 0], [-0.684036627833, 0.638214863197, 0.353236012005]]}
  leg_2: {type: prismatic, bodies: [lower_2, upper_2], at: [-5.176380902, 77.274066103, 75], axis: [0.230779098787, -0.319006290153, 0.919225758128], motor: {range: [-45, 45]}}
  top_2: {type: spherical, bodies: [upper_2, platform], at: [11.9684217596, 44.6667580922, 150]}
  base_3: {type: universal, bodies: [ground, lower_3], at: [-70.710678119, 70.710678119, 0], axes: [[0.974310171317, 0.225210324073, 0], [-0.210691970032, 0.911500528501, 0.353236012187]]}
  leg_3: {type: prismatic, bodies: [lower_3, upper_3], at: [-64.333113848, 43.119910412, 75], axis: [0.160882269841, -0.359346919406, 0.919231574068], motor: {range: [-45, 45]}}
  top_3: {type: spherical, bodies: [upper_3, platform], at: [-44.6667580922, 11.9684217596, 150]}
  base_4: {type: universal, bodies: [ground, lower_4], at: [-70.710678119, -70.710678119, 0], axes: [[-0.974310171317, 0.225210324073, 0], [-0.210691970032, -0.911500528501, 0.353236012187]]}
  leg_4: {type: prismatic, bodies: [lower_4, upper_4], at: [-64.333113848, -43.119910412, 75], axis: [0.160882269841, 0.359346919406, 0.919231574068], motor: {range: [-45, 45]}}
  top_4: {type: spherical, bodies: [upper_4, platform], at: [-44.6667580922, -11.9684217596, 150]}
  base_5: {type: universal, bodies: [ground, lower_5], at: [-25.88190451, -96.592582629, 0], axes: [[-0.682192948011, 0.731172197012, 0], [-0.684036627833, -0.638214863197, 0.353236012005]]}
  leg_5: {type: prismatic, bodies: [lower_5, upper_5], at: [-5.176380902, -77.274066103, 75], axis: [0.230779098787, 0.319006290153, 0.919225758128], motor: {range: [-45, 45]}}
  top_5: {type: spherical, bodies: [upper_5, platform], at: [11.9684217596, -44.6667580922, 150]}
end_effector:
  x: {point: {body: platform, at: [0, 0, 150]}, coordinate: x, range: [-20, 20]}
  y: {point: {body: platform, at: [0, 0, 150]}, coordinate: y, range: [-20, 20]}
  z: {point: {body: platform, at: [0, 0, 150]}, coordinate: z, range: [130, 170]}
  roll: {body: platform, rotation: roll, range: [-10, 10]}
  pitch: {body: platform, rotation: pitch, range: [-10, 10]}
  yaw: {body: platform, rotation: yaw, range: [-15, 15]}
design:
  platform_radius: {value: 46.2424307052, bounds: [30, 80], moves: [{joint: top_0, field: at.x, scale: 0.707106781}, {joint: top_0, field: at.y, scale: -0.707106781}, {joint: leg_0, field: axis.rx, scale: 0.236393621}, {joint: leg_0, field: axis.ry, scale: 0.236393621}, {joint: leg_0, field: axis.rz, scale: 0.111437021}, {joint: top_1, field: at.x, scale: 0.707106781}, {joint: top_1, field: at.y, scale: 0.707106781}, {joint: leg_1, field: axis.rx, scale: -0.236393621}, {joint: leg_1, field: axis.ry, scale: 0.236393621}, {joint: leg_1, field: axis.rz, scale: -0.111437021}, {joint: top_2, field: at.x, scale: 0.258819045}, {joint: top_2, field: at.y, scale: 0.965925826}, {joint: leg_2, field: axis.rx, scale: -0.322919691}, {joint: leg_2, field: axis.ry, scale: 0.08652607}, {joint: leg_2, field: axis.rz, scale: 0.111437021}, {joint: top_3, field: at.x, scale: -0.965925826}, {joint: top_3, field: at.y, scale: 0.258819045}, {joint: leg_3, field: axis.rx, scale: -0.08652607}, {joint: leg_3, field: axis.ry, scale: -0.322919691}, {joint: leg_3, field: axis.rz, scale: -0.111437021}, {joint: top_4, field: at.x, scale: -0.965925826}, {joint: top_4, field: at.y, scale: -0.258819045}, {joint: leg_4, field: axis.rx, scale: 0.08652607}, {joint: leg_4, field: axis.ry, scale: -0.322919691}, {joint: leg_4, field: axis.rz, scale: 0.111437021}, {joint: top_5, field: at.x, scale: 0.258819045}, {joint: top_5, field: at.y, scale: -0.965925826}, {joint: leg_5, field: axis.rx, scale: 0.322919691}, {joint: leg_5, field: axis.ry, scale: 0.08652607}, {joint: leg_5, field: axis.rz, scale: -0.111437021}]}
singularity: {reference_length: 219.317121995, alpha_minus: 45.8061830403}
tolerance: {position: 0.25}
