<!--
  The simulated human tutor: a standing adult's upper body with human joint ranges.
  Waist (yaw, pitch, roll) at the hips, neck (pitch, yaw), two 7-DoF arms (shoulder
  flexion/abduction/rotation, elbow, forearm rotation, wrist flexion/deviation).

  Like the robot's file, this one file is read by MuJoCo (the tutor's body in the
  world) and by Pinocchio (its kinematic model), so it keeps to one root body at the
  origin of the tutor's own frame, one joint per body and no sites on the root body.
  Tutor frame: x forward (towards the robot once placed in the world), y to the
  tutor's left, z up. Head and hands are skin-coloured (the robot's camera looks for
  skin), the clothes are not.

  Named frames: head_center, l_palm, r_palm (palm centres; the palm faces the hand's
  local -y on the left, +y on the right, fingers along -z), l_shoulder_site and
  r_shoulder_site (where a pointing ray starts). The world attaches this file with
  the name prefix "tutor_" (so "l_palm" is "tutor_l_palm" in the world's model).
-->
<mujoco model="tutelage_tutor">
  <compiler angle="radian" autolimits="true"/>

  <worldbody>
    <body name="base" pos="0 0 0" gravcomp="1">
      <inertial pos="0 0 0.5" mass="30" diaginertia="2 2 0.5"/>
      <geom name="legs" type="capsule" size="0.12" fromto="0 0 0.10 0 0 0.80" rgba="0.18 0.20 0.28 1"/>
      <body name="waist_yaw_link" pos="0 0 0.90" gravcomp="1">
        <inertial pos="0 0 0" mass="0.5" diaginertia="1e-3 1e-3 1e-3"/>
        <joint name="waist_yaw" type="hinge" axis="0 0 1" range="-0.6 0.6" damping="20" armature="0.2"/>
        <body name="waist_pitch_link" gravcomp="1">
          <inertial pos="0 0 0" mass="0.5" diaginertia="1e-3 1e-3 1e-3"/>
          <joint name="waist_pitch" type="hinge" axis="0 1 0" range="-0.2 0.9" damping="20" armature="0.2"/>
          <body name="chest" gravcomp="1">
            <inertial pos="0 0 0.3" mass="20" diaginertia="0.5 0.5 0.2"/>
            <joint name="waist_roll" type="hinge" axis="1 0 0" range="-0.3 0.3" damping="20" armature="0.2"/>
            <geom name="chest" type="capsule" size="0.15" fromto="0 0 0.10 0 0 0.40" rgba="0.30 0.33 0.45 1"/>
            <site name="l_shoulder_site" pos="0 0.19 0.44" size="0.01"/>
            <site name="r_shoulder_site" pos="0 -0.19 0.44" size="0.01"/>

            <body name="neck_pitch_link" pos="0 0 0.52" gravcomp="1">
              <inertial pos="0 0 0" mass="0.3" diaginertia="5e-4 5e-4 5e-4"/>
              <joint name="neck_pitch" type="hinge" axis="0 1 0" range="-0.5 0.8" damping="5" armature="0.05"/>
              <body name="head" gravcomp="1">
                <inertial pos="0 0 0.12" mass="4.5" diaginertia="0.02 0.02 0.02"/>
                <joint name="neck_yaw" type="hinge" axis="0 0 1" range="-1.2 1.2" damping="5" armature="0.05"/>
                <geom name="neck" type="capsule" size="0.05" fromto="0 0 -0.04 0 0 0.05" rgba="0.87 0.68 0.55 1"/>
                <geom name="head" type="sphere" size="0.10" pos="0.01 0 0.14" rgba="0.87 0.68 0.55 1"/>
                <geom name="hair" type="sphere" size="0.095" pos="-0.025 0 0.165" rgba="0.20 0.14 0.10 1" contype="0" conaffinity="0"/>
                <site name="head_center" pos="0.01 0 0.14" size="0.01"/>
              </body>
            </body>

            <!-- left arm (+y of the tutor) -->
            <body name="l_shoulder_pitch_link" pos="0 0.19 0.44" gravcomp="1">
              <inertial pos="0 0 0" mass="0.4" diaginertia="4e-4 4e-4 4e-4"/>
              <joint name="l_shoulder_pitch" type="hinge" axis="0 1 0" range="-3.0 1.0" damping="4" armature="0.05"/>
              <geom name="l_shoulder" type="sphere" size="0.055" rgba="0.30 0.33 0.45 1"/>
              <body name="l_shoulder_roll_link" gravcomp="1">
                <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
                <joint name="l_shoulder_roll" type="hinge" axis="1 0 0" range="-0.5 2.8" damping="4" armature="0.05"/>
                <body name="l_upper_arm" gravcomp="1">
                  <inertial pos="0 0 -0.15" mass="2.0" diaginertia="0.015 0.015 0.002"/>
                  <joint name="l_shoulder_yaw" type="hinge" axis="0 0 1" range="-1.5 1.5" damping="3" armature="0.03"/>
                  <geom name="l_upper_arm" type="capsule" size="0.045" fromto="0 0 -0.04 0 0 -0.29" rgba="0.30 0.33 0.45 1"/>
                  <body name="l_forearm" pos="0 0 -0.32" gravcomp="1">
                    <inertial pos="0 0 -0.13" mass="1.2" diaginertia="0.007 0.007 0.001"/>
                    <joint name="l_elbow" type="hinge" axis="0 1 0" range="-2.6 0.0" damping="3" armature="0.03"/>
                    <geom name="l_forearm" type="capsule" size="0.038" fromto="0 0 -0.02 0 0 -0.26" rgba="0.30 0.33 0.45 1"/>
                    <body name="l_forearm_roll_link" gravcomp="1">
                      <inertial pos="0 0 -0.2" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
                      <joint name="l_forearm_roll" type="hinge" axis="0 0 1" range="-1.6 1.6" damping="1" armature="0.02"/>
                      <body name="l_wrist_link" pos="0 0 -0.28" gravcomp="1">
                        <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
                        <joint name="l_wrist_pitch" type="hinge" axis="0 1 0" range="-1.2 1.2" damping="1" armature="0.02"/>
                        <body name="l_hand" gravcomp="1">
                          <inertial pos="0 0 -0.07" mass="0.4" diaginertia="6e-4 6e-4 3e-4"/>
                          <joint name="l_wrist_roll" type="hinge" axis="1 0 0" range="-0.6 0.6" damping="1" armature="0.02"/>
                          <geom name="l_hand" type="box" size="0.04 0.015 0.075" pos="0 0 -0.075" rgba="0.87 0.68 0.55 1"/>
                          <site name="l_palm" pos="0 -0.015 -0.07" size="0.01"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>

            <!-- right arm (-y of the tutor), the mirror image of the left one -->
            <body name="r_shoulder_pitch_link" pos="0 -0.19 0.44" gravcomp="1">
              <inertial pos="0 0 0" mass="0.4" diaginertia="4e-4 4e-4 4e-4"/>
              <joint name="r_shoulder_pitch" type="hinge" axis="0 1 0" range="-3.0 1.0" damping="4" armature="0.05"/>
              <geom name="r_shoulder" type="sphere" size="0.055" rgba="0.30 0.33 0.45 1"/>
              <body name="r_shoulder_roll_link" gravcomp="1">
                <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
                <joint name="r_shoulder_roll" type="hinge" axis="1 0 0" range="-2.8 0.5" damping="4" armature="0.05"/>
                <body name="r_upper_arm" gravcomp="1">
                  <inertial pos="0 0 -0.15" mass="2.0" diaginertia="0.015 0.015 0.002"/>
                  <joint name="r_shoulder_yaw" type="hinge" axis="0 0 1" range="-1.5 1.5" damping="3" armature="0.03"/>
                  <geom name="r_upper_arm" type="capsule" size="0.045" fromto="0 0 -0.04 0 0 -0.29" rgba="0.30 0.33 0.45 1"/>
                  <body name="r_forearm" pos="0 0 -0.32" gravcomp="1">
                    <inertial pos="0 0 -0.13" mass="1.2" diaginertia="0.007 0.007 0.001"/>
                    <joint name="r_elbow" type="hinge" axis="0 1 0" range="-2.6 0.0" damping="3" armature="0.03"/>
                    <geom name="r_forearm" type="capsule" size="0.038" fromto="0 0 -0.02 0 0 -0.26" rgba="0.30 0.33 0.45 1"/>
                    <body name="r_forearm_roll_link" gravcomp="1">
                      <inertial pos="0 0 -0.2" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
                      <joint name="r_forearm_roll" type="hinge" axis="0 0 1" range="-1.6 1.6" damping="1" armature="0.02"/>
                      <body name="r_wrist_link" pos="0 0 -0.28" gravcomp="1">
                        <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
                        <joint name="r_wrist_pitch" type="hinge" axis="0 1 0" range="-1.2 1.2" damping="1" armature="0.02"/>
                        <body name="r_hand" gravcomp="1">
                          <inertial pos="0 0 -0.07" mass="0.4" diaginertia="6e-4 6e-4 3e-4"/>
                          <joint name="r_wrist_roll" type="hinge" axis="1 0 0" range="-0.6 0.6" damping="1" armature="0.02"/>
                          <geom name="r_hand" type="box" size="0.04 0.015 0.075" pos="0 0 -0.075" rgba="0.87 0.68 0.55 1"/>
                          <site name="r_palm" pos="0 0.015 -0.07" size="0.01"/>
                        </body>
                      </body>
                    </body>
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
    <exclude body1="chest" body2="l_upper_arm"/>
    <exclude body1="chest" body2="r_upper_arm"/>
    <exclude body1="chest" body2="head"/>
    <!-- The chest capsule is deeper than a chest: a forearm reaching across the body in
         front of it slides along a real chest, but would catch on the capsule (the
         tutor's IK knows nothing of self-contact). -->
    <exclude body1="chest" body2="l_forearm"/>
    <exclude body1="chest" body2="r_forearm"/>
    <exclude body1="l_shoulder_pitch_link" body2="l_upper_arm"/>
    <exclude body1="r_shoulder_pitch_link" body2="r_upper_arm"/>
    <exclude body1="l_upper_arm" body2="l_forearm"/>
    <exclude body1="r_upper_arm" body2="r_forearm"/>
    <exclude body1="l_forearm" body2="l_hand"/>
    <exclude body1="r_forearm" body2="r_hand"/>
    <exclude body1="base" body2="chest"/>
  </contact>

  <actuator>
    <position name="waist_yaw" joint="waist_yaw" kp="2000" kv="200"/>
    <position name="waist_pitch" joint="waist_pitch" kp="3000" kv="300"/>
    <position name="waist_roll" joint="waist_roll" kp="2000" kv="200"/>
    <position name="neck_pitch" joint="neck_pitch" kp="200" kv="15"/>
    <position name="neck_yaw" joint="neck_yaw" kp="200" kv="15"/>
    <position name="l_shoulder_pitch" joint="l_shoulder_pitch" kp="2500" kv="120"/>
    <position name="l_shoulder_roll" joint="l_shoulder_roll" kp="2500" kv="120"/>
    <position name="l_shoulder_yaw" joint="l_shoulder_yaw" kp="1600" kv="80"/>
    <position name="l_elbow" joint="l_elbow" kp="1600" kv="80"/>
    <position name="l_forearm_roll" joint="l_forearm_roll" kp="400" kv="15"/>
    <position name="l_wrist_pitch" joint="l_wrist_pitch" kp="400" kv="15"/>
    <position name="l_wrist_roll" joint="l_wrist_roll" kp="400" kv="15"/>
    <position name="r_shoulder_pitch" joint="r_shoulder_pitch" kp="2500" kv="120"/>
    <position name="r_shoulder_roll" joint="r_shoulder_roll" kp="2500" kv="120"/>
    <position name="r_shoulder_yaw" joint="r_shoulder_yaw" kp="1600" kv="80"/>
    <position name="r_elbow" joint="r_elbow" kp="1600" kv="80"/>
    <position name="r_forearm_roll" joint="r_forearm_roll" kp="400" kv="15"/>
    <position name="r_wrist_pitch" joint="r_wrist_pitch" kp="400" kv="15"/>
    <position name="r_wrist_roll" joint="r_wrist_roll" kp="400" kv="15"/>
  </actuator>
</mujoco>
