<!-- Tote tip into feeder hopper: a small plastic tote of loose screws (outer 0.24 x 0.16 x 0.10 m,
     walls 6 mm) is gripped at the top of its trailing short wall (TCP 2 cm below the wall's top,
     TCP down), taken from a supply table on the robot's right and tipped, leading wall first, into
     the bulk hopper of a vibratory bowl feeder in front of the robot. Hopper: open top, inner
     opening x 0.33-0.57 m, y -0.16 to 0.14 m, sheet walls 6 mm, a sloped floor running down
     towards the feeder bowl. After the path was taught (rim then at z = 0.30 m) a 6 cm extension
     collar was fitted for a larger batch: the rim is now at z = 0.36 m. World frame = robot base frame, z up, metres.
     Obstacles only. -->
<mujoco model="tote_tip_feeder">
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
    <!-- Supply table on the robot's right, top at z = 0.40 m (the tote's bottom 2 cm above it at
         the start, the tote already lifted off). -->
    <body name="supply" pos="0.45 -0.38 0">
      <geom name="supply_top" type="box" pos="0 0 0.39" size="0.12 0.14 0.01" rgba="0.45 0.5 0.58 1"/>
      <geom name="supply_leg" type="box" pos="0 0 0.19" size="0.04 0.04 0.19" rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- Feeder hopper, body origin at the centre of the inner opening on the floor (0.45, -0.01).
         Walls from z = 0.20 to 0.30 m, collar from 0.30 to the rim at 0.36 m. -->
    <body name="hopper" pos="0.45 -0.01 0">
      <geom name="wall_near" type="box" pos="0 -0.153 0.25" size="0.126 0.003 0.05" rgba="0.55 0.6 0.68 1"/>
      <geom name="wall_far" type="box" pos="0 0.153 0.25" size="0.126 0.003 0.05" rgba="0.55 0.6 0.68 1"/>
      <geom name="wall_front" type="box" pos="-0.123 0 0.25" size="0.003 0.15 0.05" rgba="0.55 0.6 0.68 1"/>
      <geom name="wall_rear" type="box" pos="0.123 0 0.25" size="0.003 0.15 0.05" rgba="0.55 0.6 0.68 1"/>
      <!-- extension collar (fitted after the path was taught): raises the rim from 0.30 to 0.36 m -->
      <geom name="collar_near" type="box" pos="0 -0.153 0.33" size="0.126 0.003 0.03" rgba="0.95 0.75 0.1 1"/>
      <geom name="collar_far" type="box" pos="0 0.153 0.33" size="0.126 0.003 0.03" rgba="0.95 0.75 0.1 1"/>
      <geom name="collar_front" type="box" pos="-0.123 0 0.33" size="0.003 0.15 0.03" rgba="0.95 0.75 0.1 1"/>
      <geom name="collar_rear" type="box" pos="0.123 0 0.33" size="0.003 0.15 0.03" rgba="0.95 0.75 0.1 1"/>
      <!-- sloped floor: 0.30 m long in y, falling 0.08 m towards -y (0.27 rad about x) -->
      <geom name="hopper_floor" type="box" pos="0 0 0.25" size="0.12 0.155 0.003"
            quat="0.99152 0.12993 0 0" rgba="0.5 0.52 0.55 1"/>
      <geom name="stand" type="box" pos="0 0.0 0.10" size="0.05 0.05 0.10" rgba="0.35 0.38 0.42 1"/>
      <!-- discharge chute towards the bowl feeder -->
      <geom name="chute" type="box" pos="0 -0.20 0.215" size="0.03 0.045 0.005" rgba="0.5 0.52 0.55 1"/>
    </body>
  </worldbody>
</mujoco>
