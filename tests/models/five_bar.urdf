<?xml version="1.0"?>
<!-- The shipped five-bar (mechanisms/five_bar.yaml) written as a URDF by hand, in metres: a tree
     (the tip left out), the loop closed in five_bar.yaml by a 3d contact between the frames tip_l
     and tip_r. crank_r's frame is turned 90 deg about z (rpy) and its motor axis is not normalized,
     as CAD exports have them; meshes, materials and inertias are there to be ignored. -->
<robot name="five_bar_urdf">
  <link name="ground">
    <visual><geometry><mesh filename="package://five_bar/meshes/base.stl"/></geometry></visual>
    <inertial><mass value="1.0"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <link name="crank_l"><collision><geometry><cylinder radius="0.002" length="0.06"/></geometry></collision></link>
  <link name="crank_r"/>
  <link name="rod_l"/>
  <link name="rod_r"/>
  <link name="tip_l"/>
  <link name="tip_r"/>
  <link name="unused_marker"/>
  <joint name="motor_l" type="revolute">
    <origin xyz="-0.04 0 0" rpy="0 0 0"/>
    <parent link="ground"/><child link="crank_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1" velocity="1"/>
  </joint>
  <joint name="motor_r" type="revolute">
    <origin xyz="0.04 0 0" rpy="0 0 1.5707963267948966"/>
    <parent link="ground"/><child link="crank_r"/>
    <axis xyz="0 0 2"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow_l" type="continuous">
    <origin xyz="0 0.06 0"/>
    <parent link="crank_l"/><child link="rod_l"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="elbow_r" type="revolute">
    <origin xyz="0.06 0 0"/>
    <parent link="crank_r"/><child link="rod_r"/>
    <axis xyz="0 0 1"/>
    <limit effort="1" velocity="20"/>
  </joint>
  <joint name="tip_l_frame" type="fixed">
    <origin xyz="0.04 0.04 0"/>
    <parent link="rod_l"/><child link="tip_l"/>
  </joint>
  <joint name="tip_r_frame" type="fixed">
    <origin xyz="0.04 0.04 0"/>
    <parent link="rod_r"/><child link="tip_r"/>
  </joint>
</robot>
