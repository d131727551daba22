<!-- push_gate: a barrier along x halves the table; it sinks into the table (slide joint,
     position servo) once the cube presses the green button (a touch sensor on the table). -->
<mujoco model="fetch_gate">
  <include file="common.xml"/>
  <worldbody>
    <body name="table" pos="1.3 0.75 0.2">
      <geom name="table" type="box" size="0.25 0.35 0.2" material="table"/>
      <!-- the button: flush with the table top, so the cube slides onto it -->
      <geom name="button" type="box" size="0.04 0.04 0.0005" pos="0 -0.11 0.2" rgba="0.1 0.8 0.2 1" contype="0" conaffinity="0"/>
      <site name="button" type="box" size="0.04 0.04 0.01" pos="0 -0.11 0.2" rgba="0 0 0 0"/>
    </body>
    <body name="gate" pos="1.3 0.75 0.44" gravcomp="1">
      <joint name="gate" type="slide" axis="0 0 1" range="-0.1 0" damping="300"/>
      <!-- collides with the cube and the hand (bit 2), not with the table it sinks into -->
      <geom name="gate" type="box" size="0.25 0.01 0.04" mass="1" rgba="0.8 0.2 0.1 1" contype="2" conaffinity="2"/>
    </body>
  </worldbody>
  <actuator>
    <position name="gate" joint="gate" kp="40000" ctrlrange="-0.1 0" forcerange="-1000 1000"/>
  </actuator>
  <sensor>
    <touch name="button" site="button"/>
  </sensor>
</mujoco>
