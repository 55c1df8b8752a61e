<!--
  Planar quadrotor (Crazyflie 2.x class) moving in the x-z plane: slide x, slide z, hinge
  pitch about +y (a positive pitch tips the nose, +x, down and tilts the thrust toward +x).
  Two rotors at +-0.0397 m along the body x axis push along the body z axis; their thrust
  follows the command through a first-order motor lag (actuator dyntype "filter").
  Numbers: bsc_gym/envs/quadrotor/__init__.py documents them. Markers of the diamond's
  waypoints are visual only.
-->
<mujoco model="bsc_quadrotor_planar">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" gravity="0 0 -9.81"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.5 0.5 0.5" diffuse="0.5 0.5 0.5"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="128" height="128"
             rgb1="0.42 0.45 0.40" rgb2="0.38 0.41 0.36"/>
    <material name="ground" texture="grid" texrepeat="10 10"/>
    <material name="frame" rgba="0.15 0.15 0.18 1"/>
    <material name="rotor" rgba="0.85 0.35 0.15 0.8"/>
    <material name="marker" rgba="0.2 0.6 0.9 0.35"/>
  </asset>
  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1" density="0"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 -2 3" dir="0 0.5 -1" directional="true"/>
    <camera name="side" pos="0 -3.6 1.3" xyaxes="1 0 0 0 0 1" fovy="50"/>
    <geom name="ground" type="plane" size="4 4 0.05" material="ground"/>
    <geom name="wp1" class="visual" type="sphere" size="0.06" pos="0 0 0.6" material="marker"/>
    <geom name="wp2" class="visual" type="sphere" size="0.06" pos="0.8 0 1.3" material="marker"/>
    <geom name="wp3" class="visual" type="sphere" size="0.06" pos="0 0 2.0" material="marker"/>
    <geom name="wp4" class="visual" type="sphere" size="0.06" pos="-0.8 0 1.3" material="marker"/>
    <body name="quad" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" range="-3 3" limited="false" damping="0.01"/>
      <joint name="z" type="slide" axis="0 0 1" damping="0.01"/>
      <joint name="pitch" type="hinge" axis="0 1 0" damping="2e-6"/>
      <inertial pos="0 0 0" mass="0.027" diaginertia="1.7e-5 1.7e-5 2.9e-5"/>
      <geom name="hull" type="box" size="0.045 0.045 0.012" rgba="0 0 0 0"/>
      <geom name="body" class="visual" type="box" size="0.015 0.015 0.008" material="frame"/>
      <geom name="arm" class="visual" type="capsule" fromto="-0.0397 0 0 0.0397 0 0"
            size="0.003" material="frame"/>
      <geom name="rotor_l_disc" class="visual" type="cylinder" pos="-0.0397 0 0.006"
            size="0.023 0.001" material="rotor"/>
      <geom name="rotor_r_disc" class="visual" type="cylinder" pos="0.0397 0 0.006"
            size="0.023 0.001" material="rotor"/>
      <geom name="nose" class="visual" type="sphere" pos="0.02 0 0.0" size="0.006"
            rgba="0.9 0.9 0.1 1"/>
      <site name="rotor_l" pos="-0.0397 0 0.006" size="0.004"/>
      <site name="rotor_r" pos="0.0397 0 0.006" size="0.004"/>
    </body>
  </worldbody>
  <actuator>
    <!-- Thrust [N] along the body z axis, lagging the command with tau = 0.03 s. -->
    <general name="thrust_l" site="rotor_l" gear="0 0 1 0 0 0" dyntype="filter" dynprm="0.03"
             ctrlrange="0 0.298" gainprm="1"/>
    <general name="thrust_r" site="rotor_r" gear="0 0 1 0 0 0" dyntype="filter" dynprm="0.03"
             ctrlrange="0 0.298" gainprm="1"/>
  </actuator>
</mujoco>
