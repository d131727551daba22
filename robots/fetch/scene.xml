<!-- push, pick_and_place: a plain table. -->
<mujoco model="fetch_table">
  <include file="common.xml"/>
  <worldbody>
    <body name="table" pos="1.3 0.75 0.2">
      <geom name="table" type="box" size="0.25 0.35 0.2" material="table"/>
    </body>
  </worldbody>
</mujoco>
