<!-- Slot, nose up (generalization scene; the contact moment turns the wrong way): insert a
     thin aluminium plate (0.22 x 0.16 x 0.006 m) through a 0.22 x 0.03 m slot in a vertical
     panel on the robot's right. The gripper clamps the plate's trailing edge (approach -y, the
     insertion direction). The plate comes out of an inclined magazine pitched 0.22 rad (12.6
     deg) nose up, and the taught path levels it only after the via in front of the panel: the
     nose arrives 4-5 cm above the slot and strikes the panel's face. The panel pushes the nose
     back, which turns the plate further nose up about the grip; levelling it (against that
     moment) is what frees it. World frame = robot base frame, z up, metres. Obstacles only;
     see scenes/README.md. -->
<mujoco model="slot_nose_up">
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
    <!-- Fixture: panel 0.50 m wide (x 0.20 - 0.70), 12 mm thick, z 0.15 - 0.75 m, on a
         pedestal; slot x 0.34 - 0.56, z 0.435 - 0.465; a receiving table behind it, top at
         z = 0.43 m. Body origin: panel front face (the robot's side), slot centre. -->
    <body name="fixture" pos="0.45 -0.36 0.45">
      <geom name="panel_below" type="box" pos="0 -0.006 -0.1575" size="0.25 0.006 0.1425"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="panel_above" type="box" pos="0 -0.006 0.1575" size="0.25 0.006 0.1425"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="panel_left_of_slot" type="box" pos="-0.18 -0.006 0" size="0.07 0.006 0.015"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="panel_right_of_slot" type="box" pos="0.18 -0.006 0" size="0.07 0.006 0.015"
            rgba="0.9 0.55 0.15 1"/>
      <geom name="pedestal" type="box" pos="0 -0.15 -0.375" size="0.25 0.15 0.075"
            rgba="0.35 0.38 0.42 1"/>
      <geom name="receiving_table" type="box" pos="0 -0.162 -0.03" size="0.2 0.15 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="receiving_table_leg" type="box" pos="0 -0.162 -0.17" size="0.04 0.04 0.13"
            rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
