<!-- The shipped Clavel delta (mechanisms/delta.yaml) written as MJCF by hand: every body at the identity
     orientation, the universal joints as two hinges through the elbow (NAME_0, NAME_1), the platform on
     rod_a1's ball joint, the five other balls connect equalities; position motors with ctrlrange. -->
<mujoco model="delta_mjcf">
  <compiler angle="radian"/>
  <option gravity="0 0 0" timestep="0.001" integrator="implicitfast"/>
  <default><equality solref="0.004 1"/></default>
  <worldbody>
    <body name="arm_a" pos="0 0.1 0">
      <joint name="motor_a" type="hinge" axis="-1 0 0" range="-1.5707963267948966 1.5707963267948966"/>
      <geom type="capsule" fromto="0 0 0 0 0.08 0" size="0.004"/>
      <body name="rod_a1" pos="-0.025 0.08 0">
        <joint name="elbow_a1_0" type="hinge" axis="-1 0 0"/>
        <joint name="elbow_a1_1" type="hinge" axis="0 0.66143782789769 -0.749999999883991"/>
        <geom type="capsule" fromto="0 0 0 0 -0.15 -0.132287565553" size="0.002"/>
        <body name="platform" pos="0 -0.15 -0.132287565553">
          <joint name="ball_a1" type="ball"/>
          <geom type="cylinder" pos="0.025 -0.03 0" size="0.03 0.003"/>
          <site name="tool" pos="0.025 -0.03 0"/>
        </body>
      </body>
      <body name="rod_a2" pos="0.025 0.08 0">
        <joint name="elbow_a2_0" type="hinge" axis="-1 0 0"/>
        <joint name="elbow_a2_1" type="hinge" axis="0 0.66143782789769 -0.749999999883991"/>
        <geom type="capsule" fromto="0 0 0 0 -0.15 -0.132287565553" size="0.002"/>
      </body>
    </body>
    <body name="arm_b" pos="-0.086602540378 -0.05 0">
      <joint name="motor_b" type="hinge" axis="0.499999999906659 -0.866025403838329 0" range="-1.5707963267948966 1.5707963267948966"/>
      <geom type="capsule" fromto="0 0 0 -0.069282032303 -0.04 0" size="0.004"/>
      <body name="rod_b1" pos="-0.056782032303 -0.061650635095 0">
        <joint name="elbow_b1_0" type="hinge" axis="0.499999999906659 -0.866025403838329 0"/>
        <joint name="elbow_b1_1" type="hinge" axis="-0.572821961988668 -0.330718913869568 -0.749999999914924"/>
        <geom type="capsule" fromto="0 0 0 0.129903810567 0.075 -0.132287565553" size="0.002"/>
      </body>
      <body name="rod_b2" pos="-0.081782032303 -0.018349364905 0">
        <joint name="elbow_b2_0" type="hinge" axis="0.499999999906659 -0.866025403838329 0"/>
        <joint name="elbow_b2_1" type="hinge" axis="-0.572821961988668 -0.330718913869568 -0.749999999914924"/>
        <geom type="capsule" fromto="0 0 0 0.129903810567 0.075 -0.132287565553" size="0.002"/>
      </body>
    </body>
    <body name="arm_c" pos="0.086602540378 -0.05 0">
      <joint name="motor_c" type="hinge" axis="0.499999999906659 0.866025403838329 0" range="-1.5707963267948966 1.5707963267948966"/>
      <geom type="capsule" fromto="0 0 0 0.069282032303 -0.04 0" size="0.004"/>
      <body name="rod_c1" pos="0.081782032303 -0.018349364905 0">
        <joint name="elbow_c1_0" type="hinge" axis="0.499999999906659 0.866025403838329 0"/>
        <joint name="elbow_c1_1" type="hinge" axis="0.572821961988668 -0.330718913869568 -0.749999999914924"/>
        <geom type="capsule" fromto="0 0 0 -0.129903810567 0.075 -0.132287565553" size="0.002"/>
      </body>
      <body name="rod_c2" pos="0.056782032303 -0.061650635095 0">
        <joint name="elbow_c2_0" type="hinge" axis="0.499999999906659 0.866025403838329 0"/>
        <joint name="elbow_c2_1" type="hinge" axis="0.572821961988668 -0.330718913869568 -0.749999999914924"/>
        <geom type="capsule" fromto="0 0 0 -0.129903810567 0.075 -0.132287565553" size="0.002"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="ball_a2" body1="rod_a2" body2="platform" anchor="0 -0.15 -0.132287565553"/>
    <connect name="ball_b1" body1="rod_b1" body2="platform" anchor="0.129903810567 0.075 -0.132287565553"/>
    <connect name="ball_b2" body1="rod_b2" body2="platform" anchor="0.129903810567 0.075 -0.132287565553"/>
    <connect name="ball_c1" body1="rod_c1" body2="platform" anchor="-0.129903810567 0.075 -0.132287565553"/>
    <connect name="ball_c2" body1="rod_c2" body2="platform" anchor="-0.129903810567 0.075 -0.132287565553"/>
  </equality>
  <actuator>
    <position name="motor_a" joint="motor_a" kp="50" ctrlrange="-1.5707963267948966 1.5707963267948966"/>
    <position name="motor_b" joint="motor_b" kp="50" ctrlrange="-1.5707963267948966 1.5707963267948966"/>
    <position name="motor_c" joint="motor_c" kp="50" ctrlrange="-1.5707963267948966 1.5707963267948966"/>
  </actuator>
</mujoco>
