<!-- Part extraction (paper Fig. 7c, Fig. 8): a bar 0.04 x 0.4 x 0.08 m stored in a cabinet cubby
     standing on the robot's table (z = 0). The cubby's front frame is two vertical posts
     from floor to roof leaving a window 0.30 m wide over the cubby's full height (0.32 m). The
     bar is longer than the window is wide, so it leaves only after a rotation about the
     vertical axis. World frame = robot base frame, z up, metres. Obstacles only; the arm and
     the bar are added by simulator.model.build_model. Geoms keep the default
     contype/conaffinity (1/1): they collide with the held object; the arm's links are visual.
     See scenes/README.md. -->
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
         (z). Cubby interior x 0.02..0.38, y -0.25..0.33, z 0..0.32 (cabinet frame). The 2 cm floor
         plate stands on the table. -->
    <body name="cabinet" pos="0.55 0 0.02">
      <geom name="cubby_floor" type="box" pos="0.20 0.04 -0.01" size="0.20 0.31 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="cubby_roof" type="box" pos="0.20 0.04 0.33" size="0.20 0.31 0.01"
            rgba="0.45 0.5 0.58 0.3"/>
      <geom name="cubby_left" type="box" pos="0.20 -0.26 0.16" size="0.20 0.01 0.16"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="cubby_right" type="box" pos="0.20 0.34 0.16" size="0.20 0.01 0.16"
            rgba="0.45 0.5 0.58 0.3"/>
      <geom name="cubby_back" type="box" pos="0.39 0.04 0.16" size="0.01 0.29 0.16"
            rgba="0.45 0.5 0.58 1"/>
      <!-- Front frame: two vertical posts, floor to roof, around the window y -0.15..0.15. -->
      <geom name="post_left" type="box" pos="0.01 -0.20 0.16" size="0.01 0.05 0.16"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="post_right" type="box" pos="0.01 0.24 0.16" size="0.01 0.09 0.16"
            rgba="0.9 0.55 0.15 1"/>
    </body>
  </worldbody>
</mujoco>
