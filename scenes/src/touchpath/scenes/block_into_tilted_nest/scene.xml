<!-- block_into_tilted_nest: an inspection fixture on the front left carries its nest on a plate tilted
     30 degrees about the y axis, so that the pocket opens up and towards the robot (pocket axis
     (-0.5, 0, 0.866)). Pocket 0.116 x 0.096 m, 0.04 m deep, walls 12 mm thick: 8 mm of play
     around the 0.10 x 0.08 x 0.06 m block. The block is seated 1 cm above the pocket floor at the
     goal. Nest body origin: the pocket floor's centre (0.50, 0.25, 0.30); its local z is the
     pocket axis, local x = (0.866, 0, 0.5) (uphill, away from the robot). Pick table on the
     front right. World frame = robot base frame, z up, metres. Obstacles only. -->
<mujoco model="block_into_tilted_nest">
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
    <body name="nest" pos="0.5 0.25 0.3" quat="0.965926 0 -0.258819 0">
      <geom name="nest_plate" type="box" pos="0 0 -0.01" size="0.09 0.08 0.01" rgba="0.3 0.45 0.65 1"/>
      <geom name="wall_uphill" type="box" pos="0.064 0 0.02" size="0.006 0.06 0.02" rgba="0.35 0.5 0.7 1"/>
      <geom name="wall_downhill" type="box" pos="-0.064 0 0.02" size="0.006 0.06 0.02" rgba="0.35 0.5 0.7 1"/>
      <geom name="wall_left" type="box" pos="0 0.054 0.02" size="0.058 0.006 0.02" rgba="0.35 0.5 0.7 1"/>
      <geom name="wall_right" type="box" pos="0 -0.054 0.02" size="0.058 0.006 0.02" rgba="0.35 0.5 0.7 1"/>
      <!-- the station's base under the tilted plate (in world orientation: quat undone) -->
      <body name="nest_base" pos="0 0 0" quat="0.965926 0 0.258819 0">
        <geom name="pedestal" type="box" pos="0 0 -0.175" size="0.04 0.04 0.125" rgba="0.3 0.32 0.36 1"/>
        <geom name="foot" type="box" pos="0 0 -0.29" size="0.14 0.14 0.01" rgba="0.3 0.32 0.36 1"/>
      </body>
    </body>
    <!-- pick table on the front right, top z = 0.235 m (the block 3 cm above it at the start, the depart pose) -->
    <body name="pick_table" pos="0.40 -0.22 0">
      <geom name="pick_top" type="box" pos="0 0 0.225" size="0.10 0.10 0.01" rgba="0.45 0.5 0.58 1"/>
      <geom name="pick_leg" type="box" pos="0 0 0.1075" size="0.04 0.04 0.1075" rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
