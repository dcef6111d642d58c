<!-- Part extraction (paper Fig. 7c, Fig. 8): a bar 0.04 x 0.4 x 0.08 m stored in a cabinet
     cubby whose front frame has a window 0.30 m wide and 0.12 m tall. The bar is longer than
     the window is wide, so it leaves only after a rotation about the vertical axis. World frame
     = robot base frame, z up, metres. Obstacles only; the arm and the bar are added by
     simulator.model.build_model. Geoms keep the default contype/conaffinity (1/1): they collide
     with the held object; the arm's links are visual. See scenes/README.md. -->
<mujoco model="part_extraction">
  <visual>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.62 0.64 0.67" rgb2="0.56 0.58 0.61"
             width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="10 10"/>
  </asset>
  <worldbody>
    <light pos="0.3 -0.6 2.0" dir="0 0.3 -1" diffuse="0.6 0.6 0.6"/>
    <geom name="floor" type="plane" size="2 2 0.05" material="grid"/>
    <!-- Cabinet origin: the front frame's outer face (x), window centre (y), cubby floor top
         (z). Cubby interior x 0.02..0.38, y -0.25..0.33, z 0..0.16 (cabinet frame). -->
    <body name="cabinet" pos="0.60 0 0.15">
      <geom name="cubby_floor" type="box" pos="0.20 0.04 -0.01" size="0.20 0.31 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="cubby_roof" type="box" pos="0.20 0.04 0.17" size="0.20 0.31 0.01"
            rgba="0.45 0.5 0.58 0.3"/>
      <geom name="cubby_left" type="box" pos="0.20 -0.26 0.08" size="0.20 0.01 0.08"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="cubby_right" type="box" pos="0.20 0.34 0.08" size="0.20 0.01 0.08"
            rgba="0.45 0.5 0.58 0.3"/>
      <geom name="cubby_back" type="box" pos="0.39 0.04 0.08" size="0.01 0.29 0.08"
            rgba="0.45 0.5 0.58 1"/>
      <!-- Front frame: jambs and lintel around the window y -0.15..0.15, z 0..0.12. -->
      <geom name="jamb_left" type="box" pos="0.01 -0.20 0.08" size="0.01 0.05 0.08"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="jamb_right" type="box" pos="0.01 0.24 0.08" size="0.01 0.09 0.08"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="lintel" type="box" pos="0.01 0 0.14" size="0.01 0.15 0.02"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="stand" type="box" pos="0.20 0.04 -0.085" size="0.18 0.29 0.065"
            rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
