<!--
  1/12-scale hydraulic excavator (Cat 320-class), trench container and truck container.
  Dimensions and masses: the docstring of bsc_gym/envs/excavator/__init__.py documents
  each number and where it comes from.
  Frames: x forward from the swing axis toward the trench, y left (toward the truck), z up.
  Boom, stick and bucket hinges use axis (0 -1 0) so that a positive angle raises the link.
  Collision bits: machine links contype=1 conaffinity=2, ground and truck contype=2
  conaffinity=1, so the bucket and stick touch the ground and the truck but not each other.
-->
<mujoco model="bsc_excavator_1_12">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" gravity="0 0 -9.81"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.55 0.55 0.55"/>
    <!-- Clip planes relative to the model's extent, which the soil tendons' anchors
         (100 m away) inflate to ~100 m: the default near plane (0.01 x extent = 1 m) cut
         the stick and the bucket out of every frame. 0.02 m .. 5 m. -->
    <map znear="0.0002" zfar="0.05"/>
  </visual>
  <asset>
    <hfield name="soil" nrow="48" ncol="64" size="0.20 0.15 0.20 0.01"/>
    <texture name="grid" type="2d" builtin="checker" width="128" height="128"
             rgb1="0.42 0.45 0.40" rgb2="0.38 0.41 0.36"/>
    <material name="ground" texture="grid" texrepeat="8 8"/>
    <material name="sand" rgba="0.80 0.68 0.45 1"/>
    <material name="machine" rgba="0.93 0.72 0.10 1"/>
    <material name="steel" rgba="0.25 0.25 0.27 1"/>
    <material name="truck" rgba="0.30 0.40 0.65 1"/>
  </asset>
  <default>
    <geom contype="2" conaffinity="1" friction="0.8 0.02 0.001" solref="0.02 1"/>
    <default class="link">
      <geom contype="1" conaffinity="2" material="machine"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1" density="0"/>
    </default>
  </default>

  <worldbody>
    <light pos="0.3 -0.6 1.6" dir="-0.1 0.4 -1" directional="true"/>
    <camera name="overview" pos="1.05 -0.62 0.62" xyaxes="0.737 0.676 0 -0.323 0.352 0.878" fovy="50"/>
    <!-- Far anchors of the soil-resistance tendons (see <tendon>). -->
    <site name="anchor_x" pos="-100 0 0" size="0.001"/>
    <site name="anchor_y" pos="0 -100 0" size="0.001"/>
    <site name="anchor_z" pos="0 0 -100" size="0.001"/>

    <!-- Ground with a hole for the trench container: interior x [0.30, 0.70],
         y [-0.15, 0.15], floor at z = -0.15. Boxes, not a plane (a plane would hide
         the trench). -->
    <geom name="ground_back" type="box" pos="-0.35 0 -0.1" size="0.65 1.0 0.1" material="ground"/>
    <geom name="ground_front" type="box" pos="1.10 0 -0.1" size="0.40 1.0 0.1" material="ground"/>
    <geom name="ground_left" type="box" pos="0.50 0.575 -0.1" size="0.20 0.425 0.1" material="ground"/>
    <geom name="ground_right" type="box" pos="0.50 -0.575 -0.1" size="0.20 0.425 0.1" material="ground"/>
    <geom name="trench_floor" type="box" pos="0.50 0 -0.175" size="0.20 0.15 0.025" material="steel"/>
    <geom name="soil" type="hfield" hfield="soil" pos="0.50 0 -0.15" material="sand"
          contype="0" conaffinity="0"/>

    <!-- Truck container on the ground at swing angle +90 deg: interior x [-0.14, 0.14],
         y [0.41, 0.69], walls 0.12 m high. -->
    <geom name="truck_floor" type="box" pos="0 0.55 0.005" size="0.15 0.15 0.005" material="truck"/>
    <geom name="truck_wall_n" type="box" pos="0 0.695 0.065" size="0.15 0.005 0.055" material="truck"/>
    <geom name="truck_wall_s" type="box" pos="0 0.405 0.065" size="0.15 0.005 0.055" material="truck"/>
    <geom name="truck_wall_e" type="box" pos="0.145 0.55 0.065" size="0.005 0.14 0.055" material="truck"/>
    <geom name="truck_wall_w" type="box" pos="-0.145 0.55 0.065" size="0.005 0.14 0.055" material="truck"/>
    <geom name="truck_load" class="visual" type="box" pos="0 0.55 0.01" size="0.14 0.14 0.0001"
          material="sand"/>

    <!-- Undercarriage (tracks): fixed, visual. -->
    <geom name="tracks" class="visual" type="box" pos="0 0 0.03" size="0.20 0.16 0.03" material="steel"/>

    <body name="upper" pos="0 0 0.065">
      <joint name="swing" type="hinge" axis="0 0 1" range="-0.8 2.4" armature="0.05" damping="0.05"/>
      <geom name="cab" class="visual" type="box" pos="-0.03 0.06 0.06" size="0.06 0.045 0.06" material="machine"/>
      <geom name="deck" type="box" class="visual" pos="-0.05 0 0.02" size="0.13 0.11 0.02" material="machine"
            mass="3.2"/>
      <geom name="counterweight" class="visual" type="box" pos="-0.15 0 0.05" size="0.04 0.10 0.035"
            material="steel" mass="2.6"/>
      <body name="boom" pos="0.025 0 0.105">
        <joint name="boom" type="hinge" axis="0 -1 0" range="-0.6 1.2" armature="0.01" damping="0.02"/>
        <geom name="boom" class="link" type="capsule" fromto="0 0 0 0.475 0 0" size="0.014" mass="1.0"/>
        <body name="stick" pos="0.475 0 0">
          <joint name="stick" type="hinge" axis="0 -1 0" range="-2.6 -0.6" armature="0.01" damping="0.02"/>
          <geom name="stick" class="link" type="capsule" fromto="0 0 0 0.242 0 0" size="0.011" mass="0.5"/>
          <body name="bucket" pos="0.242 0 0">
            <joint name="bucket" type="hinge" axis="0 -1 0" range="-2.6 1.3" armature="0.005" damping="0.01"/>
            <!-- Opening faces local -z; the back plate is on +z. Tip (cutting edge) at +x. -->
            <geom name="bucket_hull" class="link" type="box" pos="0.064 0 0.030" size="0.060 0.0475 0.030"
                  mass="0.45" rgba="0.93 0.72 0.10 0.35"/>
            <geom name="bucket_back" class="visual" type="box" pos="0.064 0 0.058" size="0.060 0.0475 0.003"
                  material="machine"/>
            <geom name="bucket_side_l" class="visual" type="box" pos="0.064 0.046 0.030" size="0.060 0.002 0.030"
                  material="machine"/>
            <geom name="bucket_side_r" class="visual" type="box" pos="0.064 -0.046 0.030" size="0.060 0.002 0.030"
                  material="machine"/>
            <geom name="bucket_lip" class="visual" type="box" pos="0.118 0 0.012" size="0.004 0.0475 0.012"
                  material="steel"/>
            <site name="tip" pos="0.122 0 0" size="0.004"/>
            <body name="payload" pos="0.062 0 0.025">
              <inertial pos="0 0 0" mass="1e-6" diaginertia="1e-9 1e-9 1e-9"/>
              <geom name="payload" class="visual" type="ellipsoid" size="0.05 0.04 0.0001" material="sand"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <!-- Soil resistance at the cutting edge: dry friction (a constraint, rate-independent)
         on three tendons from the edge to anchors 100 m away along -x, -y, -z, whose
         length rates are the edge's velocity along x, y, z (within 0.7 %). Their
         friction loss is set every control step from the Fundamental Earthmoving
         Equation, zero when the edge is out of the soil. -->
    <spatial name="soil_x" group="3" frictionloss="0" solreffriction="0.004 1" solimpfriction="0.99 0.999 0.001"><site site="anchor_x"/><site site="tip"/></spatial>
    <spatial name="soil_y" group="3" frictionloss="0" solreffriction="0.004 1" solimpfriction="0.99 0.999 0.001"><site site="anchor_y"/><site site="tip"/></spatial>
    <spatial name="soil_z" group="3" frictionloss="0" solreffriction="0.004 1" solimpfriction="0.99 0.999 0.001"><site site="anchor_z"/><site site="tip"/></spatial>
  </tendon>

  <actuator>
    <!-- Hydraulic axes: the valve command (a joint velocity [rad/s]) is integrated into a
         position target held by a stiff servo, plus a velocity feed-forward (motor
         ff_*), with the total torque limited (relief valve). Gains, rates and limits
         are overwritten at load time from hydraulics.py (the values below are the
         defaults there). -->
    <intvelocity name="swing" joint="swing" kp="300" kv="20" ctrlrange="-1.0 1.0"
                 actrange="-0.8 2.4" forcerange="-3.6 3.6"/>
    <intvelocity name="boom" joint="boom" kp="5000" kv="60" ctrlrange="-0.5 0.5"
                 actrange="-0.6 1.2" forcerange="-22 22"/>
    <intvelocity name="stick" joint="stick" kp="2500" kv="25" ctrlrange="-0.7 0.7"
                 actrange="-2.6 -0.6" forcerange="-20 20"/>
    <intvelocity name="bucket" joint="bucket" kp="600" kv="3" ctrlrange="-1.0 1.0"
                 actrange="-2.6 1.3" forcerange="-10 10"/>
    <motor name="ff_swing" joint="swing" ctrlrange="-100 100"/>
    <motor name="ff_boom" joint="boom" ctrlrange="-100 100"/>
    <motor name="ff_stick" joint="stick" ctrlrange="-100 100"/>
    <motor name="ff_bucket" joint="bucket" ctrlrange="-100 100"/>
  </actuator>
</mujoco>
