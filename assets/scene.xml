<!--
  Drawing scene: the NAO left arm (nao_left_arm.xml) over a horizontal whiteboard.
  Units: metres, seconds, radians. World frame = NAO torso frame (x forward, y left, z up).

  Sheet frame (DESIGN.md): origin at the sheet's bottom-left corner seen from above with the robot at the
  bottom edge; +x to the robot's right (torso -y), +y away from the robot (torso +x); the code works in
  millimetres. The default 60 x 60 mm sheet is centred at torso (0.175, 0.090), wholly inside the pen's
  reachable annular sector. Code that changes the sheet size moves `sheet_origin` and the markers.

  The board's visual geom carries the `paper` texture: the code paints the sheet, a pattern and the ink
  into it (pixel rows run along -sheet y, columns along +sheet x, as a picture seen from above).
-->
<mujoco model="nao_draw_scene">
  <include file="nao_left_arm.xml"/>

  <compiler angle="radian"/>
  <!-- implicitfast: stable with the servo damping at a 2 ms step -->
  <option timestep="0.002" integrator="implicitfast" cone="pyramidal"/>
  <statistic center="0.16 0.09 0.06" extent="0.25"/>

  <visual>
    <quality shadowsize="0" offsamples="4"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
    <global offwidth="1280" offheight="960"/>
  </visual>

  <asset>
    <!-- 4 px per mm over the 160 x 160 mm board; overwritten at run time (sheet, pattern, ink) -->
    <texture name="paper" type="2d" builtin="flat" rgb1="0.97 0.97 0.97" width="640" height="640"/>
    <material name="paper" texture="paper" texrepeat="1 1" texuniform="false" specular="0" shininess="0"
              reflectance="0"/>
    <material name="marker" rgba="0.05 0.15 0.85 1" specular="0" reflectance="0"/>
    <material name="table" rgba="0.55 0.42 0.3 1" specular="0"/>
  </asset>

  <worldbody>
    <light name="key" pos="0.3 0.3 0.8" dir="-0.3 -0.3 -1" directional="true" castshadow="false"
           diffuse="0.5 0.5 0.5"/>
    <body name="board" pos="0.175 0.090 0.02925">
      <!-- collision slab: top face at z = 0.02925, where the settled pen tip rests -->
      <geom name="board" type="box" size="0.08 0.08 0.005" pos="0 0 -0.005" group="3"
            contype="0" conaffinity="1" friction="0.3 0.005 0.0001"/>
      <!-- visual surface; xyaxes align its local frame with the sheet frame so the texture maps 1:1 -->
      <geom name="paper" type="box" size="0.08 0.08 0.005" pos="0 0 -0.005" xyaxes="0 -1 0 1 0 0"
            material="paper" contype="0" conaffinity="0" group="1"/>
      <!-- the table, visual only: from 5 cm in front of the torso outwards -->
      <geom name="table" type="box" size="0.15 0.25 0.01" pos="0.025 0 -0.02" material="table"
            contype="0" conaffinity="0" group="1"/>
      <!-- sheet frame: x = torso -y, y = torso +x, z up. Positions are set for a 60 x 60 mm sheet. -->
      <site name="sheet_origin" pos="-0.030 0.030 0" xyaxes="0 -1 0 1 0 0" size="0.001" group="4"/>
      <!-- blue square markers centred on the sheet's corners (6 mm), visual only, 0.05 mm thick -->
      <geom name="marker_bl" type="box" size="0.003 0.003 0.00005" pos="-0.030 0.030 0.00005"
            material="marker" contype="0" conaffinity="0" group="1"/>
      <geom name="marker_br" type="box" size="0.003 0.003 0.00005" pos="-0.030 -0.030 0.00005"
            material="marker" contype="0" conaffinity="0" group="1"/>
      <geom name="marker_tr" type="box" size="0.003 0.003 0.00005" pos="0.030 -0.030 0.00005"
            material="marker" contype="0" conaffinity="0" group="1"/>
      <geom name="marker_tl" type="box" size="0.003 0.003 0.00005" pos="0.030 0.030 0.00005"
            material="marker" contype="0" conaffinity="0" group="1"/>
    </body>

    <!-- NAO head, turned so the whole sheet and its markers are in the bottom camera's view.
         HeadYaw and HeadPitch are fixed in this scene (values inside NAO limits +-2.0857, -0.672..0.5149). -->
    <body name="HeadYaw" pos="0 0 0.1265" axisangle="0 0 1 0.475">
      <body name="HeadPitch" axisangle="0 1 0 0.0">
        <!-- NAO's head (visual only): white shell, grey face and eyes, just behind the cameras -->
        <geom class="visual" type="sphere" size="0.055" pos="-0.012 0 0.055"/>
        <geom class="grey" type="ellipsoid" size="0.01 0.04 0.025" pos="0.038 0 0.062"/>
        <geom class="grey" type="cylinder" size="0.022 0.058" pos="-0.012 0 0.055" euler="1.5708 0 0"/>
        <geom class="visual" type="sphere" size="0.009" pos="0.046 0.022 0.068" rgba="0.15 0.3 0.8 1"/>
        <geom class="visual" type="sphere" size="0.009" pos="0.046 -0.022 0.068" rgba="0.15 0.3 0.8 1"/>
        <body name="CameraBottom" pos="0.05071 0 0.01774" axisangle="0 1 0 0.6929">
          <!-- NAO camera looks along the body's +x; vertical field of view 43.7 deg, 640 x 480 native -->
          <camera name="nao_bottom" xyaxes="0 -1 0 0 0 1" fovy="43.7"/>
        </body>
      </body>
    </body>

    <!-- facing the robot across the table (the sheet appears upside down, as to a person sitting there) -->
    <camera name="overview" pos="0.28 0.09 0.22" xyaxes="0 1 0 -0.864 0 0.504" fovy="32"/>
    <!-- from the front side, framing the whole robot and the board (as the paper's Figure 8 photos) -->
    <camera name="front" pos="0.50 -0.22 0.30" xyaxes="0.5450 0.8384 0 -0.3892 0.2530 0.8858" fovy="45"/>
    <!-- straight down onto the sheet, sheet x to the right and sheet y up: for pictures of the drawing and the
         film's close-up (rendered with the robot's shell, geom group 2, hidden: the pen, group 1, stays) -->
    <camera name="top" pos="0.175 0.09 0.30" xyaxes="0 -1 0 1 0 0" fovy="16"/>
  </worldbody>

  <sensor>
    <!-- pen tip (centre of the 0.75 mm tip sphere) in the sheet frame, metres; z - 0.00075 is the
         tip's height above the board, and ink is laid where that is within the felt tip's gap -->
    <framepos name="pen_tip_sheet" objtype="site" objname="pen_tip" reftype="site" refname="sheet_origin"/>
  </sensor>

  <keyframe>
    <!-- drawing posture: LShoulderRoll 20 deg, LElbowRoll -55 deg; pen settled on the board -->
    <key name="home" qpos="0 0.34906585 0 -0.95993109 -1.57079633 -0.0001" ctrl="0.34906585 -0.95993109"/>
  </keyframe>
</mujoco>
