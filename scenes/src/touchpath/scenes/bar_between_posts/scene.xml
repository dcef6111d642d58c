<!-- Bar between posts (generalization scene; the contact moment turns the wrong way): pass a
     steel bar (0.40 x 0.04 x 0.05 m, gripped from above at its middle) through the 0.22 m gap
     between two posts of a guard fence on the robot's left, from a table in front of the
     fence to a trough behind it, where it lies along the direction of travel. The bar
     starts parallel to the fence; it fits through the gap only once turned by at least about
     65 deg. The taught path turns it on the way but has turned it only 15-20 deg when the
     bar's leading end meets a post: the post pushes that end back, which turns the bar back
     towards the fence's direction. It must keep turning on, against the moment.
     World frame = robot base frame, z up, metres. Obstacles only; see scenes/README.md. -->
<mujoco model="bar_between_posts">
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
    <!-- Fence: posts of 0.05 m diameter at x = 0.065 and 0.335 m, y = 0.48 m (0.22 m clear
         between them), floor to 0.90 m, and a lower rail at z 0.10 - 0.14 m between them;
         next posts 0.50 m further out with mesh panels between (here as thin boxes). -->
    <body name="fence" pos="0 0 0">
      <geom name="post_near" type="cylinder" fromto="0.065 0.48 0 0.065 0.48 0.9" size="0.025"
            rgba="0.9 0.8 0.1 1"/>
      <geom name="post_far" type="cylinder" fromto="0.335 0.48 0 0.335 0.48 0.9" size="0.025"
            rgba="0.9 0.8 0.1 1"/>
      <geom name="rail_low" type="box" pos="0.2 0.48 0.12" size="0.11 0.015 0.02"
            rgba="0.9 0.8 0.1 1"/>
      <geom name="panel_near" type="box" pos="-0.185 0.48 0.45" size="0.225 0.005 0.45"
            rgba="0.3 0.3 0.32 1"/>
      <geom name="panel_far" type="box" pos="0.585 0.48 0.45" size="0.225 0.005 0.45"
            rgba="0.3 0.3 0.32 1"/>
    </body>
    <!-- Table in front of the fence (top at z = 0.29 m) and the trough behind it (bottom at
         z = 0.29 m, 0.10 m wide inside, along y, sides up to 0.33 m). -->
    <body name="table" pos="0.20 0.24 0">
      <geom name="table_top" type="box" pos="0 0 0.28" size="0.24 0.1 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="table_leg" type="box" pos="0 0 0.135" size="0.04 0.04 0.135"
            rgba="0.35 0.38 0.42 1"/>
    </body>
    <body name="trough" pos="0.20 0.69 0">
      <geom name="trough_bottom" type="box" pos="0 0 0.28" size="0.07 0.16 0.01"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="trough_side_near" type="box" pos="-0.06 0 0.31" size="0.01 0.16 0.02"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="trough_side_far" type="box" pos="0.06 0 0.31" size="0.01 0.16 0.02"
            rgba="0.45 0.5 0.58 1"/>
      <geom name="trough_leg" type="box" pos="0 0 0.135" size="0.04 0.04 0.135"
            rgba="0.35 0.38 0.42 1"/>
    </body>
  </worldbody>
</mujoco>
