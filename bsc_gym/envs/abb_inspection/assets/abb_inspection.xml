<!--
  ABB IRB 4600-60/2.05, our own model of its kinematics (d1 0.495, a1 0.175, a2 0.900,
  a3 0.175, d4 0.960, d6 0.135 m; the product specification): at q = 0 every body frame is
  aligned with the world, the upper arm vertical, the forearm along +X. Link masses are
  estimates (no public model has them): 110 / 55 / 60 / 20 / 8 / 1.5 kg for links 1-6,
  a 2 kg gripper; joint servos as on the UR5 (integrated velocity into a stiff set-point,
  gravity compensated), within the speed limits 175 / 175 / 175 / 250 / 250 / 360 deg/s.
  The gripper: two fingers sliding along X_b (position servos, 50 mm stroke each), a
  centre camera at the palm looking along -Z_b with its image axes on X_b (right) and
  Y_b (up), and a side camera above it tilted onto the fingertips. Objects sit on a
  table in front of the robot; their poses are set per episode.
-->
<mujoco model="bsc_abb_inspection">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" gravity="0 0 -9.81" cone="elliptic"
          impratio="10"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.55 0.55 0.55" diffuse="0.45 0.45 0.45"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="128" height="128"
             rgb1="0.42 0.42 0.45" rgb2="0.38 0.38 0.41"/>
    <material name="floor" texture="grid" texrepeat="10 10"/>
    <material name="abb" rgba="0.92 0.45 0.1 1"/>
    <material name="dark" rgba="0.15 0.15 0.17 1"/>
    <material name="table" rgba="0.35 0.3 0.25 1"/>
    <material name="matte" specular="0" shininess="0"/>
  </asset>
  <default>
    <joint damping="20" armature="1"/>
    <default class="link">
      <geom type="capsule" contype="0" conaffinity="0" group="1" material="abb"/>
    </default>
    <default class="finger">
      <geom type="box" material="dark" friction="1.5 0.01 0.001" condim="4" solref="0.004 1"
            group="3"/>
      <joint type="slide" damping="5" armature="0.05" range="0 0.05"/>
    </default>
  </default>
  <worldbody>
    <light pos="1.5 -1.5 3" dir="-0.2 0.5 -1" directional="true"/>
    <camera name="side" pos="0.9 -2.6 1.6" xyaxes="1 0 0 0 0.45 0.89" fovy="50"/>
    <geom name="floor" type="plane" size="4 4 0.05" material="floor"/>
    <geom name="table" type="box" size="0.35 0.5 0.3" pos="1.65 0 0.3" material="table"/>
    <body name="link1" pos="0 0 0">
      <joint name="j1" axis="0 0 1" range="-3.141 3.141"/>
      <geom class="link" type="cylinder" size="0.3 0.25" pos="0 0 0.25" mass="110"
            material="dark"/>
      <body name="link2" pos="0.175 0 0.495" gravcomp="1">
        <joint name="j2" axis="0 1 0" range="-1.570 2.617"/>
        <geom class="link" size="0.12" fromto="0 0 0 0 0 0.9" mass="55"/>
        <body name="link3" pos="0 0 0.9" gravcomp="1">
          <joint name="j3" axis="0 1 0" range="-3.141 1.308"/>
          <geom class="link" size="0.11" fromto="0 0 0 0 0 0.175" mass="60"/>
          <body name="link4" pos="0 0 0.175" gravcomp="1">
            <joint name="j4" axis="1 0 0" range="-6.981 6.981" damping="5" armature="0.3"/>
            <geom class="link" size="0.09" fromto="0 0 0 0.96 0 0" mass="20"/>
            <body name="link5" pos="0.96 0 0" gravcomp="1">
              <joint name="j5" axis="0 1 0" range="-2.181 2.094" damping="5" armature="0.3"/>
              <geom class="link" type="sphere" size="0.08" mass="8"/>
              <body name="link6" pos="0 0 0" gravcomp="1">
                <joint name="j6" axis="1 0 0" range="-6.981 6.981" damping="2"
                       armature="0.1"/>
                <geom class="link" type="cylinder" size="0.06 0.0675" pos="0.0675 0 0"
                      quat="0.7071068 0 0.7071068 0" mass="1.5" material="dark"/>
                <site name="flange" pos="0.135 0 0" size="0.005" group="4"/>
                <body name="gripper" pos="0.135 0 0" gravcomp="1">
                  <geom name="palm" type="box" size="0.04 0.07 0.04" pos="0.04 0 0" mass="1.6"
                        material="dark" contype="0" conaffinity="0" group="1"/>
                  <camera name="center" pos="0.08 0 0" quat="0.5 0.5 -0.5 -0.5" fovy="60"/>
                  <camera name="side_view" pos="0.08 0 0.06"
                          quat="0.59636781 0.3799282 -0.3799282 -0.59636781" fovy="60"/>
                  <site name="camera" pos="0.08 0 0" size="0.004" group="4"/>
                  <site name="grasp" pos="0.16 0 0" size="0.004" group="4"/>
                  <body name="finger_r" pos="0.08 -0.012 0" gravcomp="1">
                    <joint name="finger_r" class="finger" axis="0 -1 0"/>
                    <geom name="finger_r" class="finger" size="0.06 0.006 0.015"
                          pos="0.06 -0.006 0" mass="0.2"/>
                  </body>
                  <body name="finger_l" pos="0.08 0.012 0" gravcomp="1">
                    <joint name="finger_l" class="finger" axis="0 1 0"/>
                    <geom name="finger_l" class="finger" size="0.06 0.006 0.015"
                          pos="0.06 0.006 0" mass="0.2"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    <!-- the objects: poses set per episode (free bodies resting on the table) -->
    <body name="ball" pos="1.6 0 0.64">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.0335" mass="0.057" rgba="0.8 0.95 0.15 1"
            friction="1.2 0.01 0.001" condim="4"/>
      <site name="ball" size="0.002" rgba="0 0 0 0"/>
    </body>
    <body name="trophy" pos="1.6 0.3 0.6">
      <freejoint name="trophy"/>
      <geom name="trophy" type="cylinder" size="0.04 0.015" pos="0 0 0.015" mass="0.4"
            rgba="0.95 0.75 0.1 1"/>
      <geom name="trophy_stem" type="cylinder" size="0.012 0.04" pos="0 0 0.07" mass="0.1"
            rgba="0.95 0.75 0.1 1"/>
      <geom name="trophy_cup" type="sphere" size="0.045" pos="0 0 0.15" mass="0.2"
            rgba="0.95 0.75 0.1 1"/>
      <site name="trophy" pos="0 0 0.15" size="0.002" rgba="0 0 0 0"/>
    </body>
    <body name="cube" pos="1.6 -0.3 0.63">
      <freejoint name="cube"/>
      <geom name="cube" type="box" size="0.03 0.03 0.03" mass="0.2" rgba="0.85 0.1 0.1 1"/>
      <site name="cube" size="0.002" rgba="0 0 0 0"/>
    </body>
    <body name="can" pos="1.5 0 0.65">
      <freejoint name="can"/>
      <geom name="can" type="cylinder" size="0.03 0.05" mass="0.2" rgba="0.1 0.3 0.9 1"/>
      <site name="can" size="0.002" rgba="0 0 0 0"/>
    </body>
  </worldbody>
  <actuator>
    <intvelocity name="v1" joint="j1" kp="60000" dampratio="1" forcerange="-8000 8000"
                 ctrlrange="-3.054 3.054" actrange="-3.141 3.141"/>
    <intvelocity name="v2" joint="j2" kp="60000" dampratio="1" forcerange="-8000 8000"
                 ctrlrange="-3.054 3.054" actrange="-1.570 2.617"/>
    <intvelocity name="v3" joint="j3" kp="40000" dampratio="1" forcerange="-6000 6000"
                 ctrlrange="-3.054 3.054" actrange="-3.141 1.308"/>
    <intvelocity name="v4" joint="j4" kp="5000" dampratio="1" forcerange="-1500 1500"
                 ctrlrange="-4.363 4.363" actrange="-6.981 6.981"/>
    <intvelocity name="v5" joint="j5" kp="5000" dampratio="1" forcerange="-1500 1500"
                 ctrlrange="-4.363 4.363" actrange="-2.181 2.094"/>
    <intvelocity name="v6" joint="j6" kp="1000" dampratio="1" forcerange="-500 500"
                 ctrlrange="-6.283 6.283" actrange="-6.981 6.981"/>
    <position name="grip_r" joint="finger_r" kp="400" dampratio="1" ctrlrange="0 0.05"
              forcerange="-15 15"/>
    <position name="grip_l" joint="finger_l" kp="400" dampratio="1" ctrlrange="0 0.05"
              forcerange="-15 15"/>
  </actuator>
</mujoco>
