<!--
  NAO H25 V5 left arm holding a pen (robot only; scene.xml adds the board, cameras and lights).
  Geometry, limits, efforts and link masses from the NAO H25 V5 description (nao_description URDF).
  Units: metres, kilograms, seconds, radians, newtons. Frame: the torso frame (x forward, y left, z up).

  Drawing posture (the authors'): LShoulderPitch 0, LElbowYaw 0, LWristYaw -90 deg. These three joints
  are held there by joint equality constraints (the real servos hold them stiffly and the study does not
  involve them), so both roll axes are vertical and the hand moves in the horizontal plane z = 0.100.
  The two roll joints are driven by position actuators with the NAO effort limits; their targets are the
  MLMP-CPG output. The pen hangs vertically below the l_gripper point on a compliant slide with a spring,
  as the real robot lets the pen slide in its grip until it rests on the board.
-->
<mujoco model="nao_left_arm">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="nao">
      <!-- armature: reflected rotor inertia of the geared servos (kg m^2); damping in N m s/rad -->
      <joint damping="0.02" armature="0.002"/>
      <default class="roll">
        <!-- NAO's roll servos are geared ~1:150; a ~1e-6 kg m^2 rotor reflects to ~0.02 kg m^2, several
             times the link inertia, which decouples the two joints' dynamics -->
        <joint armature="0.02"/>
      </default>
      <position forcelimited="true"/>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" density="0" rgba="0.92 0.92 0.95 1"/>
        <!-- NAO's grey parts (joints, chest, hands); visual only like every geom of this class -->
        <default class="grey">
          <geom rgba="0.45 0.46 0.5 1"/>
        </default>
      </default>
      <default class="pen_tip">
        <!-- the only colliding geom of the robot: pen tip vs board (pen-board friction is real) -->
        <geom type="sphere" size="0.00075" contype="1" conaffinity="0" group="3" condim="3"
              friction="0.3 0.005 0.0001" solref="0.01 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="torso" childclass="nao">
      <!-- the NAO's body, for pictures only (group 2, no mass, no contacts): white shell, grey chest and
           pelvis, the right arm hanging at the side -->
      <geom class="visual" type="ellipsoid" size="0.045 0.07 0.075" pos="-0.01 0 0.045"/>
      <geom class="grey" type="ellipsoid" size="0.012 0.045 0.04" pos="0.028 0 0.055"/>
      <geom class="grey" type="box" size="0.04 0.055 0.025" pos="-0.01 0 -0.035"/>
      <geom class="visual" type="ellipsoid" size="0.045 0.06 0.02" pos="-0.01 0 -0.065"/>
      <geom class="grey" type="cylinder" size="0.02 0.02" pos="0 0 0.108"/>
      <geom class="grey" type="sphere" size="0.022" pos="0 -0.098 0.1"/>
      <geom class="visual" size="0.018" fromto="0 -0.105 0.09 0.01 -0.11 0.0"/>
      <geom class="grey" type="sphere" size="0.016" pos="0.01 -0.11 -0.005"/>
      <geom class="visual" size="0.016" fromto="0.01 -0.11 -0.01 0.03 -0.11 -0.07"/>
      <geom class="grey" type="box" size="0.015 0.012 0.02" pos="0.035 -0.11 -0.09"/>
      <body name="LShoulder" pos="0 0.098 0.100">
        <inertial pos="0 0 0" mass="0.09" diaginertia="1.5e-5 1.5e-5 1.5e-5"/>
        <joint name="LShoulderPitch" axis="0 1 0" range="-2.0857 2.0857"/>
        <geom class="grey" type="sphere" size="0.022"/>
        <body name="LBicep">
          <inertial pos="0.05 0 0" mass="0.158" diaginertia="2e-5 1.5e-4 1.5e-4"/>
          <joint name="LShoulderRoll" class="roll" axis="0 0 1" range="-0.3142 1.3265"/>
          <geom class="visual" size="0.018" fromto="0.01 0 0 0.095 0.013 0"/>
          <body name="LElbow" pos="0.105 0.015 0">
            <inertial pos="0.02 0 0" mass="0.065" diaginertia="1e-5 1e-5 1e-5"/>
            <joint name="LElbowYaw" axis="1 0 0" range="-2.0857 2.0857"/>
            <body name="LForeArm">
              <inertial pos="0.025 0 0" mass="0.078" diaginertia="1e-5 3e-5 3e-5"/>
              <joint name="LElbowRoll" class="roll" axis="0 0 1" range="-1.5446 -0.0349"/>
              <geom class="grey" type="sphere" size="0.017"/>
              <geom class="visual" size="0.016" fromto="0.012 0 0 0.055 0 0"/>
              <!-- the wrist frame is written at LWristYaw = -90 deg (ref), the drawing posture -->
              <body name="l_wrist" pos="0.05595 0 0" quat="0.70710678 -0.70710678 0 0">
                <inertial pos="0.035 0 0" mass="0.185" diaginertia="5e-5 1e-4 1e-4"/>
                <joint name="LWristYaw" axis="1 0 0" range="-1.8238 1.8238" ref="-1.57079633"/>
                <geom class="visual" type="box" size="0.03 0.018 0.015" pos="0.03 0 -0.006"/>
                <geom class="grey" type="ellipsoid" size="0.012 0.016 0.014" pos="0.058 0 -0.012"/>
                <site name="l_gripper" pos="0.05775 0 -0.01231" size="0.003" rgba="1 0 0 1" group="4"/>
                <!-- the pen: its frame is world-aligned at the drawing posture (z up) -->
                <body name="pen" pos="0.05775 0 -0.01231" quat="0.70710678 0.70710678 0 0">
                  <inertial pos="0 0 -0.03" mass="0.01" diaginertia="4e-6 4e-6 2e-7"/>
                  <!-- compliant grip: at 0 the tip touches the board; the spring's rest length is
                       3 mm lower, so a settled pen presses with ~0.09 N plus its weight -->
                  <joint name="pen_slide" type="slide" axis="0 0 1" range="-0.006 0.015"
                         stiffness="30" springref="-0.003" damping="0.8" armature="0"/>
                  <!-- the pen's visual geoms are in group 1: close-ups that hide the shell (group 2) keep it -->
                  <geom class="visual" type="cylinder" size="0.0035" fromto="0 0 0.015 0 0 -0.058"
                        rgba="0.1 0.1 0.12 1" group="1"/>
                  <!-- calibration marker (paper 5.3): a red band, the pen's widest part so nothing above
                       hides it from the head camera; its centre is 9 mm above the tip sphere's centre -->
                  <geom name="pen_marker" class="visual" type="cylinder" size="0.004" fromto="0 0 -0.058 0 0 -0.064"
                        rgba="0.85 0.08 0.08 1" group="1"/>
                  <geom class="visual" type="cylinder" size="0.002" fromto="0 0 -0.064 0 0 -0.0695"
                        rgba="0.05 0.05 0.3 1" group="1"/>
                  <geom name="pen_tip" class="pen_tip" pos="0 0 -0.070"/>
                  <site name="pen_tip" pos="0 0 -0.070" size="0.0008" rgba="0 0 1 1" group="4"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <!-- hold the posture joints at their reference angle (qpos0; for LWristYaw the ref, -90 deg):
         MuJoCo's joint equality reads q - q0 = polycoef[0] -->
    <joint name="hold_LShoulderPitch" joint1="LShoulderPitch" polycoef="0 0 0 0 0"/>
    <joint name="hold_LElbowYaw" joint1="LElbowYaw" polycoef="0 0 0 0 0"/>
    <joint name="hold_LWristYaw" joint1="LWristYaw" polycoef="0 0 0 0 0"/>
  </equality>

  <actuator>
    <!-- position servos; ctrl = joint target in rad, forcerange = NAO effort limit in N m.
         Both tuned to the same critically damped response, natural frequency 30 rad/s, for their
         inertia at the drawing posture (armature + link: 0.0276 and 0.022 kg m^2): kp = I w^2,
         kv = 2 I w. Matched servos keep the two joints in step, so a CPG action stays a straight line. -->
    <position name="LShoulderRoll" class="nao" joint="LShoulderRoll" kp="24.8" kv="1.66"
              ctrlrange="-0.3142 1.3265" forcerange="-1.7835 1.7835"/>
    <position name="LElbowRoll" class="nao" joint="LElbowRoll" kp="19.8" kv="1.32"
              ctrlrange="-1.5446 -0.0349" forcerange="-1.532 1.532"/>
  </actuator>

  <sensor>
    <jointpos name="LShoulderRoll" joint="LShoulderRoll"/>
    <jointpos name="LElbowRoll" joint="LElbowRoll"/>
  </sensor>
</mujoco>
