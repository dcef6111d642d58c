<!-- Test scene for integration tests: a block under a path that dips over it. The held box
     meets the block's top face, so the contact force points up and one or two corrections
     lift the path clear. World frame = robot base frame, z up, metres. -->
<mujoco model="wall">
  <worldbody>
    <light pos="0.3 0 2.0" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="2 2 0.05" rgba="0.6 0.6 0.6 1"/>
    <body name="block" pos="0.45 0 0">
      <geom name="block" type="box" pos="0 0 0.125" size="0.15 0.15 0.125" rgba="0.7 0.3 0.3 1"/>
    </body>
  </worldbody>
</mujoco>
