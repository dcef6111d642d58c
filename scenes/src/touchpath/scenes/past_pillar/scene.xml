<!-- Past a pillar (generalization scene): swing a long flat bar (0.56 x 0.06 x 0.02 m, an
     extrusion gripped from above 2 cm from one end) from a wall rack on the robot's right to a
     fixture on its front left, the bar pointing away from the robot. A building column
     (0.25 x 0.25 m) stands 0.9-1.0 m out at the front right; the taught swing keeps the bar
     radial, so its far end, 0.96 m from the base axis, runs into the column's face. Turning
     the bar to trail behind the swing (with the contact's moment) and drawing it in a little
     frees it. World frame = robot base frame, z up, metres. Obstacles only; see
     scenes/README.md. -->
<mujoco model="past_pillar">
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
    <!-- Column: x 0.79 - 1.04, y -0.66 - -0.41, floor to 1.6 m. -->
    <body name="column" pos="0.915 -0.535 0">
      <geom name="column" type="box" pos="0 0 0.8" size="0.125 0.125 0.8"
            rgba="0.7 0.7 0.68 1"/>
    </body>
    <!-- Rack arm under the bar's far part at the start, radial at -80 deg, top at z = 0.40 m. -->
    <body name="rack" pos="0.1302 -0.7386 0" quat="0.766 0 0 -0.6428">
      <geom name="rack_top" type="box" pos="0 0 0.39" size="0.2 0.06 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="rack_post" type="box" pos="0 0 0.19" size="0.03 0.03 0.19"
            rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- Fixture rail under the bar at the goal, radial at +20 deg, top at z = 0.40 m. -->
    <body name="fixture" pos="0.6578 0.2394 0" quat="0.9848 0 0 0.1736">
      <geom name="fixture_top" type="box" pos="0 0 0.39" size="0.2 0.06 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="fixture_post" type="box" pos="0 0 0.19" size="0.03 0.03 0.19"
            rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
