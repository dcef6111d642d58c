<!-- Yarn cone removal (paper Fig. 7b): pull a yarn cone off an inclined peg of a creel and
     stand it upright on a tray. The cone (held object, task.json) is hollow: its bore is
     tapered like a real cone tube's (flats at r = 0.025 m at the small end, 0.05 m at the big
     end) and slides over the peg (r = 0.012 m), so it leaves the peg only by moving along the
     peg's axis, which rises 20 degrees towards the robot; rotating it while the bore is still
     on the peg jams it. Pegs to either side carry cones (solid stacked cylinders). The creel
     stands to the robot's front right (target peg at y = -0.3 m) so that the wrist stays far
     from its q5 = 0 singularity around the start. World frame = robot base frame, z up,
     metres. Obstacles only; see scenes/README.md. -->
<mujoco model="yarn_cone_removal">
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
    <!-- Creel origin: the target peg's root on the board's front face. Peg axis (tip
         direction) a = (-cos 20deg, 0, sin 20deg), length 0.12 m from the board face. The
         board reaches from 4 cm above the floor (the foot) to 0.95 m. -->
    <body name="creel" pos="0.55 -0.3 0.5">
      <geom name="board" type="box" pos="0.01 0 -0.0050" size="0.01 0.5 0.4550"
            rgba="0.55 0.45 0.35 1"/>
      <geom name="creel_foot" type="box" pos="0.06 0 -0.4800" size="0.08 0.5 0.02"
            rgba="0.35 0.38 0.42 1"/>
      <geom name="peg_target" type="cylinder" fromto="0.01 0.000 -0.003640 -0.112763 0.000 0.041042"
            size="0.012" rgba="0.6 0.6 0.62 1"/>
      <geom name="peg_left" type="cylinder" fromto="0.01 0.300 -0.003640 -0.112763 0.300 0.041042"
            size="0.012" rgba="0.6 0.6 0.62 1"/>
      <geom name="cone_left_0" type="cylinder" fromto="-0.042286 0.300 0.015391 -0.092403 0.300 0.033632"
            size="0.0917" rgba="0.85 0.3 0.3 1"/>
      <geom name="cone_left_1" type="cylinder" fromto="-0.092403 0.300 0.033632 -0.142520 0.300 0.051873"
            size="0.0750" rgba="0.85 0.3 0.3 1"/>
      <geom name="cone_left_2" type="cylinder" fromto="-0.142520 0.300 0.051873 -0.192637 0.300 0.070114"
            size="0.0583" rgba="0.85 0.3 0.3 1"/>
      <geom name="peg_right" type="cylinder" fromto="0.01 -0.300 -0.003640 -0.112763 -0.300 0.041042"
            size="0.012" rgba="0.6 0.6 0.62 1"/>
      <geom name="cone_right_0" type="cylinder" fromto="-0.042286 -0.300 0.015391 -0.092403 -0.300 0.033632"
            size="0.0917" rgba="0.85 0.3 0.3 1"/>
      <geom name="cone_right_1" type="cylinder" fromto="-0.092403 -0.300 0.033632 -0.142520 -0.300 0.051873"
            size="0.0750" rgba="0.85 0.3 0.3 1"/>
      <geom name="cone_right_2" type="cylinder" fromto="-0.142520 -0.300 0.051873 -0.192637 -0.300 0.070114"
            size="0.0583" rgba="0.85 0.3 0.3 1"/>
    </body>
    <!-- Tray the cone is stood on (top at z = 0.185 m, 3 cm below the upright cone at the goal). -->
    <body name="tray" pos="0.2300 -0.3200 0.0925">
      <geom name="tray" type="box" size="0.14 0.19 0.0925" rgba="0.35 0.5 0.4 1"/>
    </body>
  </worldbody>
</mujoco>
