<!-- Over a clamp (generalization scene): carry an angle bracket (base plate 0.16 x 0.12 x
     0.02 m, upright 0.02 x 0.12 x 0.10 m, gripped from above at the upright's top) from a
     table on the robot's front left round its left side to a table behind it on the left.
     Beside the robot stands a welding fixture with a toggle clamp; the path was taught with
     the clamp folded down, and closed it stands 0.16 m above the fixture's top (to z =
     0.36 m), 6.5 cm above the bracket's underside on the taught path. World frame = robot
     base frame, z up, metres. Obstacles only; see scenes/README.md. -->
<mujoco model="over_clamp">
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
    <!-- Tables, tops at z = 0.28 m (the bracket 1 cm above them at start and goal). -->
    <body name="table_front" pos="0.40 0.20 0">
      <geom name="table_front_top" type="box" pos="0 0 0.27" size="0.11 0.1 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="table_front_leg" type="box" pos="0 0 0.13" size="0.04 0.04 0.13"
            rgba="0.35 0.38 0.42 1"/>
    </body>
    <body name="table_rear" pos="-0.28 0.30 0">
      <geom name="table_rear_top" type="box" pos="0 0 0.27" size="0.11 0.1 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="table_rear_leg" type="box" pos="0 0 0.13" size="0.04 0.04 0.13"
            rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- Welding fixture: table 0.30 x 0.24 m, top at z = 0.20 m; toggle clamp closed: its
         base, a vertical arm to z = 0.36 m and a pressure spindle. -->
    <body name="fixture" pos="0.05 0.52 0">
      <geom name="fixture_top" type="box" pos="0 0 0.19" size="0.15 0.12 0.01"
            rgba="0.35 0.45 0.6 1"/>
      <geom name="fixture_leg" type="box" pos="0 0 0.09" size="0.05 0.05 0.09"
            rgba="0.35 0.38 0.42 1"/>
      <geom name="clamp_base" type="box" pos="0 0.04 0.215" size="0.03 0.04 0.015"
            rgba="0.8 0.2 0.15 1"/>
      <geom name="clamp_arm" type="box" pos="0 0 0.29" size="0.015 0.015 0.07"
            rgba="0.8 0.2 0.15 1"/>
      <geom name="clamp_spindle" type="cylinder" fromto="0 -0.06 0.35 0 0.02 0.35" size="0.012"
            rgba="0.8 0.2 0.15 1"/>
    </body>
  </worldbody>
</mujoco>
