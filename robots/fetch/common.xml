<!-- Shared by every fetch scene: physics options, the gripper on its mocap, the object, the
     goal marker, lights and cameras.  World frame as in gymnasium-robotics' Fetch tasks:
     x away from the robot, z up, table top at z = 0.4 m. -->
<mujoco>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <visual>
    <quality shadowsize="1024"/>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <default>
    <geom friction="0.5 0.005 0.0001" solref="0.01 1"/>
    <default class="finger">
      <geom type="box" friction="1.2 0.01 0.001" condim="4" priority="1" rgba="0.2 0.2 0.25 1" contype="3" conaffinity="3"/>
    </default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.85 0.85 0.85" rgb2="0.75 0.75 0.75" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <material name="table" rgba="0.55 0.4 0.3 1"/>
  </asset>
  <worldbody>
    <light pos="1.3 0.75 2.5" dir="0 0 -1" diffuse="0.8 0.8 0.8"/>
    <light pos="0 0 2" dir="0.5 0.3 -1" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="floor"/>
    <!-- "front": over the far right corner of the table, like gymnasium's default view;
         "robot": from where the robot stands; "top": straight down. -->
    <camera name="front" pos="2.05 0.1 1.1" xyaxes="0.655 0.756 0 -0.427 0.370 0.825"/>
    <camera name="robot" pos="0.55 0.75 1.05" xyaxes="0 -1 0 0.631 0 0.776"/>
    <camera name="top" pos="1.3 0.75 1.6" xyaxes="0 -1 0 1 0 0"/>
    <site name="goal" pos="1.3 0.75 0.425" size="0.02" rgba="1 0 0 0.6" group="1"/>

    <body name="mocap" mocap="true" pos="1.34 0.75 0.535"/>
    <!-- The hand: a palm and two parallel fingers; gravity compensated like a real arm's
         controller, so the mocap weld does not sag. -->
    <body name="gripper" pos="1.34 0.75 0.535" gravcomp="1">
      <freejoint name="gripper"/>
      <geom name="palm" type="box" size="0.05 0.06 0.008" pos="0 0 0.043" mass="0.4" rgba="0.3 0.3 0.35 1" contype="3" conaffinity="3"/>
      <!-- Guards in front of and behind the fingers: with the fingers open, the hand cages
           the cube, so that a push in any direction slides it along (a point push is unstable). -->
      <geom name="guard_front" type="box" friction="0.1 0.005 0.0001" priority="1" size="0.005 0.05 0.0275" pos="0.045 0 0.0075" mass="0.02" rgba="0.3 0.3 0.35 1" contype="3" conaffinity="3"/>
      <geom name="guard_back" type="box" friction="0.1 0.005 0.0001" priority="1" size="0.005 0.05 0.0275" pos="-0.045 0 0.0075" mass="0.02" rgba="0.3 0.3 0.35 1" contype="3" conaffinity="3"/>
      <site name="grip" pos="0 0 0" size="0.005" rgba="0 0 1 1" group="2"/>
      <body name="finger_l" gravcomp="1">
        <joint name="finger_l" type="slide" axis="0 1 0" range="0 0.045" damping="2" armature="0.01" solreflimit="0.004 1"/>
        <geom name="finger_l" class="finger" size="0.035 0.006 0.0275" pos="0 0.006 0.0075" mass="0.03"/>
      </body>
      <body name="finger_r" gravcomp="1">
        <joint name="finger_r" type="slide" axis="0 -1 0" range="0 0.045" damping="2" armature="0.01" solreflimit="0.004 1"/>
        <geom name="finger_r" class="finger" size="0.035 0.006 0.0275" pos="0 -0.006 0.0075" mass="0.03"/>
      </body>
    </body>

    <body name="object" pos="1.3 0.6 0.425">
      <freejoint name="object"/>
      <geom name="object" type="box" size="0.025 0.025 0.025" mass="0.2" friction="0.6 0.005 0.0001" rgba="0.1 0.3 0.9 1" contype="3" conaffinity="3"/>
      <site name="object" pos="0 0 0" size="0.005" rgba="1 1 1 1" group="2"/>
    </body>
  </worldbody>
  <contact>
    <exclude body1="finger_l" body2="finger_r"/>
    <exclude body1="gripper" body2="finger_l"/>
    <exclude body1="gripper" body2="finger_r"/>
  </contact>
  <equality>
    <weld name="mocap" body1="mocap" body2="gripper" solref="0.005 1"/>
    <joint name="fingers" joint1="finger_r" joint2="finger_l" solref="0.004 1"/>
  </equality>
  <actuator>
    <position name="fingers" joint="finger_l" kp="1500" ctrlrange="-0.02 0.045" forcerange="-40 40"/>
  </actuator>
</mujoco>
