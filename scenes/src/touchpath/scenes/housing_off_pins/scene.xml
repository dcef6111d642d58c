<!-- housing_off_pins: a cast gearbox housing (0.20 x 0.12 x 0.07 m body, two 15 mm ears at
     its ends, 0.332 m over the ears) sits on a robot loading fixture on the front right, located
     by two 12 mm locating pins 0.25 m apart (35 mm tall) through a 28 x 28 mm hole (ear A, +x)
     and a 44 x 28 mm slot (ear B, -x): 8 mm of play across, the ears 5 mm above the plate at the
     start, so the ears clear the pin tips only after a 30 mm lift. It goes, turned a quarter turn
     about the vertical, between the 0.20 m guides of an outbound conveyor on the front left.
     World frame = robot base frame, z up, metres. Obstacles only. -->
<mujoco model="housing_off_pins">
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
    <!-- Loading fixture: body origin at the plate's top centre (0.45, -0.25, 0.22). -->
    <body name="fixture" pos="0.45 -0.25 0.22">
      <geom name="plate" type="box" pos="0 0 -0.01" size="0.19 0.08 0.01" rgba="0.35 0.45 0.6 1"/>
      <geom name="stand" type="box" pos="0 0 -0.12" size="0.08 0.05 0.10" rgba="0.3 0.32 0.36 1"/>
      <geom name="base" type="box" pos="0 0 -0.21" size="0.16 0.10 0.01" rgba="0.3 0.32 0.36 1"/>
      <geom name="pin_a" type="cylinder" pos="0.125 0 0.0175" size="0.006 0.0175" rgba="0.85 0.85 0.88 1"/>
      <geom name="pin_b" type="cylinder" pos="-0.125 0 0.0175" size="0.006 0.0175" rgba="0.85 0.85 0.88 1"/>
    </body>
    <!-- Outbound conveyor along y: belt top z = 0.20 m, guides 0.20 m apart (inner faces
         x = 0.35 and 0.55 m), 25 mm above the belt. -->
    <body name="conveyor" pos="0.45 0.45 0">
      <geom name="belt" type="box" pos="0 0 0.19" size="0.12 0.28 0.01" rgba="0.15 0.15 0.17 1"/>
      <geom name="frame" type="box" pos="0 0 0.09" size="0.10 0.26 0.09" rgba="0.4 0.42 0.46 1"/>
      <geom name="guide_near" type="box" pos="-0.105 0 0.2125" size="0.005 0.28 0.0125" rgba="0.9 0.75 0.1 1"/>
      <geom name="guide_far" type="box" pos="0.105 0 0.2125" size="0.005 0.28 0.0125" rgba="0.9 0.75 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
