<!-- Chip tray and coolant nozzle: a machined block (0.10 x 0.08 x 0.05 m, gripped from above
     at the centre of its top face) is lifted out of the chip tray of a machining centre on the
     robot's front right and put on an outbound table in front. The flexible coolant nozzle
     (a Loc-Line hose from a manifold on the machine's rear wall) was bent back down towards
     the work after the path was taught; its tip now hangs 6 cm above the block's top, over the
     block's rear half. Chip tray interior x 0.40-0.62 m, y -0.46 to -0.24 m, floor top at
     z = 0.20 m, rim at z = 0.27 m. World frame = robot base frame, z up, metres. -->
<mujoco model="chip_tray_nozzle">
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
    <!-- Chip tray on the machine table: body origin at the tray's floor centre. -->
    <body name="chip_tray" pos="0.51 -0.35 0.20">
      <geom name="tray_floor" type="box" pos="0 0 -0.005" size="0.12 0.12 0.005" rgba="0.5 0.52 0.55 1"/>
      <geom name="tray_wall_front" type="box" pos="-0.115 0 0.035" size="0.005 0.12 0.035" rgba="0.55 0.6 0.68 1"/>
      <geom name="tray_wall_rear" type="box" pos="0.115 0 0.035" size="0.005 0.12 0.035" rgba="0.55 0.6 0.68 1"/>
      <geom name="tray_wall_left" type="box" pos="0 0.115 0.035" size="0.11 0.005 0.035" rgba="0.55 0.6 0.68 1"/>
      <geom name="tray_wall_right" type="box" pos="0 -0.115 0.035" size="0.11 0.005 0.035" rgba="0.55 0.6 0.68 1"/>
      <geom name="machine_table" type="box" pos="0 0 -0.105" size="0.14 0.14 0.095" rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- Machine rear wall with the coolant manifold and the nozzle hose (radius 0.01 m) from
         the manifold (0.74, -0.35, 0.44) down to the tip (0.55, -0.35, 0.33). -->
    <body name="nozzle" pos="0 0 0">
      <geom name="rear_wall" type="box" pos="0.79 -0.35 0.45" size="0.02 0.20 0.25" rgba="0.7 0.72 0.75 1"/>
      <geom name="manifold" type="box" pos="0.75 -0.35 0.44" size="0.02 0.03 0.03" rgba="0.3 0.3 0.32 1"/>
      <geom name="hose" type="capsule" fromto="0.74 -0.35 0.44 0.57 -0.35 0.355" size="0.01" rgba="0.95 0.55 0.1 1"/>
      <geom name="nozzle_tip" type="capsule" fromto="0.57 -0.35 0.355 0.55 -0.35 0.33" size="0.008" rgba="0.95 0.55 0.1 1"/>
    </body>
    <!-- Outbound table in front, top at z = 0.295 m (the block 1 cm above it at the goal). -->
    <body name="out_table" pos="0.40 -0.05 0">
      <geom name="out_top" type="box" pos="0 0 0.285" size="0.09 0.08 0.01" rgba="0.45 0.5 0.58 1"/>
      <geom name="out_leg" type="box" pos="0 0 0.1375" size="0.03 0.03 0.1375" rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
