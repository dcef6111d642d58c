<!-- Bin rim (generalization scene): pick a cast hub (0.11 m diameter, 0.07 m high, gripped
     from above) out of a tote on a low stand on the robot's right and place it on a fixture
     plate in front of the robot. The tote is 0.40 x 0.30 m inside, 0.23 m deep, its rim at
     z = 0.34 m; the hub starts 1.5 cm above the tote's floor near its centre. The taught path
     heads for the fixture before the hub is above the rim, and the hub meets the tote's inner
     wall on the fixture's side. World frame = robot base frame, z up, metres. Obstacles only;
     see scenes/README.md. -->
<mujoco model="bin_rim">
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
    <!-- Stand (top at z = 0.10 m) and tote: 1 cm walls and floor, inside x 0.10 - 0.50,
         y -0.65 - -0.35, floor top at z = 0.11 m, rim at z = 0.34 m. Body origin: tote centre
         on the stand's top. -->
    <body name="tote" pos="0.30 -0.50 0.10">
      <geom name="tote_floor" type="box" pos="0 0 0.005" size="0.21 0.16 0.005"
            rgba="0.25 0.45 0.3 1"/>
      <geom name="tote_wall_near" type="box" pos="0 0.155 0.125" size="0.21 0.005 0.115"
            rgba="0.25 0.45 0.3 1"/>
      <geom name="tote_wall_far" type="box" pos="0 -0.155 0.125" size="0.21 0.005 0.115"
            rgba="0.25 0.45 0.3 1"/>
      <geom name="tote_wall_front" type="box" pos="0.205 0 0.125" size="0.005 0.15 0.115"
            rgba="0.25 0.45 0.3 1"/>
      <geom name="tote_wall_back" type="box" pos="-0.205 0 0.125" size="0.005 0.15 0.115"
            rgba="0.25 0.45 0.3 1"/>
    </body>
    <body name="stand" pos="0.30 -0.50 0">
      <geom name="stand_top" type="box" pos="0 0 0.09" size="0.24 0.18 0.01"
            rgba="0.35 0.38 0.42 1"/>
      <geom name="stand_base" type="box" pos="0 0 0.04" size="0.2 0.14 0.04"
            rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- Fixture plate in front of the robot, top at z = 0.30 m, on a pedestal. -->
    <body name="fixture" pos="0.55 -0.05 0">
      <geom name="fixture_plate" type="box" pos="0 0 0.29" size="0.1 0.1 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="fixture_pedestal" type="box" pos="0 0 0.14" size="0.05 0.05 0.14"
            rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
