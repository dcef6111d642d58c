<!-- Under a hood (held-out scene): a tray (0.22 wide x 0.30 long x 0.012 m) carrying a
     0.10 m cube of a part is gripped at its front edge (gripper horizontal, pointing -y) and
     pulled out from under an extraction hood on the robot's front right, then raised onto an
     outbound conveyor on its front left. The hood stands over a bench (top z = 0.20 m); its
     opening faces +y and is 0.28 m wide, its front lip hangs down to z = 0.34 m, 1.9 cm above
     the part's top while the tray sits on the bench. World frame = robot base frame, z up,
     metres. Obstacles only. -->
<mujoco model="under_hood">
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
    <!-- Hood and bench: body origin on the floor under the opening's centre line at the lip. -->
    <body name="hood" pos="0.46 -0.12 0">
      <geom name="bench_top" type="box" pos="0 -0.19 0.19" size="0.15 0.19 0.01" rgba="0.45 0.5 0.58 1"/>
      <geom name="bench_leg" type="box" pos="0 -0.19 0.09" size="0.05 0.05 0.09" rgba="0.35 0.38 0.42 1"/>
      <geom name="hood_roof" type="box" pos="0 -0.19 0.41" size="0.15 0.19 0.01" rgba="0.85 0.7 0.25 1"/>
      <geom name="hood_back" type="box" pos="0 -0.375 0.30" size="0.15 0.005 0.10" rgba="0.85 0.7 0.25 1"/>
      <geom name="hood_side_in" type="box" pos="-0.145 -0.19 0.30" size="0.005 0.19 0.10" rgba="0.85 0.7 0.25 1"/>
      <geom name="hood_side_out" type="box" pos="0.145 -0.19 0.30" size="0.005 0.19 0.10" rgba="0.85 0.7 0.25 1"/>
      <geom name="hood_lip" type="box" pos="0 -0.005 0.37" size="0.15 0.005 0.03" rgba="0.85 0.7 0.25 1"/>
    </body>
    <!-- Outbound conveyor, top at z = 0.28 m, y 0.20-0.46 m. -->
    <body name="conveyor" pos="0.46 0.33 0">
      <geom name="conveyor_top" type="box" pos="0 0 0.265" size="0.15 0.13 0.015" rgba="0.3 0.3 0.32 1"/>
      <geom name="conveyor_leg" type="box" pos="0 0 0.125" size="0.05 0.05 0.125" rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
