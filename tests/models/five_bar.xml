<!-- The shipped five-bar (mechanisms/five_bar.yaml) written as MJCF by hand: the tip's revolute joint
     cut, its loop closed by a connect between sites on the two rods; position motors with ctrlrange
     (radians), a free-standing base body welded to the world, meshes left out. -->
<mujoco model="five_bar_mjcf">
  <compiler angle="degree"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base" pos="0 0 0">
      <geom type="box" size="0.05 0.01 0.005"/>
      <body name="crank_l" pos="-0.04 0 0">
        <joint name="motor_l" type="hinge" axis="0 0 1" range="-150 150"/>
        <geom type="capsule" fromto="0 0 0 0 0.06 0" size="0.003"/>
        <body name="rod_l" pos="0 0.06 0">
          <joint name="elbow_l" type="hinge" axis="0 0 1"/>
          <geom type="capsule" fromto="0 0 0 0.04 0.04 0" size="0.003"/>
          <site name="tip" pos="0.04 0.04 0"/>
        </body>
      </body>
      <body name="crank_r" pos="0.04 0 0" euler="0 0 90">
        <joint name="motor_r" type="hinge" axis="0 0 1" range="-150 150"/>
        <geom type="capsule" fromto="0 0 0 0.06 0 0" size="0.003"/>
        <body name="rod_r" pos="0.06 0 0">
          <joint name="elbow_r" type="hinge" axis="0 0 1"/>
          <geom type="capsule" fromto="0 0 0 0.04 0.04 0" size="0.003"/>
          <site name="tip_r" pos="0.04 0.04 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="tip" site1="tip" site2="tip_r"/>
  </equality>
  <actuator>
    <position name="motor_l" joint="motor_l" kp="50" ctrlrange="-2.6179938779914944 2.6179938779914944"/>
    <position name="motor_r" joint="motor_r" kp="50" ctrlrange="-2.6179938779914944 2.6179938779914944"/>
  </actuator>
</mujoco>
