<!-- push_gap: a 12 cm gap cut into the table along x, from the near edge to x = 1.38; the
     far end (x 1.38..1.55) is a bridge between the right half (cube) and the left half
     (goal).  12 cm is wide enough that a cube dragged across at full speed (1.25 m/s) falls. -->
<mujoco model="fetch_gap">
  <include file="common.xml"/>
  <worldbody>
    <body name="table" pos="1.3 0.75 0.2">
      <geom name="table_right" type="box" size="0.25 0.145 0.2" pos="0 -0.205 0" material="table"/>
      <geom name="table_left" type="box" size="0.25 0.145 0.2" pos="0 0.205 0" material="table"/>
      <geom name="bridge" type="box" size="0.085 0.06 0.2" pos="0.165 0 0" material="table"/>
    </body>
  </worldbody>
</mujoco>
