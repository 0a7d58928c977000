<mujoco model="room">
  <visual>
    <quality numslices="96" numstacks="48" shadowsize="4096"/>
    <headlight ambient="0 0 0" diffuse="0 0 0" specular="0 0 0"/>
    <global offwidth="1024" offheight="1024"/>
  </visual>
  <asset>
    <texture name="floor" type="2d" builtin="checker" width="64" height="64"
             rgb1="0.1898 0.5059 0.4251" rgb2="0.1898 0.5059 0.4251"/>
    <material name="floor" texture="floor" texrepeat="6.8585 6.8585"/>
    <texture name="wall" type="2d" builtin="checker" width="64" height="64"
             rgb1="1.0000 0.4512 0.5513" rgb2="1.0000 0.4512 0.5513"/>
    <material name="wall" texture="wall" texrepeat="4 2" texuniform="false"/>
  </asset>
  <worldbody>
    <light directional="true" castshadow="true" dir="0.421076 0.336861 -0.842152"
           ambient="0.6 0.6 0.6" diffuse="0.35 0.35 0.35"
           specular="0.05 0.05 0.05"/>
    <geom name="floor" type="plane" size="3.5 3.5 0.1" material="floor"/>
    <geom name="wall_px" type="box" pos="3.55 0 1.0" size="0.05 3.6 1.0" material="wall"/>
    <geom name="wall_nx" type="box" pos="-3.55 0 1.0" size="0.05 3.6 1.0" material="wall"/>
    <geom name="wall_py" type="box" pos="0 3.55 1.0" size="3.6 0.05 1.0" material="wall"/>
    <geom name="wall_ny" type="box" pos="0 -3.55 1.0" size="3.6 0.05 1.0" material="wall"/>
    <geom name="object0" type="box" pos="-2.726756 -0.937725 0.425000" quat="0.91259429 0.00000000 0.00000000 -0.40886632" size="0.425000 0.425000 0.425000" rgba="0.0900 0.4950 0.9000 1"/>
    <geom name="object1" type="box" pos="-1.062989 0.870249 0.425000" quat="0.43983010 0.00000000 0.00000000 0.89808100" size="0.425000 0.425000 0.425000" rgba="0.0900 0.4950 0.9000 1"/>
    <geom name="object2" type="box" pos="2.194641 -2.679699 0.425000" quat="0.39777196 0.00000000 0.00000000 -0.91748432" size="0.425000 0.425000 0.425000" rgba="0.0900 0.9000 0.0900 1"/>
    <geom name="object4" type="sphere" pos="2.667030 2.745406 0.450000" quat="0.96269236 0.00000000 0.00000000 0.27059828" size="0.450000" rgba="0.9000 0.0900 0.9000 1"/>
    <geom name="object5" type="sphere" pos="-2.354666 2.510723 0.450000" quat="0.55586474 0.00000000 0.00000000 0.83127275" size="0.450000" rgba="0.0900 0.0900 0.9000 1"/>
    <geom name="object6" type="sphere" pos="2.699259 0.962592 0.450000" quat="0.52581724 0.00000000 0.00000000 0.85059757" size="0.450000" rgba="0.0900 0.9000 0.0900 1"/>
    <geom name="object8" type="cylinder" pos="-2.453612 -2.223073 0.425000" quat="0.38563001 0.00000000 0.00000000 -0.92265351" size="0.300000 0.425000" rgba="0.4950 0.0900 0.9000 1"/>
    <geom name="object9" type="cylinder" pos="2.547035 -0.573709 0.425000" quat="0.55343161 0.00000000 0.00000000 0.83289462" size="0.300000 0.425000" rgba="0.9000 0.4950 0.0900 1"/>
    <geom name="object10" type="cylinder" pos="0.872346 0.716361 0.425000" quat="0.44846254 0.00000000 0.00000000 -0.89380163" size="0.300000 0.425000" rgba="0.0900 0.9000 0.0900 1"/>
    <geom name="object12" type="capsule" pos="-0.766728 2.377361 0.220000" quat="0.63257582 -0.31598708 0.63257582 0.31598708" size="0.220000 0.205000" rgba="0.9000 0.4950 0.0900 1"/>
    <geom name="object13" type="capsule" pos="0.636143 -0.695893 0.220000" quat="0.48620516 -0.51342433 0.48620516 0.51342433" size="0.220000 0.205000" rgba="0.9000 0.4950 0.0900 1"/>
    <geom name="object14" type="capsule" pos="-1.071212 -2.720149 0.220000" quat="0.66877326 -0.22965697 0.66877326 0.22965697" size="0.220000 0.205000" rgba="0.9000 0.0900 0.9000 1"/>
    <geom name="object15" type="capsule" pos="0.626945 2.230855 0.220000" quat="0.64293629 0.29433472 0.64293629 -0.29433472" size="0.220000 0.205000" rgba="0.0900 0.4950 0.9000 1"/>
    <geom name="object16" type="ellipsoid" pos="1.090569 -2.546886 0.340000" quat="0.73660334 0.00000000 0.00000000 0.67632501" size="0.425000 0.260000 0.340000" rgba="0.9000 0.0900 0.9000 1"/>
    <geom name="object17" type="ellipsoid" pos="-0.808703 -0.609646 0.340000" quat="0.46985585 0.00000000 0.00000000 -0.88274316" size="0.425000 0.260000 0.340000" rgba="0.0900 0.4950 0.9000 1"/>
    <geom name="object18" type="ellipsoid" pos="-2.783434 0.753620 0.340000" quat="0.29647957 0.00000000 0.00000000 -0.95503920" size="0.425000 0.260000 0.340000" rgba="0.0900 0.9000 0.9000 1"/>
    <camera name="eye" pos="0.0 0.0 1.6" fovy="70.0"
            xyaxes="0 -1 0 0.581035161 0 0.813878457"/>
  </worldbody>
</mujoco>
