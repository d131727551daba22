<!-- pick_and_place_wall: a fixed 10 cm wall along x between the cube's half and the goal's. -->
<mujoco model="fetch_wall">
  <include file="common.xml"/>
  <worldbody>
    <body name="table" pos="1.3 0.75 0.2">
      <geom name="table" type="box" size="0.25 0.35 0.2" material="table"/>
      <geom name="wall" type="box" size="0.25 0.01 0.05" pos="0 0 0.25" rgba="0.8 0.2 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
