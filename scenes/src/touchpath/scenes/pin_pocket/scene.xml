<!-- Pin pocket (held-out scene): a cast housing (0.12 x 0.10 x 0.06 m, gripped from above at
     the centre of its top face) is moved from a pick table on the robot's right into a
     locating pocket of a machining fixture on its front left. A locating pin for the cover
     plate (fitted in the next operation) stands on the fixture plate 8.5 cm in front of the
     pocket's centre on the side the housing comes from, 8 cm above the plate. World frame =
     robot base frame, z up, metres. Obstacles only. -->
<mujoco model="pin_pocket">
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
    <!-- Pick table, top at z = 0.245 m (the housing 1 cm above it at the start). -->
    <body name="pick_table" pos="0.40 -0.22 0">
      <geom name="pick_top" type="box" pos="0 0 0.235" size="0.10 0.09 0.01" rgba="0.45 0.5 0.58 1"/>
      <geom name="pick_leg" type="box" pos="0 0 0.1125" size="0.04 0.04 0.1125" rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- Fixture: plate 0.30 x 0.28 m, top at z = 0.22 m, with a pocket 0.136 x 0.116 m, 25 mm
         deep (floor at z = 0.195 m), centred on the body origin; the pin (16 mm diameter) at
         y = -0.085 m from the pocket's centre, top at z = 0.30 m. -->
    <body name="fixture" pos="0.46 0.22 0">
      <geom name="fixture_floor" type="box" pos="0 0 0.1825" size="0.15 0.14 0.0125" rgba="0.35 0.45 0.6 1"/>
      <geom name="rim_near" type="box" pos="0 -0.099 0.2075" size="0.15 0.041 0.0125" rgba="0.35 0.45 0.6 1"/>
      <geom name="rim_far" type="box" pos="0 0.099 0.2075" size="0.15 0.041 0.0125" rgba="0.35 0.45 0.6 1"/>
      <geom name="rim_inner" type="box" pos="-0.109 0 0.2075" size="0.041 0.058 0.0125" rgba="0.35 0.45 0.6 1"/>
      <geom name="rim_outer" type="box" pos="0.109 0 0.2075" size="0.041 0.058 0.0125" rgba="0.35 0.45 0.6 1"/>
      <geom name="fixture_stand" type="box" pos="0 0 0.085" size="0.08 0.08 0.085" rgba="0.35 0.38 0.42 1"/>
      <geom name="pin" type="cylinder" pos="0 -0.085 0.26" size="0.008 0.04" rgba="0.8 0.2 0.15 1"/>
    </body>
  </worldbody>
</mujoco>
