<!-- An HSR-like mobile manipulator and its room: two 45 cm tables (one ahead, one to the left),
     a wall with two AR-style markers behind the front table, and a bin.  Built from primitives.
     World frame = the robot's nominal start pose: x ahead, y to the left, z up.  The dishes and
     cups of a task are added by the adapter (robots/hsr/sim.py), not here. -->
<mujoco model="hsr">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.004" integrator="implicitfast" cone="elliptic" impratio="10">
    <!-- resting objects sleep (the robot never does): a finished pyramid then costs nothing -->
    <flag multiccd="enable" sleep="enable"/>
  </option>
  <size memory="20M"/>
  <visual>
    <quality shadowsize="1024"/>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
  </visual>

  <default>
    <!-- bit 2 = robot, bit 1 = everything else: the robot never collides with itself -->
    <default class="robot">
      <geom contype="2" conaffinity="1" rgba="0.85 0.85 0.88 1" friction="1 0.01 0.001"/>
      <default class="finger">
        <geom friction="1.5 0.02 0.002" rgba="0.2 0.2 0.22 1" solref="0.004 1"/>
      </default>
    </default>
    <default class="env">
      <geom contype="1" conaffinity="3" rgba="0.72 0.55 0.38 1"/>
    </default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.74 0.74 0.72"
             width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <!-- an AR-style marker: black border, white ring, black centre -->
    <texture name="artag" type="2d" builtin="checker" rgb1="0 0 0" rgb2="1 1 1" width="64" height="64"/>
    <material name="artag" texture="artag" texrepeat="1 1"/>
  </asset>

  <worldbody>
    <light pos="0.4 0.2 2.6" dir="0 0 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <camera name="overview" pos="-0.9 -1.3 1.9" xyaxes="0.82 -0.57 0 0.33 0.47 0.82" fovy="50"/>
    <geom name="floor" class="env" type="plane" size="4 4 0.05" material="floor"/>

    <!-- front table: x 0.50..1.10, y -0.40..0.34, top at 0.45 -->
    <body name="table1">
      <geom name="table1_top" class="env" type="box" pos="0.80 -0.03 0.435" size="0.30 0.37 0.015"/>
      <!-- legs set back from the front edge, so that the base can drive under the top -->
      <geom class="env" type="cylinder" pos="0.62 -0.34 0.21" size="0.02 0.21"/>
      <geom class="env" type="cylinder" pos="0.62 0.28 0.21" size="0.02 0.21"/>
      <geom class="env" type="cylinder" pos="1.04 -0.34 0.21" size="0.02 0.21"/>
      <geom class="env" type="cylinder" pos="1.04 0.28 0.21" size="0.02 0.21"/>
    </body>
    <!-- left table: x -0.40..0.58, y 0.38..1.00, top at 0.45 -->
    <body name="table2">
      <geom name="table2_top" class="env" type="box" pos="0.09 0.69 0.435" size="0.49 0.31 0.015"/>
      <geom class="env" type="cylinder" pos="-0.36 0.42 0.21" size="0.02 0.21"/>
      <geom class="env" type="cylinder" pos="0.54 0.42 0.21" size="0.02 0.21"/>
      <geom class="env" type="cylinder" pos="-0.36 0.96 0.21" size="0.02 0.21"/>
      <geom class="env" type="cylinder" pos="0.54 0.96 0.21" size="0.02 0.21"/>
    </body>
    <!-- wall behind the front table, with two markers 30 cm above the table, 50 cm apart -->
    <geom name="wall" class="env" type="box" pos="1.13 0 0.9" size="0.02 1.2 0.9" rgba="0.93 0.92 0.88 1"/>
    <body name="marker_left" pos="1.109 0.25 0.75">
      <geom name="marker_left" class="env" type="box" size="0.001 0.04 0.04" material="artag"
            contype="0" conaffinity="0"/>
    </body>
    <body name="marker_right" pos="1.109 -0.25 0.75">
      <geom name="marker_right" class="env" type="box" size="0.001 0.04 0.04" material="artag"
            contype="0" conaffinity="0"/>
    </body>

    <!-- the bin: a fixed body that the experimenter places at reset (or takes away) -->
    <body name="bin" pos="0.12 0.68 0.45">
      <geom class="env" type="box" pos="0 0 0.005" size="0.19 0.19 0.005" rgba="0.3 0.35 0.45 1"/>
      <geom class="env" type="box" pos="0.185 0 0.075" size="0.005 0.19 0.075" rgba="0.3 0.35 0.45 1"/>
      <geom class="env" type="box" pos="-0.185 0 0.075" size="0.005 0.19 0.075" rgba="0.3 0.35 0.45 1"/>
      <geom class="env" type="box" pos="0 0.185 0.075" size="0.19 0.005 0.075" rgba="0.3 0.35 0.45 1"/>
      <geom class="env" type="box" pos="0 -0.185 0.075" size="0.19 0.005 0.075" rgba="0.3 0.35 0.45 1"/>
    </body>

    <!-- the robot -->
    <body name="base" childclass="robot">
      <joint name="base_x" type="slide" axis="1 0 0" damping="50"/>
      <joint name="base_y" type="slide" axis="0 1 0" damping="50"/>
      <joint name="base_yaw" type="hinge" axis="0 0 1" damping="20"/>
      <geom name="base" type="cylinder" pos="0 0 0.175" size="0.2 0.155" mass="40" rgba="0.95 0.95 0.95 1"/>
      <geom name="mast" type="box" pos="-0.08 0 0.83" size="0.05 0.06 0.50" mass="5"/>
      <geom name="lift_column" type="box" pos="0.12 0 0.365" size="0.03 0.05 0.035" mass="3"/>
      <body name="head_pan" pos="-0.04 0 1.32">
        <joint name="head_pan" axis="0 0 1" range="-3.84 1.75" damping="2"/>
        <inertial pos="0 0 0" mass="0.5" diaginertia="0.003 0.003 0.003"/>
        <body name="head_tilt" pos="0 0 0.03" gravcomp="1">
          <joint name="head_tilt" axis="0 -1 0" range="-1.57 0.52" damping="2"/>
          <geom name="head" type="box" pos="0.04 0 0" size="0.06 0.1 0.04" mass="1" rgba="0.15 0.15 0.15 1"/>
          <camera name="head_cam" pos="0.10 0 0" xyaxes="0 -1 0 0 0 1" fovy="55"/>
        </body>
      </body>
      <body name="arm_lift" pos="0.12 0 0.34" gravcomp="1">
        <joint name="arm_lift" type="slide" axis="0 0 1" range="0 0.69" damping="40" armature="1"/>
        <geom name="shoulder" type="box" size="0.045 0.055 0.04" mass="1.5"/>
        <body name="arm_flex" gravcomp="1">
          <joint name="arm_flex" axis="0 -1 0" range="-2.62 0" damping="8" armature="0.1"/>
          <geom name="upper_arm" type="capsule" fromto="0 0 0.04 0 0 0.33" size="0.03" mass="1"/>
          <body name="arm_roll" pos="0 0 0.2" gravcomp="1">
            <joint name="arm_roll" axis="0 0 1" range="-2.0 3.67" damping="3" armature="0.05"/>
            <geom type="cylinder" fromto="0 0 0 0 0 0.1" size="0.028" mass="0.3"/>
            <body name="wrist_flex" pos="0 0 0.145" gravcomp="1">
              <joint name="wrist_flex" axis="0 -1 0" range="-1.92 1.22" damping="2" armature="0.02"/>
              <geom type="sphere" size="0.03" mass="0.2"/>
              <body name="hand" gravcomp="1">
                <joint name="wrist_roll" axis="0 0 1" range="-1.92 3.67" damping="1" armature="0.02"/>
                <geom name="palm" type="capsule" fromto="0 0 0.02 0 0 0.06" size="0.025" mass="0.2"/>
                <geom name="palm_plate" type="box" pos="0 0 0.08" size="0.05 0.025 0.02" mass="0.2"/>
                <site name="grasp" pos="0 0 0.125" size="0.008" rgba="1 0.2 0.2 0.6" group="4"/>
                <body name="finger_left" pos="0 0 0.1" gravcomp="1">
                  <joint name="finger_left" type="slide" axis="1 0 0" range="-0.075 0.0" damping="20" armature="0.5"/>
                  <geom name="finger_left" class="finger" type="box" pos="0.08 0 0.025" size="0.005 0.015 0.025" mass="0.05"/>
                </body>
                <body name="finger_right" pos="0 0 0.1" gravcomp="1">
                  <joint name="finger_right" type="slide" axis="-1 0 0" range="-0.075 0.0" damping="20" armature="0.5"/>
                  <geom name="finger_right" class="finger" type="box" pos="-0.08 0 0.025" size="0.005 0.015 0.025" mass="0.05"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <joint name="finger_coupling" joint1="finger_left" joint2="finger_right" polycoef="0 1 0 0 0"
           solref="0.004 1" solimp="0.99 0.999 0.001"/>
  </equality>

  <actuator>
    <position name="base_x" joint="base_x" kp="20000" dampratio="1" forcerange="-600 600"/>
    <position name="base_y" joint="base_y" kp="20000" dampratio="1" forcerange="-600 600"/>
    <position name="base_yaw" joint="base_yaw" kp="5000" dampratio="1" forcerange="-300 300"/>
    <position name="head_pan" joint="head_pan" kp="50" dampratio="1"/>
    <position name="head_tilt" joint="head_tilt" kp="50" dampratio="1"/>
    <position name="arm_lift" joint="arm_lift" kp="4000" dampratio="1" forcerange="-300 300"/>
    <position name="arm_flex" joint="arm_flex" kp="400" dampratio="1" forcerange="-100 100"/>
    <position name="arm_roll" joint="arm_roll" kp="100" dampratio="1" forcerange="-30 30"/>
    <position name="wrist_flex" joint="wrist_flex" kp="100" dampratio="1" forcerange="-30 30"/>
    <position name="wrist_roll" joint="wrist_roll" kp="50" dampratio="1" forcerange="-20 20"/>
    <!-- saturates at its force limit on contact, so the grip force is ~20 N -->
    <position name="gripper" joint="finger_left" kp="2000" forcerange="-20 20" dampratio="1"/>
  </actuator>
</mujoco>
