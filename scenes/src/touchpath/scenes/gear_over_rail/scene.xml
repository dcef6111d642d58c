<!-- Gear over rail: a spur gear (0.12 m diameter, 0.03 m thick, gripped from above at the
     centre of its top face) is carried from a pick table on the robot's right to a roller
     conveyor on its left. The conveyor's near guard rail was raised after the path was
     taught (set for a taller product); its top now stands 2.5 cm above the gear's underside
     at the goal. World frame = robot base frame, z up, metres. Obstacles only. -->
<mujoco model="gear_over_rail">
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
    <!-- Pick table, top at z = 0.255 m (the gear 1 cm above it at the start). -->
    <body name="pick_table" pos="0.42 -0.36 0">
      <geom name="pick_top" type="box" pos="0 0 0.245" size="0.10 0.10 0.01" rgba="0.45 0.5 0.58 1"/>
      <geom name="pick_leg" type="box" pos="0 0 0.1175" size="0.03 0.03 0.1175" rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- Conveyor running along x, belt top at z = 0.255 m, belt centre y = 0.37 m.
         Guard rails 0.01 m thick, inner faces at y = 0.28 and 0.46 m (3 cm either side of the
         gear at the goal); the near (robot-side) rail was raised: top at 0.29 m, the far one
         at 0.285 m. -->
    <body name="conveyor" pos="0.42 0.37 0">
      <geom name="belt" type="box" pos="0 0 0.245" size="0.25 0.085 0.01" rgba="0.2 0.2 0.22 1"/>
      <geom name="frame_near" type="box" pos="0 -0.095 0.19" size="0.25 0.005 0.065" rgba="0.55 0.57 0.6 1"/>
      <geom name="frame_far" type="box" pos="0 0.095 0.19" size="0.25 0.005 0.065" rgba="0.55 0.57 0.6 1"/>
      <geom name="guard_near" type="box" pos="0 -0.095 0.2725" size="0.25 0.005 0.0175" rgba="0.95 0.75 0.1 1"/>
      <geom name="guard_far" type="box" pos="0 0.095 0.27" size="0.25 0.005 0.015" rgba="0.95 0.75 0.1 1"/>
      <geom name="stand_a" type="box" pos="-0.2 0 0.0625" size="0.03 0.08 0.0625" rgba="0.35 0.38 0.42 1"/>
      <geom name="stand_b" type="box" pos="0.2 0 0.0625" size="0.03 0.08 0.0625" rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
