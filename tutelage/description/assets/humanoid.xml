<!--
  The built-in upper-body humanoid of tutelage: a fixed torso on a pedestal, two
  anthropomorphic 7-DoF arms (shoulder pitch/roll/yaw, elbow, wrist yaw/pitch/roll)
  and a pan/tilt head carrying an RGB-D camera.

  This one file is read by MuJoCo (the simulated robot) and by Pinocchio (the robot's
  own kinematic model), so both always agree. Pinocchio's MJCF reader (pin 4.1) reads
  only the first top-level body, ignores that body's own placement and does not follow
  <include>: keep everything under the single root body "torso", placed at the origin
  of the robot's base frame, one joint per body. Sites on the root body are not read
  by Pinocchio either, so every named frame sits on a moving body.

  Frames named here (see tutelage/description/robot.py):
    l_grasp / r_grasp    grasp frame on each palm: x along the fingers, y the grasp
                         axis (across the palm, parallel to a grasped cylinder's axis),
                         z the palm normal pointing at the grasped object.
    head_camera_optical  camera frame in the optical convention (z forward, x right,
                         y down); the MuJoCo camera "head_camera" has the same origin.

  World frame: z up, x from the robot towards the tutor; the robot's left is +y.
-->
<mujoco model="tutelage_humanoid">
  <compiler angle="radian" autolimits="true"/>

  <worldbody>
    <body name="torso" pos="0 0 0" gravcomp="1">
      <inertial pos="0 0 0.9" mass="12" diaginertia="0.3 0.3 0.1"/>
      <geom name="pedestal" type="cylinder" size="0.11 0.35" pos="0 0 0.35" rgba="0.25 0.25 0.28 1"/>
      <geom name="torso" type="capsule" size="0.13" fromto="0 0 0.78 0 0 1.06" rgba="0.75 0.76 0.80 1"/>

      <!-- head: pan about z, tilt about y (positive tilt looks down) -->
      <body name="head_pan_link" pos="0 0 1.22" gravcomp="1">
        <inertial pos="0 0 0" mass="0.2" diaginertia="2e-4 2e-4 2e-4"/>
        <joint name="head_pan" type="hinge" axis="0 0 1" range="-1.4 1.4" damping="2" armature="0.02"/>
        <body name="head" pos="0 0 0" gravcomp="1">
          <inertial pos="0.02 0 0.08" mass="1.5" diaginertia="6e-3 6e-3 6e-3"/>
          <joint name="head_tilt" type="hinge" axis="0 1 0" range="-0.5 1.2" damping="2" armature="0.02"/>
          <geom name="head" type="sphere" size="0.09" pos="0.01 0 0.08" rgba="0.75 0.76 0.80 1"/>
          <geom name="visor" type="box" size="0.02 0.07 0.025" pos="0.085 0 0.09" rgba="0.1 0.1 0.12 1" contype="0" conaffinity="0"/>
          <camera name="head_camera" pos="0.105 0 0.09" xyaxes="0 -1 0 0 0 1" fovy="80"/>
          <site name="head_camera_optical" pos="0.105 0 0.09" quat="-0.5 0.5 -0.5 0.5" size="0.01"/>
        </body>
      </body>

      <!-- left arm (+y) -->
      <body name="l_shoulder_pitch_link" pos="0 0.23 1.10" gravcomp="1">
        <inertial pos="0 0 0" mass="0.5" diaginertia="5e-4 5e-4 5e-4"/>
        <joint name="l_shoulder_pitch" type="hinge" axis="0 1 0" range="-2.8 1.0" damping="3" armature="0.05"/>
        <geom name="l_shoulder" type="sphere" size="0.055" rgba="0.75 0.76 0.80 1"/>
        <body name="l_shoulder_roll_link" gravcomp="1">
          <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
          <joint name="l_shoulder_roll" type="hinge" axis="1 0 0" range="-0.6 2.6" damping="3" armature="0.05"/>
          <body name="l_upper_arm" gravcomp="1">
            <inertial pos="0 0 -0.15" mass="1.6" diaginertia="0.012 0.012 0.0015"/>
            <joint name="l_shoulder_yaw" type="hinge" axis="0 0 1" range="-2.0 2.0" damping="2" armature="0.03"/>
            <geom name="l_upper_arm" type="capsule" size="0.045" fromto="0 0 -0.04 0 0 -0.26" rgba="0.85 0.86 0.90 1"/>
            <body name="l_elbow_link" pos="0 0 -0.30" gravcomp="1">
              <inertial pos="0 0 0" mass="0.2" diaginertia="2e-4 2e-4 2e-4"/>
              <joint name="l_elbow" type="hinge" axis="0 1 0" range="-2.5 0.0" damping="2" armature="0.03"/>
              <geom name="l_elbow" type="sphere" size="0.045" rgba="0.75 0.76 0.80 1"/>
              <body name="l_forearm" gravcomp="1">
                <inertial pos="0 0 -0.13" mass="1.0" diaginertia="0.006 0.006 0.001"/>
                <joint name="l_wrist_yaw" type="hinge" axis="0 0 1" range="-2.0 2.0" damping="1" armature="0.02"/>
                <geom name="l_forearm" type="capsule" size="0.038" fromto="0 0 -0.05 0 0 -0.24" rgba="0.85 0.86 0.90 1"/>
                <body name="l_wrist_link" pos="0 0 -0.28" gravcomp="1">
                  <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
                  <joint name="l_wrist_pitch" type="hinge" axis="0 1 0" range="-1.3 1.3" damping="1" armature="0.02"/>
                  <body name="l_hand" gravcomp="1">
                    <inertial pos="0 0 -0.07" mass="0.4" diaginertia="6e-4 6e-4 3e-4"/>
                    <joint name="l_wrist_roll" type="hinge" axis="1 0 0" range="-1.0 1.0" damping="1" armature="0.02"/>
                    <geom name="l_palm" type="box" size="0.035 0.012 0.045" pos="0 0 -0.055" rgba="0.30 0.32 0.36 1"/>
                    <geom name="l_fingers" type="box" size="0.033 0.010 0.035" pos="0 -0.004 -0.135" rgba="0.30 0.32 0.36 1"/>
                    <geom name="l_thumb" type="capsule" size="0.011" fromto="0.03 0 -0.04 0.037 0 -0.10" rgba="0.30 0.32 0.36 1" contype="0" conaffinity="0"/>
                    <site name="l_grasp" pos="0 -0.014 -0.095" quat="0.5 0.5 0.5 -0.5" size="0.008"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- right arm (-y), the mirror image of the left one -->
      <body name="r_shoulder_pitch_link" pos="0 -0.23 1.10" gravcomp="1">
        <inertial pos="0 0 0" mass="0.5" diaginertia="5e-4 5e-4 5e-4"/>
        <joint name="r_shoulder_pitch" type="hinge" axis="0 1 0" range="-2.8 1.0" damping="3" armature="0.05"/>
        <geom name="r_shoulder" type="sphere" size="0.055" rgba="0.75 0.76 0.80 1"/>
        <body name="r_shoulder_roll_link" gravcomp="1">
          <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
          <joint name="r_shoulder_roll" type="hinge" axis="1 0 0" range="-2.6 0.6" damping="3" armature="0.05"/>
          <body name="r_upper_arm" gravcomp="1">
            <inertial pos="0 0 -0.15" mass="1.6" diaginertia="0.012 0.012 0.0015"/>
            <joint name="r_shoulder_yaw" type="hinge" axis="0 0 1" range="-2.0 2.0" damping="2" armature="0.03"/>
            <geom name="r_upper_arm" type="capsule" size="0.045" fromto="0 0 -0.04 0 0 -0.26" rgba="0.85 0.86 0.90 1"/>
            <body name="r_elbow_link" pos="0 0 -0.30" gravcomp="1">
              <inertial pos="0 0 0" mass="0.2" diaginertia="2e-4 2e-4 2e-4"/>
              <joint name="r_elbow" type="hinge" axis="0 1 0" range="-2.5 0.0" damping="2" armature="0.03"/>
              <geom name="r_elbow" type="sphere" size="0.045" rgba="0.75 0.76 0.80 1"/>
              <body name="r_forearm" gravcomp="1">
                <inertial pos="0 0 -0.13" mass="1.0" diaginertia="0.006 0.006 0.001"/>
                <joint name="r_wrist_yaw" type="hinge" axis="0 0 1" range="-2.0 2.0" damping="1" armature="0.02"/>
                <geom name="r_forearm" type="capsule" size="0.038" fromto="0 0 -0.05 0 0 -0.24" rgba="0.85 0.86 0.90 1"/>
                <body name="r_wrist_link" pos="0 0 -0.28" gravcomp="1">
                  <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
                  <joint name="r_wrist_pitch" type="hinge" axis="0 1 0" range="-1.3 1.3" damping="1" armature="0.02"/>
                  <body name="r_hand" gravcomp="1">
                    <inertial pos="0 0 -0.07" mass="0.4" diaginertia="6e-4 6e-4 3e-4"/>
                    <joint name="r_wrist_roll" type="hinge" axis="1 0 0" range="-1.0 1.0" damping="1" armature="0.02"/>
                    <geom name="r_palm" type="box" size="0.035 0.012 0.045" pos="0 0 -0.055" rgba="0.30 0.32 0.36 1"/>
                    <geom name="r_fingers" type="box" size="0.033 0.010 0.035" pos="0 0.004 -0.135" rgba="0.30 0.32 0.36 1"/>
                    <geom name="r_thumb" type="capsule" size="0.011" fromto="0.03 0 -0.04 0.037 0 -0.10" rgba="0.30 0.32 0.36 1" contype="0" conaffinity="0"/>
                    <site name="r_grasp" pos="0 0.014 -0.095" quat="-0.5 0.5 -0.5 -0.5" size="0.008"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="torso" body2="head"/>
    <exclude body1="l_shoulder_pitch_link" body2="l_upper_arm"/>
    <exclude body1="r_shoulder_pitch_link" body2="r_upper_arm"/>
    <exclude body1="l_upper_arm" body2="l_forearm"/>
    <exclude body1="r_upper_arm" body2="r_forearm"/>
    <exclude body1="l_forearm" body2="l_hand"/>
    <exclude body1="r_forearm" body2="r_hand"/>
    <exclude body1="torso" body2="l_upper_arm"/>
    <exclude body1="torso" body2="r_upper_arm"/>
  </contact>

  <actuator>
    <position name="head_pan" joint="head_pan" kp="60" kv="4"/>
    <position name="head_tilt" joint="head_tilt" kp="60" kv="4"/>
    <position name="l_shoulder_pitch" joint="l_shoulder_pitch" kp="600" kv="40"/>
    <position name="l_shoulder_roll" joint="l_shoulder_roll" kp="600" kv="40"/>
    <position name="l_shoulder_yaw" joint="l_shoulder_yaw" kp="400" kv="25"/>
    <position name="l_elbow" joint="l_elbow" kp="400" kv="25"/>
    <position name="l_wrist_yaw" joint="l_wrist_yaw" kp="150" kv="8"/>
    <position name="l_wrist_pitch" joint="l_wrist_pitch" kp="150" kv="8"/>
    <position name="l_wrist_roll" joint="l_wrist_roll" kp="150" kv="8"/>
    <position name="r_shoulder_pitch" joint="r_shoulder_pitch" kp="600" kv="40"/>
    <position name="r_shoulder_roll" joint="r_shoulder_roll" kp="600" kv="40"/>
    <position name="r_shoulder_yaw" joint="r_shoulder_yaw" kp="400" kv="25"/>
    <position name="r_elbow" joint="r_elbow" kp="400" kv="25"/>
    <position name="r_wrist_yaw" joint="r_wrist_yaw" kp="150" kv="8"/>
    <position name="r_wrist_pitch" joint="r_wrist_pitch" kp="150" kv="8"/>
    <position name="r_wrist_roll" joint="r_wrist_roll" kp="150" kv="8"/>
  </actuator>
</mujoco>
