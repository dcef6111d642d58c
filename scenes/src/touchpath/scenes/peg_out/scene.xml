<!-- Peg out (generalization scene): pull a locating pin (0.032 m diameter, 0.16 m long, with a
     0.052 m collar at the gripped end) out of a horizontal 0.048 m square bore in a fixture
     block on the robot's right, where it sits 7 cm deep, and carry it, tipped down, to a
     hand-over pose in front. The gripper holds the collar, approach -y (into the bore). The
     taught path starts moving sideways and turning while the pin is still in the bore, so
     the pin's shank meets the bore's walls. World frame = robot base frame, z up, metres.
     Obstacles only; see scenes/README.md. -->
<mujoco model="peg_out">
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
    <!-- Fixture block 0.20 x 0.08 x 0.20 m, bore 0.048 x 0.048 m along y, its mouth (the
         body origin) at (0.40, -0.50, 0.30); a pedestal to the floor. -->
    <body name="fixture" pos="0.40 -0.50 0.30">
      <geom name="block_top" type="box" pos="0 -0.04 0.062" size="0.1 0.04 0.038"
            rgba="0.55 0.55 0.6 1"/>
      <geom name="block_bottom" type="box" pos="0 -0.04 -0.062" size="0.1 0.04 0.038"
            rgba="0.55 0.55 0.6 1"/>
      <geom name="block_left" type="box" pos="-0.062 -0.04 0" size="0.038 0.04 0.024"
            rgba="0.55 0.55 0.6 1"/>
      <geom name="block_right" type="box" pos="0.062 -0.04 0" size="0.038 0.04 0.024"
            rgba="0.55 0.55 0.6 1"/>
      <geom name="pedestal" type="box" pos="0 -0.04 -0.2" size="0.06 0.04 0.1"
            rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
