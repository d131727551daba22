<!-- pick_and_place_table: a 10 cm block (12 x 12 cm top) that carries the goal; the adapter
     places it at random on the left half at reset. -->
<mujoco model="fetch_block">
  <include file="common.xml"/>
  <worldbody>
    <body name="table" pos="1.3 0.75 0.2">
      <geom name="table" type="box" size="0.25 0.35 0.2" material="table"/>
    </body>
    <body name="block" pos="1.3 0.95 0.45">
      <geom name="block" type="box" size="0.06 0.06 0.05" rgba="0.6 0.6 0.65 1"/>
    </body>
  </worldbody>
</mujoco>
