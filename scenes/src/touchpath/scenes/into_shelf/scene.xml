<!-- Into a shelf (generalization scene): push a carton (0.20 deep x 0.16 wide x 0.12 m
     high, held by a vacuum pad on its rear face, approach +x) from a buffer table beside the
     robot into the upper-right compartment of a two-bay shelf on its front left. The shelf's
     front is the plane x = 0.55 m; each bay is 0.22 m wide, 0.26 m deep and 0.18 m high, the
     target bay's floor at z = 0.30 m. The taught path cuts the corner diagonally, so the
     carton's front meets the front edge of the bay's right-hand wall. World frame = robot base
     frame, z up, metres. Obstacles only; see scenes/README.md. -->
<mujoco model="into_shelf">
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
    <!-- Shelf origin: front plane (x), target bay centre line (y), floor. Two bays,
         y -0.125 - 0.125 (target) and 0.125 - 0.36; two levels, boards at z 0.05 and 0.30,
         top board at 0.48; back panel at x 0.26 - 0.27. -->
    <body name="shelf" pos="0.55 0.40 0">
      <geom name="board_low" type="box" pos="0.135 0.1175 0.0425" size="0.135 0.2425 0.0075"
            rgba="0.65 0.5 0.35 1"/>
      <geom name="board_mid" type="box" pos="0.135 0.1175 0.2925" size="0.135 0.2425 0.0075"
            rgba="0.65 0.5 0.35 1"/>
      <geom name="board_top" type="box" pos="0.135 0.1175 0.4875" size="0.135 0.2425 0.0075"
            rgba="0.65 0.5 0.35 1"/>
      <geom name="wall_right" type="box" pos="0.135 -0.1175 0.2475" size="0.135 0.0075 0.2475"
            rgba="0.55 0.42 0.3 1"/>
      <geom name="divider" type="box" pos="0.135 0.1175 0.2475" size="0.135 0.0075 0.2475"
            rgba="0.55 0.42 0.3 1"/>
      <geom name="wall_left" type="box" pos="0.135 0.3525 0.2475" size="0.135 0.0075 0.2475"
            rgba="0.55 0.42 0.3 1"/>
      <geom name="back_panel" type="box" pos="0.265 0.1175 0.2475" size="0.005 0.2425 0.2475"
            rgba="0.55 0.42 0.3 1"/>
    </body>
    <!-- Buffer table beside the robot, top at z = 0.30 m (the carton 1 cm above it). -->
    <body name="buffer_table" pos="0.24 0.22 0">
      <geom name="buffer_top" type="box" pos="0 0 0.29" size="0.13 0.11 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="buffer_leg" type="box" pos="0 0 0.14" size="0.04 0.04 0.14"
            rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
