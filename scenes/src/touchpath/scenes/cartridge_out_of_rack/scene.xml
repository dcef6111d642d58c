<!-- Cartridge out of rack: a filter cartridge (0.20 m long, 0.06 m wide, 0.08 m high) lies in
     a horizontal slot of a cartridge rack in front of the robot. The slots run along y and
     open towards the robot's left (+y); the cartridge's end sticks 2.5 cm out of the slot's
     mouth and is gripped there from the +y side (approach -y). It must be slid sideways
     (+y) out of the slot before it can be moved towards the robot onto a hand-over tray on the
     front left. Slot interior: x 0.41-0.49 m (1 cm either side of the cartridge), z 0.25-0.35
     m (1 cm above and below), back wall at y = -0.22 m, mouth at y = 0.0 m.
     World frame = robot base frame, z up, metres. Obstacles only. -->
<mujoco model="cartridge_out_of_rack">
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
    <!-- Rack: body origin at the slot's mouth centre (0.45, 0, 0.30). Three levels of slots
         (the target slot in the middle), side walls 0.01 m thick, shelf plates 0.01 m thick. -->
    <body name="rack" pos="0.45 0 0.30">
      <geom name="wall_front" type="box" pos="-0.045 -0.11 0.0" size="0.005 0.11 0.165" rgba="0.55 0.6 0.68 1"/>
      <geom name="wall_rear" type="box" pos="0.045 -0.11 0.0" size="0.005 0.11 0.165" rgba="0.55 0.6 0.68 1"/>
      <geom name="back" type="box" pos="0 -0.225 0.0" size="0.05 0.005 0.165" rgba="0.5 0.54 0.6 1"/>
      <geom name="shelf_low" type="box" pos="0 -0.11 -0.16" size="0.04 0.11 0.005" rgba="0.6 0.64 0.7 1"/>
      <geom name="shelf_floor" type="box" pos="0 -0.11 -0.055" size="0.04 0.11 0.005" rgba="0.6 0.64 0.7 1"/>
      <geom name="shelf_roof" type="box" pos="0 -0.11 0.055" size="0.04 0.11 0.005" rgba="0.6 0.64 0.7 1"/>
      <geom name="shelf_top" type="box" pos="0 -0.11 0.16" size="0.04 0.11 0.005" rgba="0.6 0.64 0.7 1"/>
      <geom name="plinth" type="box" pos="0 -0.11 -0.2325" size="0.05 0.11 0.0675" rgba="0.35 0.38 0.42 1"/>
      <!-- cartridges in the slots above and below -->
      <geom name="cart_above" type="box" pos="0 -0.075 0.105" size="0.03 0.10 0.04" rgba="0.75 0.75 0.78 1"/>
      <geom name="cart_below" type="box" pos="0 -0.075 -0.105" size="0.03 0.10 0.04" rgba="0.75 0.75 0.78 1"/>
    </body>
    <!-- Hand-over tray on the front left, top at z = 0.25 m (the cartridge 1 cm above it at
         the goal), centred under the goal's cartridge. -->
    <body name="tray" pos="0.36 0.335 0">
      <geom name="tray_top" type="box" pos="0 0 0.24" size="0.06 0.12 0.01" rgba="0.45 0.5 0.58 1"/>
            <geom name="tray_leg" type="box" pos="0 0 0.115" size="0.03 0.03 0.115" rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
