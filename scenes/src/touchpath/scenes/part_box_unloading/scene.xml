<!-- Part box unloading (paper Fig. 7a): carry a part box (0.30 x 0.20 x 0.15 m, held from the
     top) from an inbound table on the robot's right to an outbound conveyor on its left, across
     a cart lane in front of the robot. The cart (mocap body "cart") stands parked outside the
     lane while the path is taught; when the held box comes within the task's trigger distance
     it rolls 0.50 m along -x on its rail into the lane, under the taught path, and stays there
     (simulator/scene_dynamics.py). Its load (nested empty trays, top at 0.24 m) rises above the
     low middle of the taught path, and both tables stand well above it.
     World frame = robot base frame, z up, metres. Obstacles only; see scenes/README.md. -->
<mujoco model="part_box_unloading">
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
    <!-- Inbound table, 0.32 x 0.32 m, top at z = 0.39 m, inner edge at y = -0.30 m. The taught
         path starts at the depart pose, box bottom 6 cm above the top. -->
    <body name="inbound_table" pos="0.32 -0.46 0">
      <geom name="inbound_top" type="box" pos="0 0 0.375" size="0.16 0.16 0.015"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="inbound_base" type="box" pos="0 0 0.18" size="0.13 0.13 0.18"
            rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- Outbound conveyor, 0.36 x 0.36 m, top at z = 0.41 m, inner edge at y = 0.33 m. The
         taught path ends at the approach pose, box bottom 6 cm above the top. -->
    <body name="outbound_conveyor" pos="0.32 0.51 0">
      <geom name="outbound_top" type="box" pos="0 0 0.395" size="0.18 0.18 0.015"
            rgba="0.35 0.5 0.4 1"/>
      <geom name="outbound_base" type="box" pos="0 0 0.19" size="0.15 0.15 0.19"
            rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- Rail of the cart lane (visual only). -->
    <geom name="rail" type="box" pos="0.90 0 0.003" size="0.55 0.22 0.003" rgba="0.8 0.75 0.2 1"
          contype="0" conaffinity="0"/>
    <!-- Cart (a low platform trolley), parked: deck 0.50 x 0.40 m, top at 0.19 m; load of
         nested empty trays 0.30 x 0.30 x 0.05 m, top at 0.24 m; push handle at the far end up
         to 0.90 m. In the lane (x = 0.60 m) the load spans x 0.40 - 0.70 m, y -0.15 - 0.15 m. -->
    <body name="cart" mocap="true" pos="1.10 0 0">
      <geom name="cart_deck" type="box" pos="0 0 0.17" size="0.25 0.20 0.02"
            rgba="0.25 0.35 0.6 1"/>
      <geom name="cart_chassis" type="box" pos="0 0 0.10" size="0.22 0.17 0.05"
            rgba="0.2 0.2 0.22 1"/>
      <geom name="cart_wheel_1" type="cylinder" pos="0.19 0.15 0.05" size="0.05 0.02"
            quat="0.7071068 0.7071068 0 0" rgba="0.1 0.1 0.1 1"/>
      <geom name="cart_wheel_2" type="cylinder" pos="0.19 -0.15 0.05" size="0.05 0.02"
            quat="0.7071068 0.7071068 0 0" rgba="0.1 0.1 0.1 1"/>
      <geom name="cart_wheel_3" type="cylinder" pos="-0.19 0.15 0.05" size="0.05 0.02"
            quat="0.7071068 0.7071068 0 0" rgba="0.1 0.1 0.1 1"/>
      <geom name="cart_wheel_4" type="cylinder" pos="-0.19 -0.15 0.05" size="0.05 0.02"
            quat="0.7071068 0.7071068 0 0" rgba="0.1 0.1 0.1 1"/>
      <geom name="cart_load" type="box" pos="-0.05 0 0.215" size="0.15 0.15 0.025"
            rgba="0.85 0.65 0.3 1"/>
      <geom name="cart_post_1" type="cylinder" fromto="0.23 0.17 0.19 0.23 0.17 0.90"
            size="0.012" rgba="0.7 0.7 0.72 1"/>
      <geom name="cart_post_2" type="cylinder" fromto="0.23 -0.17 0.19 0.23 -0.17 0.90"
            size="0.012" rgba="0.7 0.7 0.72 1"/>
      <geom name="cart_handle" type="cylinder" fromto="0.23 -0.17 0.90 0.23 0.17 0.90"
            size="0.012" rgba="0.7 0.7 0.72 1"/>
    </body>
  </worldbody>
</mujoco>
