<?xml version="1.0"?>
<!-- The shipped Clavel delta (mechanisms/delta.yaml) written as a URDF by hand, in metres: three motors turn
     upper arms; each forearm is a parallelogram of two rods with a universal joint at the arm (joint_type
     CARDAN / UJOINT_XY in delta.yaml: the joint frame's x then y; rod_c2's as two revolute joints on a
     cross link) and a ball joint at the platform. The platform hangs from rod_a1 (ball_a1, made SPHERICAL);
     the five other balls are 3d loop closures between a rod tip frame and a platform frame. -->
<robot name="delta_urdf">
  <link name="ground"/>
  <link name="platform"/>
  <link name="tool"/>
  <link name="arm_a"/>
  <joint name="motor_a" type="revolute"><origin xyz="0 0.1 0"/><parent link="ground"/><child link="arm_a"/><axis xyz="-1 0 0"/><limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1" velocity="1"/></joint>
  <link name="rod_a1"/>
  <joint name="elbow_a1" type="revolute"><origin xyz="-0.025 0.08 0" rpy="-2.2935305747837 0 3.14159265358979"/><parent link="arm_a"/><child link="rod_a1"/><axis xyz="1 0 0"/></joint>
  <joint name="ball_a1" type="revolute"><origin xyz="0 0 0.199999999999848" rpy="-2.2935305747837 0 3.14159265358979"/><parent link="rod_a1"/><child link="platform"/><axis xyz="0 0 1"/><limit effort="1" velocity="20"/></joint>
  <link name="rod_a2"/>
  <joint name="elbow_a2" type="revolute"><origin xyz="0.025 0.08 0" rpy="-2.2935305747837 0 3.14159265358979"/><parent link="arm_a"/><child link="rod_a2"/><axis xyz="1 0 0"/></joint>
  <link name="rod_a2_tip"/>
  <joint name="rod_a2_tip_frame" type="fixed"><origin xyz="0 0 0.199999999999848"/><parent link="rod_a2"/><child link="rod_a2_tip"/></joint>
  <link name="platform_a2"/>
  <joint name="platform_a2_frame" type="fixed"><origin xyz="0.05 0 0"/><parent link="platform"/><child link="platform_a2"/></joint>
  <link name="arm_b"/>
  <joint name="motor_b" type="revolute"><origin xyz="-0.086602540378 -0.05 0"/><parent link="ground"/><child link="arm_b"/><axis xyz="0.499999999906659 -0.866025403838329 0"/><limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1" velocity="1"/></joint>
  <link name="rod_b1"/>
  <joint name="elbow_b1" type="revolute"><origin xyz="-0.056782032303 -0.061650635095 0" rpy="-2.29353057473693 0 -1.04719755130438"/><parent link="arm_b"/><child link="rod_b1"/><axis xyz="1 0 0"/></joint>
  <link name="rod_b1_tip"/>
  <joint name="rod_b1_tip_frame" type="fixed"><origin xyz="0 0 0.199999999999416"/><parent link="rod_b1"/><child link="rod_b1_tip"/></joint>
  <link name="platform_b1"/>
  <joint name="platform_b1_frame" type="fixed"><origin xyz="0.011519237886 -0.066650635095 0"/><parent link="platform"/><child link="platform_b1"/></joint>
  <link name="rod_b2"/>
  <joint name="elbow_b2" type="revolute"><origin xyz="-0.081782032303 -0.018349364905 0" rpy="-2.29353057473693 0 -1.04719755130438"/><parent link="arm_b"/><child link="rod_b2"/><axis xyz="1 0 0"/></joint>
  <link name="rod_b2_tip"/>
  <joint name="rod_b2_tip_frame" type="fixed"><origin xyz="0 0 0.199999999999416"/><parent link="rod_b2"/><child link="rod_b2_tip"/></joint>
  <link name="platform_b2"/>
  <joint name="platform_b2_frame" type="fixed"><origin xyz="-0.013480762114 -0.023349364905 0"/><parent link="platform"/><child link="platform_b2"/></joint>
  <link name="arm_c"/>
  <joint name="motor_c" type="revolute"><origin xyz="0.086602540378 -0.05 0"/><parent link="ground"/><child link="arm_c"/><axis xyz="0.499999999906659 0.866025403838329 0"/><limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1" velocity="1"/></joint>
  <link name="rod_c1"/>
  <joint name="elbow_c1" type="revolute"><origin xyz="0.081782032303 -0.018349364905 0" rpy="-2.29353057473693 0 1.04719755130438"/><parent link="arm_c"/><child link="rod_c1"/><axis xyz="1 0 0"/></joint>
  <link name="rod_c1_tip"/>
  <joint name="rod_c1_tip_frame" type="fixed"><origin xyz="0 0 0.199999999999416"/><parent link="rod_c1"/><child link="rod_c1_tip"/></joint>
  <link name="platform_c1"/>
  <joint name="platform_c1_frame" type="fixed"><origin xyz="0.063480762114 -0.023349364905 0"/><parent link="platform"/><child link="platform_c1"/></joint>
  <link name="rod_c2"/>
  <link name="cross_c2"/>
  <joint name="elbow_c2" type="revolute"><origin xyz="0.056782032303 -0.061650635095 0"/><parent link="arm_c"/><child link="cross_c2"/><axis xyz="0.499999999906659 0.866025403838329 0"/></joint>
  <joint name="elbow_c2_y" type="continuous"><parent link="cross_c2"/><child link="rod_c2"/><axis xyz="0.572821961988668 -0.330718913869568 -0.749999999914924"/></joint>
  <link name="rod_c2_tip"/>
  <joint name="rod_c2_tip_frame" type="fixed"><origin xyz="-0.129903810567 0.075 -0.132287565553"/><parent link="rod_c2"/><child link="rod_c2_tip"/></joint>
  <link name="platform_c2"/>
  <joint name="platform_c2_frame" type="fixed"><origin xyz="0.038480762114 -0.066650635095 0"/><parent link="platform"/><child link="platform_c2"/></joint>
  <joint name="tool_frame" type="fixed"><origin xyz="0.025 -0.03 0"/><parent link="platform"/><child link="tool"/></joint>
</robot>
