<!-- Under a beam (generalization scene): carry an upright tube (0.06 m diameter, 0.36 m long,
     a hydraulic cylinder body) from a stand on the robot's right to a stand on its left. The
     gripper holds it at its middle from its -y side (approach +y, the direction of travel).
     A cable tray, cantilevered from a column at the far side of the cell, crosses over the
     path at y = 0 with its underside at z = 0.58 m, 6 cm above the tube's top at the start
     and goal heights. It was installed after the path was taught. World frame = robot base
     frame, z up, metres. Obstacles only; see scenes/README.md. -->
<mujoco model="under_beam">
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
    <!-- Stands: 0.16 x 0.16 m tops at z = 0.14 m under the tube's foot (2 cm below it). -->
    <body name="stand_right" pos="0.5 -0.385 0">
      <geom name="stand_right_top" type="box" pos="0 0 0.13" size="0.08 0.08 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="stand_right_leg" type="box" pos="0 0 0.06" size="0.03 0.03 0.06"
            rgba="0.35 0.38 0.42 1"/>
    </body>
    <body name="stand_left" pos="0.5 0.395 0">
      <geom name="stand_left_top" type="box" pos="0 0 0.13" size="0.08 0.08 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="stand_left_leg" type="box" pos="0 0 0.06" size="0.03 0.03 0.06"
            rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- Cable tray: 0.10 m wide, 0.08 m deep, from x = 0.45 m to the column at x = 0.95 m,
         underside at z = 0.58 m; the column (0.06 x 0.06 m) stands on the floor. -->
    <body name="cable_tray" pos="0.70 0 0.62">
      <geom name="tray" type="box" pos="0 0 0" size="0.25 0.05 0.04"
            rgba="0.85 0.7 0.2 1"/>
      <geom name="tray_column" type="box" pos="0.25 0 -0.31" size="0.03 0.03 0.35"
            rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
