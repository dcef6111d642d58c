<!-- Tool holder into tool-rack fork: a steep-taper tool holder with an end mill (V-flange
     0.064 m diameter, groove core 0.050 m diameter, groove 16 mm high between two 8 mm flanges),
     held from above on its taper by a pull-stud gripper (TCP down, on the holder's axis at the top
     of the taper), is returned into a fork of the machine's tool rack on the robot's front right.
     The rack is a horizontal 8 mm plate on a stand with four fork slots opening towards the robot
     (-x), pitch 0.09 m; each slot is 0.058 m wide and closes 0.029 m behind the slot's axis, so a
     seated holder has 4 mm between its groove core and the slot's sides and back, and 4 mm
     between its flanges and the plate above and below. The target slot's axis is at
     (0.56, -0.22), plate mid-plane at z = 0.30 m; the slot at y = -0.13 m is empty, the two on
     the right (y = -0.31, -0.40 m) hold tools. A tool trolley stands under the start.
     World frame = robot base frame, z up, metres. Obstacles only. -->
<mujoco model="holder_into_tool_fork">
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
    <!-- Tool rack: body origin at the target slot's seat centre (0.56, -0.22, 0.30). The plate's
         webs between the slots are 0.032 m wide and run from the fork tips (x = -0.04) back to the
         plate's solid rear part (x = +0.029 to +0.09). -->
    <body name="tool_rack" pos="0.56 -0.22 0.30">
      <geom name="web_left_edge" type="box" pos="0.025 0.135 0" size="0.065 0.016 0.004" rgba="0.55 0.6 0.68 1"/>
      <geom name="web_left" type="box" pos="0.025 0.045 0" size="0.065 0.016 0.004" rgba="0.55 0.6 0.68 1"/>
      <geom name="web_right" type="box" pos="0.025 -0.045 0" size="0.065 0.016 0.004" rgba="0.55 0.6 0.68 1"/>
      <geom name="web_right_2" type="box" pos="0.025 -0.135 0" size="0.065 0.016 0.004" rgba="0.55 0.6 0.68 1"/>
      <geom name="web_right_edge" type="box" pos="0.025 -0.225 0" size="0.065 0.016 0.004" rgba="0.55 0.6 0.68 1"/>
      <geom name="plate_rear" type="box" pos="0.0595 -0.045 0" size="0.0305 0.196 0.004" rgba="0.55 0.6 0.68 1"/>
      <geom name="upright" type="box" pos="0.11 -0.045 -0.10" size="0.02 0.196 0.20" rgba="0.35 0.38 0.42 1"/>
      <geom name="stand" type="box" pos="0.11 -0.045 -0.25" size="0.05 0.05 0.05" rgba="0.35 0.38 0.42 1"/>
      <!-- tools seated in the slots at y = -0.09 and -0.18 (relative): flanges, groove, nut, cutter,
           taper, as the held one -->
      <geom name="tool2_taper" type="cylinder" pos="0 -0.09 0.041" size="0.022 0.025" rgba="0.7 0.7 0.72 1"/>
      <geom name="tool2_flange_top" type="cylinder" pos="0 -0.09 0.012" size="0.032 0.004" rgba="0.7 0.7 0.72 1"/>
      <geom name="tool2_flange_bottom" type="cylinder" pos="0 -0.09 -0.012" size="0.032 0.004" rgba="0.7 0.7 0.72 1"/>
      <geom name="tool2_nut" type="cylinder" pos="0 -0.09 -0.036" size="0.021 0.02" rgba="0.7 0.7 0.72 1"/>
      <geom name="tool2_cutter" type="cylinder" pos="0 -0.09 -0.086" size="0.008 0.03" rgba="0.8 0.75 0.3 1"/>
      <geom name="tool3_taper" type="cylinder" pos="0 -0.18 0.041" size="0.022 0.025" rgba="0.7 0.7 0.72 1"/>
      <geom name="tool3_flange_top" type="cylinder" pos="0 -0.18 0.012" size="0.032 0.004" rgba="0.7 0.7 0.72 1"/>
      <geom name="tool3_flange_bottom" type="cylinder" pos="0 -0.18 -0.012" size="0.032 0.004" rgba="0.7 0.7 0.72 1"/>
      <geom name="tool3_nut" type="cylinder" pos="0 -0.18 -0.036" size="0.021 0.02" rgba="0.7 0.7 0.72 1"/>
      <geom name="tool3_cutter" type="cylinder" pos="0 -0.18 -0.106" size="0.010 0.05" rgba="0.8 0.75 0.3 1"/>
    </body>
    <!-- Tool trolley under the start, top at z = 0.20 m. -->
    <body name="trolley" pos="0.34 -0.06 0">
      <geom name="trolley_top" type="box" pos="0 0 0.19" size="0.08 0.06 0.01" rgba="0.45 0.5 0.58 1"/>
      <geom name="trolley_leg" type="box" pos="0 0 0.09" size="0.03 0.03 0.09" rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
