<!-- knee_leg_linkopt.yaml as MJCF, written by hand: the four-bar's crank-rod joint cut and closed by a
     weld between the crank and the rod (over-constraining the planar loop, as a weld does), the hip and
     knee driven by motor actuators (torques: their ranges are the joints' ranges). -->
<mujoco model="knee_leg_mjcf">
  <compiler angle="radian"/>
  <worldbody>
    <body name="thigh">
      <joint name="hip" axis="0 0 1" range="-1.0471975511965976 1.0471975511965976" limited="true"/>
      <geom type="capsule" fromto="0 0 0 0 -0.1 0" size="0.004"/>
      <body name="shin" pos="0 -0.1 0">
        <joint name="knee" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0 -0.08 0" size="0.004"/>
        <site name="foot" pos="0 -0.08 0"/>
        <body name="rod" pos="0.02 0 0">
          <joint name="lever" axis="0 0 1"/>
          <geom type="capsule" fromto="0 0 0 0.005 0.1 0" size="0.002"/>
        </body>
      </body>
    </body>
    <body name="crank">
      <joint name="knee_m" axis="0 0 1" range="-1.0471975511965976 1.0471975511965976" limited="true"/>
      <geom type="capsule" fromto="0 0 0 0.025 0 0" size="0.003"/>
    </body>
  </worldbody>
  <equality>
    <weld name="rod_top" body1="crank" body2="rod" anchor="0.005 0.1 0"/>
  </equality>
  <actuator>
    <motor name="hip_motor" joint="hip" ctrlrange="-5 5"/>
    <motor name="knee_motor" joint="knee_m" ctrlrange="-5 5"/>
  </actuator>
</mujoco>
