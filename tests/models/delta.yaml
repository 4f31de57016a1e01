# The loop closures of delta.urdf (the extended-URDF convention for parallel robots): five balls at the platform.
closed_loop: [['rod_a2_tip', 'platform_a2'], ['rod_b1_tip', 'platform_b1'], ['rod_b2_tip', 'platform_b2'], ['rod_c1_tip', 'platform_c1'], ['rod_c2_tip', 'platform_c2']]
type: ['3d', '3d', '3d', '3d', '3d']
name_mot: ['motor_a', 'motor_b', 'motor_c']
joint_name: ['elbow_a1', 'ball_a1', 'elbow_a2', 'elbow_b1', 'elbow_b2', 'elbow_c1']
joint_type: ['CARDAN', 'SPHERICAL', 'CARDAN', 'UJOINT_XY', 'UJOINT_XY', 'UJOINT_XY']
