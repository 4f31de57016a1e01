<?xml version="1.0"?>
<!-- knee_leg_linkopt.yaml as a URDF (metres): the tree ground-hip-thigh-knee-shin-lever-rod and
     ground-knee_m-crank; the loop is closed in knee_leg.yaml by a 6d weld between the frames crank_tip
     and rod_top, as Onshape exports write it: a weld that over-constrains the planar loop. -->
<robot name="knee_leg">
  <link name="ground"/><link name="thigh"/><link name="shin"/><link name="crank"/><link name="rod"/>
  <link name="foot"/><link name="crank_tip"/><link name="rod_top"/>
  <joint name="hip" type="revolute"><origin xyz="0 0 0"/><parent link="ground"/><child link="thigh"/>
    <axis xyz="0 0 1"/><limit lower="-1.0471975511965976" upper="1.0471975511965976"/></joint>
  <joint name="knee_m" type="revolute"><origin xyz="0 0 0"/><parent link="ground"/><child link="crank"/>
    <axis xyz="0 0 1"/><limit lower="-1.0471975511965976" upper="1.0471975511965976"/></joint>
  <joint name="knee" type="continuous"><origin xyz="0 -0.1 0"/><parent link="thigh"/><child link="shin"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="lever" type="continuous"><origin xyz="0.02 0 0" rpy="0 0 0.5"/><parent link="shin"/><child link="rod"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="foot_frame" type="fixed"><origin xyz="0 -0.08 0"/><parent link="shin"/><child link="foot"/></joint>
  <joint name="tip_frame" type="fixed"><origin xyz="0.025 0 0" rpy="0 0 0.3"/><parent link="crank"/>
    <child link="crank_tip"/></joint>
  <joint name="top_frame" type="fixed"><origin xyz="0.052330466669872164 0.08536112849601626 0" rpy="0 0 -0.2"/>
    <parent link="rod"/><child link="rod_top"/></joint>
</robot>
