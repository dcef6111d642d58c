<!-- Bracket off hook: unloading a powder-coated steel L-bracket from a hanger hook of an overhead
     paint line on the robot's front left. The bracket (plate 0.14 wide x 0.16 high x 4 mm, a
     0.05 m foot bent away from the robot at its bottom, a 0.06 x 0.06 m hanging tab on top with a
     26 x 40 mm slot) hangs by the slot on the horizontal arm of a J-hook (8 mm wire) that points
     towards the robot (-y) and ends in a 10 mm anti-sway upturn (the line's hooks were changed to
     this J-hook after the path was taught on straight ones). A magnet gripper holds the plate
     on its robot-side face 3 cm below the plate's centre (approach +y); at the start it has taken the part's weight and lifted it
     5 mm, so the slot's top edge is 5 mm above the wire. Hook arm: x = 0.45 m, z = 0.481 m (wire
     centre), from the drop rod at y = 0.44 m to the upturn at y = 0.37 m, upturn top at z = 0.495 m.
     Two neighbouring hooks 0.25 m either side in x carry brackets too. An outbound bin in front of
     the robot (rim z = 0.25 m) receives the part. World frame = robot base frame, z up, metres.
     Obstacles only. -->
<mujoco model="bracket_off_hook">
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
    <!-- Overhead line and hangers: body origin at the target hook's bend (0.45, 0.44, 0.481). -->
    <body name="hanger" pos="0.45 0.44 0.481">
      <geom name="monorail" type="box" pos="0 0 0.36" size="0.60 0.03 0.02" rgba="0.35 0.38 0.42 1"/>
      <geom name="trolley" type="box" pos="0 0 0.315" size="0.04 0.025 0.025" rgba="0.3 0.3 0.32 1"/>
      <geom name="drop_rod" type="capsule" fromto="0 0 0 0 0 0.29" size="0.004" rgba="0.8 0.6 0.2 1"/>
      <geom name="hook_arm" type="capsule" fromto="0 0 0 0 -0.07 0" size="0.004" rgba="0.8 0.6 0.2 1"/>
      <geom name="hook_tip" type="capsule" fromto="0 -0.07 0 0 -0.07 0.010" size="0.004" rgba="0.8 0.6 0.2 1"/>
      <!-- neighbouring hooks at x -0.25 and +0.25 with their brackets hanging on them -->
      <geom name="trolley_a" type="box" pos="-0.25 0 0.315" size="0.04 0.025 0.025" rgba="0.3 0.3 0.32 1"/>
      <geom name="drop_rod_a" type="capsule" fromto="-0.25 0 0 -0.25 0 0.29" size="0.004" rgba="0.8 0.6 0.2 1"/>
      <geom name="hook_arm_a" type="capsule" fromto="-0.25 0 0 -0.25 -0.07 0" size="0.004" rgba="0.8 0.6 0.2 1"/>
      <geom name="part_a_plate" type="box" pos="-0.25 -0.038 -0.126" size="0.07 0.002 0.08" rgba="0.6 0.3 0.3 1"/>
      <geom name="part_a_foot" type="box" pos="-0.25 -0.011 -0.204" size="0.07 0.025 0.002" rgba="0.6 0.3 0.3 1"/>
      <geom name="trolley_b" type="box" pos="0.25 0 0.315" size="0.04 0.025 0.025" rgba="0.3 0.3 0.32 1"/>
      <geom name="drop_rod_b" type="capsule" fromto="0.25 0 0 0.25 0 0.29" size="0.004" rgba="0.8 0.6 0.2 1"/>
      <geom name="hook_arm_b" type="capsule" fromto="0.25 0 0 0.25 -0.07 0" size="0.004" rgba="0.8 0.6 0.2 1"/>
      <geom name="part_b_plate" type="box" pos="0.25 -0.038 -0.126" size="0.07 0.002 0.08" rgba="0.6 0.3 0.3 1"/>
      <geom name="part_b_foot" type="box" pos="0.25 -0.011 -0.204" size="0.07 0.025 0.002" rgba="0.6 0.3 0.3 1"/>
    </body>
    <!-- Outbound bin in front of the robot: inside 0.30 x 0.30 m, rim at z = 0.25 m. -->
    <body name="out_bin" pos="0.42 0.12 0">
      <geom name="bin_floor" type="box" pos="0 0 0.10" size="0.16 0.16 0.005" rgba="0.5 0.52 0.55 1"/>
      <geom name="bin_wall_near" type="box" pos="0 -0.155 0.175" size="0.16 0.005 0.075" rgba="0.55 0.6 0.68 1"/>
      <geom name="bin_wall_far" type="box" pos="0 0.155 0.175" size="0.16 0.005 0.075" rgba="0.55 0.6 0.68 1"/>
      <geom name="bin_wall_front" type="box" pos="-0.155 0 0.175" size="0.005 0.15 0.075" rgba="0.55 0.6 0.68 1"/>
      <geom name="bin_wall_rear" type="box" pos="0.155 0 0.175" size="0.005 0.15 0.075" rgba="0.55 0.6 0.68 1"/>
      <geom name="bin_stand" type="box" pos="0 0 0.0475" size="0.06 0.06 0.0475" rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
