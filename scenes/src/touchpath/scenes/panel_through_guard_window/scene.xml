<!-- panel_through_guard_window: the loading window of a machine guard straight in front of the robot, in the
     plane x = 0.47 m: a building column on its right (inner face y = -0.23 m), the guard's post on
     its left (inner face y = +0.23 m), the guard's sill panel below (top z = 0.24 m). The guard's
     top rail is at z = 0.80 m (a 0.46 x 0.56 m window when the path was taught); a cable tray hung
     across the window afterwards (its end bolted to the column, hung from a rod on the left) has its
     underside at z = 0.64 m, leaving 0.46 m wide x 0.40 m high. The 0.54 m wide sheet panel passes
     only rolled about the travel direction (x) by about 33-46 degrees. Pick table on the front
     right, receiving table behind the window. World frame = robot base frame, z up, metres.
     Obstacles only. -->
<mujoco model="panel_through_guard_window">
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
    <!-- building column, 0.10 x 0.10 m -->
    <body name="column" pos="0.47 -0.28 0">
      <geom name="column" type="box" pos="0 0 0.8" size="0.05 0.05 0.8" rgba="0.62 0.6 0.55 1"/>
    </body>
    <!-- machine guard: post, sill panel, top rail (body origin at the window's bottom centre) -->
    <body name="guard" pos="0.47 0 0.24">
      <geom name="post" type="box" pos="0 0.255 0.36" size="0.025 0.025 0.60" rgba="0.95 0.8 0.1 1"/>
      <geom name="sill" type="box" pos="0 0 -0.12" size="0.01 0.23 0.12" rgba="0.95 0.8 0.1 1"/>
      <geom name="top_rail" type="box" pos="0 0.025 0.58" size="0.025 0.255 0.02" rgba="0.95 0.8 0.1 1"/>
    </body>
    <!-- cable tray across the window (0.10 wide, 0.06 deep), hung from a rod at y = 0.50 m -->
    <body name="cable_tray" pos="0.47 0 0.64">
      <geom name="tray" type="box" pos="0 0.21 0.03" size="0.05 0.44 0.03" rgba="0.55 0.58 0.62 1"/>
      <geom name="rod" type="cylinder" pos="0 0.50 0.33" size="0.006 0.27" rgba="0.4 0.42 0.45 1"/>
    </body>
    <!-- pick table on the front right, top z = 0.337 m (the panel 5 cm above it at the start,
         the depart pose) -->
    <body name="pick_table" pos="0.20 -0.50 0">
      <geom name="pick_top" type="box" pos="0 0 0.327" size="0.12 0.25 0.01" rgba="0.45 0.5 0.58 1"/>
      <geom name="pick_leg" type="box" pos="0 0 0.16" size="0.04 0.04 0.16" rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- receiving table behind the window, top z = 0.22 m -->
    <body name="out_table" pos="0.72 0 0">
      <geom name="out_top" type="box" pos="0 0 0.21" size="0.14 0.25 0.01" rgba="0.45 0.5 0.58 1"/>
      <geom name="out_leg" type="box" pos="0 0 0.10" size="0.04 0.04 0.10" rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
