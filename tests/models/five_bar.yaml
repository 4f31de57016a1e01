# The loop closure of five_bar.urdf, in the extended-URDF convention for parallel robots.
closed_loop: [['tip_l', 'tip_r']]
type: ['3d']
name_mot: ['motor_l', 'motor_r']
joint_name: []
joint_type: []
author: linkopt tests   # an extra key: read past
