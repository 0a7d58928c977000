<mujoco model="agent">
  <compiler angle="radian"/>

  <worldbody>
    <body name="base">
      <joint name="base_x" type="slide" axis="1 0 0"/>
      <joint name="base_y" type="slide" axis="0 1 0"/>
      <geom size="0.2 0.05" pos="0 0 0.05" type="cylinder" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>
      <geom size="0.03 0.725" pos="0 0 0.725" quat="0 1 0 0" type="cylinder" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>
      <body name="segment1" pos="0 0 1.45">
        <joint name="theta1"/>
        <geom size="0.03 0.5" pos="0.5 0 0" quat="0.707107 0 -0.707107 0" type="capsule" contype="0" conaffinity="0" rgba="0.8 0.3 0.2 1"/>
        <body name="segment2" pos="1 0 0">
          <joint name="theta2" range="-1 1" axis="0 1 0" limited="true"/>
          <geom size="0.03 0.125" pos="0.125 0 0" quat="0.707107 0 -0.707107 0" type="capsule" contype="0" conaffinity="0" rgba="0.2 0.6 0.3 1"/>
          <body name="segment3" pos="0.25 0 0">
            <joint name="theta3" range="-1 1" axis="0 1 0" limited="true"/>
            <geom size="0.03 0.125" pos="0.125 0 0" quat="0.707107 0 -0.707107 0" type="capsule" contype="0" conaffinity="0" rgba="0.2 0.3 0.8 1"/>
            <body name="wrist" pos="0.25 0 0">
              <geom size="0.04 0.03 0.03" type="box" contype="0" conaffinity="0" rgba="0.1 0.1 0.1 1"/>
              <site name="sensor" size="0.04"/>
              <camera name="eye" quat="0.628696 0.323637 -0.323637 -0.628696" mode="track" fovy="70"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
