<!-- Door frame (held-out scene): a crate (0.12 deep x 0.14 wide x 0.10 m high, gripped from
     above at the centre of its top face) is carried straight out in front of the robot from
     an inbound table (x 0.20-0.36 m) through the door frame of a guard partition (frame plane
     x = 0.45 m) to an outbound table behind it (x 0.54-0.70 m). The door opening is 0.20 m
     wide (y -0.10 to 0.10 m) and 0.80 m high, centred on y = 0; the tables' stations are at
     y = -0.05 m, the line the path was taught on before the partition was put up. World
     frame = robot base frame, z up, metres. Obstacles only. -->
<mujoco model="door_frame">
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
    <!-- Tables, tops at z = 0.235 m (the crate 1 cm above them at start and goal). -->
    <body name="table_in" pos="0.28 -0.05 0">
      <geom name="table_in_top" type="box" pos="0 0 0.225" size="0.08 0.10 0.01" rgba="0.45 0.5 0.58 1"/>
      <geom name="table_in_leg" type="box" pos="0 0 0.1075" size="0.03 0.03 0.1075" rgba="0.35 0.38 0.42 1"/>
    </body>
    <body name="table_out" pos="0.62 -0.05 0">
      <geom name="table_out_top" type="box" pos="0 0 0.225" size="0.08 0.10 0.01" rgba="0.45 0.5 0.58 1"/>
      <geom name="table_out_leg" type="box" pos="0 0 0.1075" size="0.03 0.03 0.1075" rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- Guard partition with its door frame: posts 0.04 x 0.04 m, inner faces at y = +-0.10 m,
         header at z = 0.80-0.84 m, mesh panels either side out to y = +-0.60 m. -->
    <body name="door_frame" pos="0.45 0 0">
      <geom name="post_right" type="box" pos="0 -0.12 0.42" size="0.02 0.02 0.42" rgba="0.85 0.7 0.25 1"/>
      <geom name="post_left" type="box" pos="0 0.12 0.42" size="0.02 0.02 0.42" rgba="0.85 0.7 0.25 1"/>
      <geom name="header" type="box" pos="0 0 0.82" size="0.02 0.14 0.02" rgba="0.85 0.7 0.25 1"/>
      <geom name="panel_right" type="box" pos="0 -0.37 0.42" size="0.005 0.23 0.42" rgba="0.7 0.72 0.75 0.6"/>
      <geom name="panel_left" type="box" pos="0 0.37 0.42" size="0.005 0.23 0.42" rgba="0.7 0.72 0.75 0.6"/>
    </body>
  </worldbody>
</mujoco>
