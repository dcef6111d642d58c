<!-- Through a slot (generalization scene): feed a flat sheet-metal blank (0.26 x 0.20 x
     0.008 m) through the feed slot (0.26 m wide, 0.04 m high) of a press's guard panel, in
     front of the robot. The gripper clamps the blank's trailing edge (approach +y, the feed
     direction), the blank held level. The blank comes from a magazine 6 cm higher than the
     slot. Behind the panel the press bed is 1 cm below the slot's floor. World frame = robot
     base frame, z up, metres. Obstacles only; see scenes/README.md. -->
<mujoco model="through_slot">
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
    <!-- Press: guard panel 0.60 m wide (x 0.20 - 0.80), 1 cm thick, from the floor to
         z = 0.60 m, with the feed slot x 0.37 - 0.63, z 0.28 - 0.32; press bed behind it, top at
         z = 0.27 m. Body origin: panel front face, slot centre. -->
    <body name="press" pos="0.5 0.25 0.3">
      <geom name="panel_below" type="box" pos="0 0.005 -0.16" size="0.3 0.005 0.14"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="panel_above" type="box" pos="0 0.005 0.16" size="0.3 0.005 0.14"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="panel_left_of_slot" type="box" pos="-0.215 0.005 0" size="0.085 0.005 0.02"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="panel_right_of_slot" type="box" pos="0.215 0.005 0" size="0.085 0.005 0.02"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="press_bed" type="box" pos="0 0.18 -0.165" size="0.25 0.17 0.135"
            rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
