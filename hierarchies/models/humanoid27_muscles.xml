<!--
  Ontogeny's muscle-actuated humanoid: humanoid27.xml's skeleton, masses, joints and keyframe
  with an antagonist pair of MuJoCo muscles per DoF on fixed tendons (54 muscles).
  Written by hierarchies/muscle_model.py (python -m ontogeny.muscle_model, option write): edit that,
  not this file; its docstring gives the sources of the forces and moment arms.
  Muscle <dof>_pos pulls the angle up (coef -r: it shortens as the angle grows), <dof>_neg
  pulls it down; ctrl is the excitation in [0, 1], MuJoCo integrates the activation.
  Each actuator is a <general> with MuJoCo's muscle dynamics, gain and bias (what <muscle>
  expands to; gainprm = range, F_max, then <muscle>'s defaults) and actearly="true" (the force
  uses the activation after this step's update; <muscle> does not take that attribute).
  No motor default here: <default><motor forcerange> would cap every muscle too.
-->
<mujoco model="ontogeny_humanoid27_muscles">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="Euler"/>

  <default>
    <joint type="hinge" armature="0.05" damping="0" limited="true"/>
    <geom contype="1" conaffinity="1" condim="3" friction="0.5 0.005 0.0001" rgba="0.75 0.62 0.5 1"/>
    <general dyntype="muscle" gaintype="muscle" biastype="muscle" actearly="true"
             dynprm="0.01 0.04 0" ctrlrange="0 1" gainprm="0.75 1.05 -1 200 0.5 1.6 1.5 1.3 1.2"
             biasprm="0.75 1.05 -1 200 0.5 1.6 1.5 1.3 1.2"/>
    <default class="foot">
      <geom type="box" friction="0.8 0.005 0.0001" rgba="0.25 0.25 0.3 1"/>
    </default>
  </default>

  <visual>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6"/>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512" rgb1="0.82 0.84 0.86" rgb2="0.7 0.72 0.75"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.05"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="20 20 0.1" material="grid" friction="0.5 0.005 0.0001"/>

    <body name="pelvis" pos="0 0 1.01">
      <freejoint name="root"/>
      <camera name="side" pos="0 -3.2 0.0" xyaxes="1 0 0 0 0 1" mode="trackcom"/>
      <camera name="front" pos="3.2 0 0.0" xyaxes="0 1 0 0 0 1" mode="trackcom"/>
      <geom name="pelvis" type="capsule" fromto="0 -0.07 0 0 0.07 0" size="0.08" mass="11.7367"/>

      <body name="thorax" pos="0 0 0.10">
        <joint name="lumbar_flexion" axis="0 1 0" range="-0.5 0.9"/>
        <joint name="lumbar_bending" axis="1 0 0" range="-0.5 0.5"/>
        <joint name="lumbar_rotation" axis="0 0 1" range="-0.6 0.6"/>
        <geom name="thorax" type="capsule" fromto="0 0 0.03 0 0 0.40" size="0.13" mass="21.65898"/>
        <geom name="head" type="sphere" pos="0 0 0.61" size="0.10" mass="5.2"/>

        <body name="humerus_r" pos="0 -0.20 0.38">
          <joint name="shoulder_r_flexion" axis="0 -1 0" range="-0.8 3.0"/>
          <joint name="shoulder_r_adduction" axis="1 0 0" range="-2.8 0.3"/>
          <joint name="shoulder_r_rotation" axis="0 0 1" range="-1.2 1.2"/>
          <geom name="humerus_r" type="capsule" fromto="0 0 -0.02 0 0 -0.27" size="0.045" mass="2.03135"/>
          <body name="forearm_r" pos="0 0 -0.29">
            <joint name="elbow_r_flexion" axis="0 -1 0" range="-0.05 2.6"/>
            <geom name="forearm_r" type="capsule" fromto="0 0 -0.02 0 0 -0.24" size="0.035" mass="1.20376"/>
            <body name="hand_r" pos="0 0 -0.26">
              <joint name="wrist_r_flexion" axis="1 0 0" range="-1.2 1.2"/>
              <joint name="wrist_r_deviation" axis="0 1 0" range="-0.4 0.6"/>
              <geom name="hand_r" type="capsule" fromto="0 0 -0.02 0 0 -0.13" size="0.03" mass="0.45141"/>
              <site name="hand_r" pos="0 0 -0.09" size="0.015" rgba="0.9 0.2 0.2 1"/>
            </body>
          </body>
        </body>

        <body name="humerus_l" pos="0 0.20 0.38">
          <joint name="shoulder_l_flexion" axis="0 -1 0" range="-0.8 3.0"/>
          <joint name="shoulder_l_adduction" axis="-1 0 0" range="-2.8 0.3"/>
          <joint name="shoulder_l_rotation" axis="0 0 -1" range="-1.2 1.2"/>
          <geom name="humerus_l" type="capsule" fromto="0 0 -0.02 0 0 -0.27" size="0.045" mass="2.03135"/>
          <body name="forearm_l" pos="0 0 -0.29">
            <joint name="elbow_l_flexion" axis="0 -1 0" range="-0.05 2.6"/>
            <geom name="forearm_l" type="capsule" fromto="0 0 -0.02 0 0 -0.24" size="0.035" mass="1.20376"/>
            <body name="hand_l" pos="0 0 -0.26">
              <joint name="wrist_l_flexion" axis="-1 0 0" range="-1.2 1.2"/>
              <joint name="wrist_l_deviation" axis="0 1 0" range="-0.4 0.6"/>
              <geom name="hand_l" type="capsule" fromto="0 0 -0.02 0 0 -0.13" size="0.03" mass="0.45141"/>
              <site name="hand_l" pos="0 0 -0.09" size="0.015" rgba="0.2 0.2 0.9 1"/>
            </body>
          </body>
        </body>
      </body>

      <body name="femur_r" pos="0 -0.09 -0.08">
        <joint name="hip_r_flexion" axis="0 -1 0" range="-0.5 2.0"/>
        <joint name="hip_r_adduction" axis="1 0 0" range="-0.52 0.35"/>
        <joint name="hip_r_rotation" axis="0 0 1" range="-0.7 0.7"/>
        <geom name="femur_r" type="capsule" fromto="0 0 -0.03 0 0 -0.39" size="0.06" mass="9.32917"/>
        <body name="tibia_r" pos="0 0 -0.42">
          <joint name="knee_r_flexion" axis="0 1 0" range="-0.05 2.4"/>
          <geom name="tibia_r" type="capsule" fromto="0 0 -0.03 0 0 -0.38" size="0.045" mass="3.68653"/>
          <body name="talus_r" pos="0 0 -0.42">
            <joint name="ankle_r_dorsiflexion" axis="0 -1 0" range="-0.7 0.5"/>
            <geom name="talus_r" class="foot" pos="0.04 0 -0.045" size="0.085 0.045 0.025" mass="1.35423"/>
            <site name="foot_r" pos="0.04 0 -0.07" size="0.01"/>
            <body name="toes_r" pos="0.125 0 -0.055">
              <joint name="mtp_r_extension" axis="0 -1 0" range="-0.5 1.0"/>
              <geom name="toes_r" class="foot" pos="0.03 0 0" size="0.03 0.045 0.015" mass="0.22571"/>
            </body>
          </body>
        </body>
      </body>

      <body name="femur_l" pos="0 0.09 -0.08">
        <joint name="hip_l_flexion" axis="0 -1 0" range="-0.5 2.0"/>
        <joint name="hip_l_adduction" axis="-1 0 0" range="-0.52 0.35"/>
        <joint name="hip_l_rotation" axis="0 0 -1" range="-0.7 0.7"/>
        <geom name="femur_l" type="capsule" fromto="0 0 -0.03 0 0 -0.39" size="0.06" mass="9.32917"/>
        <body name="tibia_l" pos="0 0 -0.42">
          <joint name="knee_l_flexion" axis="0 1 0" range="-0.05 2.4"/>
          <geom name="tibia_l" type="capsule" fromto="0 0 -0.03 0 0 -0.38" size="0.045" mass="3.68653"/>
          <body name="talus_l" pos="0 0 -0.42">
            <joint name="ankle_l_dorsiflexion" axis="0 -1 0" range="-0.7 0.5"/>
            <geom name="talus_l" class="foot" pos="0.04 0 -0.045" size="0.085 0.045 0.025" mass="1.35423"/>
            <site name="foot_l" pos="0.04 0 -0.07" size="0.01"/>
            <body name="toes_l" pos="0.125 0 -0.055">
              <joint name="mtp_l_extension" axis="0 -1 0" range="-0.5 1.0"/>
              <geom name="toes_l" class="foot" pos="0.03 0 0" size="0.03 0.045 0.015" mass="0.22571"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="lumbar_flexion_pos"><joint joint="lumbar_flexion" coef="-0.08"/></fixed>
    <fixed name="lumbar_flexion_neg"><joint joint="lumbar_flexion" coef="0.05"/></fixed>
    <fixed name="lumbar_bending_pos"><joint joint="lumbar_bending" coef="-0.08"/></fixed>
    <fixed name="lumbar_bending_neg"><joint joint="lumbar_bending" coef="0.08"/></fixed>
    <fixed name="lumbar_rotation_pos"><joint joint="lumbar_rotation" coef="-0.06"/></fixed>
    <fixed name="lumbar_rotation_neg"><joint joint="lumbar_rotation" coef="0.06"/></fixed>
    <fixed name="shoulder_r_flexion_pos"><joint joint="shoulder_r_flexion" coef="-0.03"/></fixed>
    <fixed name="shoulder_r_flexion_neg"><joint joint="shoulder_r_flexion" coef="0.035"/></fixed>
    <fixed name="shoulder_r_adduction_pos"><joint joint="shoulder_r_adduction" coef="-0.035"/></fixed>
    <fixed name="shoulder_r_adduction_neg"><joint joint="shoulder_r_adduction" coef="0.03"/></fixed>
    <fixed name="shoulder_r_rotation_pos"><joint joint="shoulder_r_rotation" coef="-0.02"/></fixed>
    <fixed name="shoulder_r_rotation_neg"><joint joint="shoulder_r_rotation" coef="0.02"/></fixed>
    <fixed name="elbow_r_flexion_pos"><joint joint="elbow_r_flexion" coef="-0.035"/></fixed>
    <fixed name="elbow_r_flexion_neg"><joint joint="elbow_r_flexion" coef="0.02"/></fixed>
    <fixed name="wrist_r_flexion_pos"><joint joint="wrist_r_flexion" coef="-0.015"/></fixed>
    <fixed name="wrist_r_flexion_neg"><joint joint="wrist_r_flexion" coef="0.015"/></fixed>
    <fixed name="wrist_r_deviation_pos"><joint joint="wrist_r_deviation" coef="-0.015"/></fixed>
    <fixed name="wrist_r_deviation_neg"><joint joint="wrist_r_deviation" coef="0.015"/></fixed>
    <fixed name="shoulder_l_flexion_pos"><joint joint="shoulder_l_flexion" coef="-0.03"/></fixed>
    <fixed name="shoulder_l_flexion_neg"><joint joint="shoulder_l_flexion" coef="0.035"/></fixed>
    <fixed name="shoulder_l_adduction_pos"><joint joint="shoulder_l_adduction" coef="-0.035"/></fixed>
    <fixed name="shoulder_l_adduction_neg"><joint joint="shoulder_l_adduction" coef="0.03"/></fixed>
    <fixed name="shoulder_l_rotation_pos"><joint joint="shoulder_l_rotation" coef="-0.02"/></fixed>
    <fixed name="shoulder_l_rotation_neg"><joint joint="shoulder_l_rotation" coef="0.02"/></fixed>
    <fixed name="elbow_l_flexion_pos"><joint joint="elbow_l_flexion" coef="-0.035"/></fixed>
    <fixed name="elbow_l_flexion_neg"><joint joint="elbow_l_flexion" coef="0.02"/></fixed>
    <fixed name="wrist_l_flexion_pos"><joint joint="wrist_l_flexion" coef="-0.015"/></fixed>
    <fixed name="wrist_l_flexion_neg"><joint joint="wrist_l_flexion" coef="0.015"/></fixed>
    <fixed name="wrist_l_deviation_pos"><joint joint="wrist_l_deviation" coef="-0.015"/></fixed>
    <fixed name="wrist_l_deviation_neg"><joint joint="wrist_l_deviation" coef="0.015"/></fixed>
    <fixed name="hip_r_flexion_pos"><joint joint="hip_r_flexion" coef="-0.045"/></fixed>
    <fixed name="hip_r_flexion_neg"><joint joint="hip_r_flexion" coef="0.05"/></fixed>
    <fixed name="hip_r_adduction_pos"><joint joint="hip_r_adduction" coef="-0.05"/></fixed>
    <fixed name="hip_r_adduction_neg"><joint joint="hip_r_adduction" coef="0.05"/></fixed>
    <fixed name="hip_r_rotation_pos"><joint joint="hip_r_rotation" coef="-0.03"/></fixed>
    <fixed name="hip_r_rotation_neg"><joint joint="hip_r_rotation" coef="0.03"/></fixed>
    <fixed name="knee_r_flexion_pos"><joint joint="knee_r_flexion" coef="-0.03"/></fixed>
    <fixed name="knee_r_flexion_neg"><joint joint="knee_r_flexion" coef="0.04"/></fixed>
    <fixed name="ankle_r_dorsiflexion_pos"><joint joint="ankle_r_dorsiflexion" coef="-0.04"/></fixed>
    <fixed name="ankle_r_dorsiflexion_neg"><joint joint="ankle_r_dorsiflexion" coef="0.05"/></fixed>
    <fixed name="mtp_r_extension_pos"><joint joint="mtp_r_extension" coef="-0.02"/></fixed>
    <fixed name="mtp_r_extension_neg"><joint joint="mtp_r_extension" coef="0.02"/></fixed>
    <fixed name="hip_l_flexion_pos"><joint joint="hip_l_flexion" coef="-0.045"/></fixed>
    <fixed name="hip_l_flexion_neg"><joint joint="hip_l_flexion" coef="0.05"/></fixed>
    <fixed name="hip_l_adduction_pos"><joint joint="hip_l_adduction" coef="-0.05"/></fixed>
    <fixed name="hip_l_adduction_neg"><joint joint="hip_l_adduction" coef="0.05"/></fixed>
    <fixed name="hip_l_rotation_pos"><joint joint="hip_l_rotation" coef="-0.03"/></fixed>
    <fixed name="hip_l_rotation_neg"><joint joint="hip_l_rotation" coef="0.03"/></fixed>
    <fixed name="knee_l_flexion_pos"><joint joint="knee_l_flexion" coef="-0.03"/></fixed>
    <fixed name="knee_l_flexion_neg"><joint joint="knee_l_flexion" coef="0.04"/></fixed>
    <fixed name="ankle_l_dorsiflexion_pos"><joint joint="ankle_l_dorsiflexion" coef="-0.04"/></fixed>
    <fixed name="ankle_l_dorsiflexion_neg"><joint joint="ankle_l_dorsiflexion" coef="0.05"/></fixed>
    <fixed name="mtp_l_extension_pos"><joint joint="mtp_l_extension" coef="-0.02"/></fixed>
    <fixed name="mtp_l_extension_neg"><joint joint="mtp_l_extension" coef="0.02"/></fixed>
  </tendon>

  <actuator>
    <!-- abdominals (gait2392): intobl_r 900, intobl_l 900, extobl_r 900, extobl_l 900; r*F_max 288 Nm -->
    <general name="lumbar_flexion_pos" tendon="lumbar_flexion_pos" gainprm="0.75 1.05 3600 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 3600 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.072 0.04"/>
    <!-- erector_spinae (gait2392): ercspn_r 2500, ercspn_l 2500; r*F_max 250 Nm -->
    <general name="lumbar_flexion_neg" tendon="lumbar_flexion_neg" gainprm="0.75 1.05 5000 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 5000 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.025 0.045"/>
    <!-- side_flexors_a (gait2392): ercspn 2500, intobl 900, extobl 900; r*F_max 344 Nm -->
    <general name="lumbar_bending_pos" tendon="lumbar_bending_pos" gainprm="0.75 1.05 4300 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 4300 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.04 0.04"/>
    <!-- side_flexors_b (gait2392): ercspn 2500, intobl 900, extobl 900; r*F_max 344 Nm -->
    <general name="lumbar_bending_neg" tendon="lumbar_bending_neg" gainprm="0.75 1.05 4300 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 4300 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.04 0.04"/>
    <!-- rotators_a (gait2392): intobl 900, extobl (other side) 900; r*F_max 108 Nm -->
    <general name="lumbar_rotation_pos" tendon="lumbar_rotation_pos" gainprm="0.75 1.05 1800 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1800 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.036 0.036"/>
    <!-- rotators_b (gait2392): intobl 900, extobl (other side) 900; r*F_max 108 Nm -->
    <general name="lumbar_rotation_neg" tendon="lumbar_rotation_neg" gainprm="0.75 1.05 1800 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1800 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.036 0.036"/>
    <!-- flexors (Holzbaur 2005): DELT1 1142.6, PECM1 364.4, CORB 242.5, BIClong 624.3; r*F_max 71 Nm -->
    <general name="shoulder_r_flexion_pos" tendon="shoulder_r_flexion_pos" gainprm="0.75 1.05 2373.8 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2373.8 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.09 0.024"/>
    <!-- extensors (Holzbaur 2005): DELT3 259.9, LAT1-3 1059.9, TMAJ 425.4, TRIlong 798.5; r*F_max 89 Nm -->
    <general name="shoulder_r_flexion_neg" tendon="shoulder_r_flexion_neg" gainprm="0.75 1.05 2543.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2543.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.028 0.105"/>
    <!-- adductors (Holzbaur 2005): PECM2 515.4, PECM3 390.6, LAT1-3 1059.9, TMAJ 425.4; r*F_max 84 Nm -->
    <general name="shoulder_r_adduction_pos" tendon="shoulder_r_adduction_pos" gainprm="0.75 1.05 2391.3 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2391.3 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.0105 0.098"/>
    <!-- abductors (Holzbaur 2005): DELT2 1142.6, SUPSP 487.8; r*F_max 49 Nm -->
    <general name="shoulder_r_adduction_neg" tendon="shoulder_r_adduction_neg" gainprm="0.75 1.05 1630.4 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1630.4 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.084 0.009"/>
    <!-- internal_rotators (Holzbaur 2005): SUBSC 1377.8, PECM2 515.4; r*F_max 38 Nm -->
    <general name="shoulder_r_rotation_pos" tendon="shoulder_r_rotation_pos" gainprm="0.75 1.05 1893.2 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1893.2 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.024 0.024"/>
    <!-- external_rotators (Holzbaur 2005): INFSP 1210.8, TMIN 354.3; r*F_max 31 Nm -->
    <general name="shoulder_r_rotation_neg" tendon="shoulder_r_rotation_neg" gainprm="0.75 1.05 1565.1 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1565.1 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.024 0.024"/>
    <!-- flexors (Holzbaur 2005): BIClong 624.3, BICshort 435.6, BRA 987.3, BRD 261.3; r*F_max 81 Nm -->
    <general name="elbow_r_flexion_pos" tendon="elbow_r_flexion_pos" gainprm="0.75 1.05 2308.5 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2308.5 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.091 0.00175"/>
    <!-- extensors (Holzbaur 2005): TRIlong 798.5, TRIlat 624.3, TRImed 624.3; r*F_max 41 Nm -->
    <general name="elbow_r_flexion_neg" tendon="elbow_r_flexion_neg" gainprm="0.75 1.05 2047.1 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2047.1 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.001 0.052"/>
    <!-- flexors (Holzbaur 2005): FCR 407.9, FCU 479.8; r*F_max 13 Nm -->
    <general name="wrist_r_flexion_pos" tendon="wrist_r_flexion_pos" gainprm="0.75 1.05 887.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 887.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.018 0.018"/>
    <!-- extensors (Holzbaur 2005): ECRL 337.3, ECRB 252.5, ECU 192.9; r*F_max 12 Nm -->
    <general name="wrist_r_flexion_neg" tendon="wrist_r_flexion_neg" gainprm="0.75 1.05 782.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 782.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.018 0.018"/>
    <!-- ulnar_deviators (Holzbaur 2005): FCU 479.8, ECU 192.9; r*F_max 10 Nm -->
    <general name="wrist_r_deviation_pos" tendon="wrist_r_deviation_pos" gainprm="0.75 1.05 672.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 672.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.009 0.006"/>
    <!-- radial_deviators (Holzbaur 2005): FCR 407.9, ECRL 337.3; r*F_max 11 Nm -->
    <general name="wrist_r_deviation_neg" tendon="wrist_r_deviation_neg" gainprm="0.75 1.05 745.2 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 745.2 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.006 0.009"/>
    <!-- flexors (Holzbaur 2005): DELT1 1142.6, PECM1 364.4, CORB 242.5, BIClong 624.3; r*F_max 71 Nm -->
    <general name="shoulder_l_flexion_pos" tendon="shoulder_l_flexion_pos" gainprm="0.75 1.05 2373.8 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2373.8 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.09 0.024"/>
    <!-- extensors (Holzbaur 2005): DELT3 259.9, LAT1-3 1059.9, TMAJ 425.4, TRIlong 798.5; r*F_max 89 Nm -->
    <general name="shoulder_l_flexion_neg" tendon="shoulder_l_flexion_neg" gainprm="0.75 1.05 2543.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2543.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.028 0.105"/>
    <!-- adductors (Holzbaur 2005): PECM2 515.4, PECM3 390.6, LAT1-3 1059.9, TMAJ 425.4; r*F_max 84 Nm -->
    <general name="shoulder_l_adduction_pos" tendon="shoulder_l_adduction_pos" gainprm="0.75 1.05 2391.3 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2391.3 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.0105 0.098"/>
    <!-- abductors (Holzbaur 2005): DELT2 1142.6, SUPSP 487.8; r*F_max 49 Nm -->
    <general name="shoulder_l_adduction_neg" tendon="shoulder_l_adduction_neg" gainprm="0.75 1.05 1630.4 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1630.4 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.084 0.009"/>
    <!-- internal_rotators (Holzbaur 2005): SUBSC 1377.8, PECM2 515.4; r*F_max 38 Nm -->
    <general name="shoulder_l_rotation_pos" tendon="shoulder_l_rotation_pos" gainprm="0.75 1.05 1893.2 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1893.2 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.024 0.024"/>
    <!-- external_rotators (Holzbaur 2005): INFSP 1210.8, TMIN 354.3; r*F_max 31 Nm -->
    <general name="shoulder_l_rotation_neg" tendon="shoulder_l_rotation_neg" gainprm="0.75 1.05 1565.1 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1565.1 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.024 0.024"/>
    <!-- flexors (Holzbaur 2005): BIClong 624.3, BICshort 435.6, BRA 987.3, BRD 261.3; r*F_max 81 Nm -->
    <general name="elbow_l_flexion_pos" tendon="elbow_l_flexion_pos" gainprm="0.75 1.05 2308.5 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2308.5 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.091 0.00175"/>
    <!-- extensors (Holzbaur 2005): TRIlong 798.5, TRIlat 624.3, TRImed 624.3; r*F_max 41 Nm -->
    <general name="elbow_l_flexion_neg" tendon="elbow_l_flexion_neg" gainprm="0.75 1.05 2047.1 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2047.1 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.001 0.052"/>
    <!-- flexors (Holzbaur 2005): FCR 407.9, FCU 479.8; r*F_max 13 Nm -->
    <general name="wrist_l_flexion_pos" tendon="wrist_l_flexion_pos" gainprm="0.75 1.05 887.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 887.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.018 0.018"/>
    <!-- extensors (Holzbaur 2005): ECRL 337.3, ECRB 252.5, ECU 192.9; r*F_max 12 Nm -->
    <general name="wrist_l_flexion_neg" tendon="wrist_l_flexion_neg" gainprm="0.75 1.05 782.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 782.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.018 0.018"/>
    <!-- ulnar_deviators (Holzbaur 2005): FCU 479.8, ECU 192.9; r*F_max 10 Nm -->
    <general name="wrist_l_deviation_pos" tendon="wrist_l_deviation_pos" gainprm="0.75 1.05 672.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 672.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.009 0.006"/>
    <!-- radial_deviators (Holzbaur 2005): FCR 407.9, ECRL 337.3; r*F_max 11 Nm -->
    <general name="wrist_l_deviation_neg" tendon="wrist_l_deviation_neg" gainprm="0.75 1.05 745.2 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 745.2 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.006 0.009"/>
    <!-- flexors (gait2392): iliacus 1073, psoas 1113, rect_fem 1169, sar 156, tfl 233, pect 266; r*F_max 180 Nm -->
    <general name="hip_r_flexion_pos" tendon="hip_r_flexion_pos" gainprm="0.75 1.05 4010 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 4010 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.09 0.0225"/>
    <!-- extensors (gait2392): glut_max1-3 1944, semimem 1288, semiten 410, bifemlh 896, add_mag1-3 1212; r*F_max 288 Nm -->
    <general name="hip_r_flexion_neg" tendon="hip_r_flexion_neg" gainprm="0.75 1.05 5750 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 5750 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.025 0.1"/>
    <!-- adductors (gait2392): add_long 627, add_brev 429, add_mag1-3 1212, grac 162, pect 266; r*F_max 135 Nm -->
    <general name="hip_r_adduction_pos" tendon="hip_r_adduction_pos" gainprm="0.75 1.05 2696 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2696 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.0175 0.026"/>
    <!-- abductors (gait2392): glut_med1-3 2045, glut_min1-3 878, tfl 233, peri 444; r*F_max 180 Nm -->
    <general name="hip_r_adduction_neg" tendon="hip_r_adduction_neg" gainprm="0.75 1.05 3600 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 3600 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.026 0.0175"/>
    <!-- internal_rotators (gait2392): glut_med1 819, glut_min1 270, tfl 233; r*F_max 40 Nm -->
    <general name="hip_r_rotation_pos" tendon="hip_r_rotation_pos" gainprm="0.75 1.05 1322 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1322 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.021 0.021"/>
    <!-- external_rotators (gait2392): quad_fem 381, gem 164, peri 444, glut_med3 653, glut_min3 323; r*F_max 59 Nm -->
    <general name="hip_r_rotation_neg" tendon="hip_r_rotation_neg" gainprm="0.75 1.05 1965 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1965 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.021 0.021"/>
    <!-- flexors (gait2392): semimem 1288, semiten 410, bifemlh 896, bifemsh 804, med_gas 1558, lat_gas 683, grac 162, sar 156; r*F_max 179 Nm -->
    <general name="knee_r_flexion_pos" tendon="knee_r_flexion_pos" gainprm="0.75 1.05 5957 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 5957 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.072 0.0015"/>
    <!-- extensors (gait2392): vas_med 1294, vas_int 1365, vas_lat 1871, rect_fem 1169; r*F_max 228 Nm -->
    <general name="knee_r_flexion_neg" tendon="knee_r_flexion_neg" gainprm="0.75 1.05 5699 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 5699 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.002 0.096"/>
    <!-- dorsiflexors (gait2392): tib_ant 905, ext_dig 512, ext_hal 162, per_tert 180; r*F_max 70 Nm -->
    <general name="ankle_r_dorsiflexion_pos" tendon="ankle_r_dorsiflexion_pos" gainprm="0.75 1.05 1759 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1759 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.02 0.028"/>
    <!-- plantarflexors (gait2392): soleus 3549, med_gas 1558, lat_gas 683, tib_post 1588, flex_dig 310, flex_hal 322, per_brev 435, per_long 943; r*F_max 469 Nm -->
    <general name="ankle_r_dorsiflexion_neg" tendon="ankle_r_dorsiflexion_neg" gainprm="0.75 1.05 9388 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 9388 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.035 0.025"/>
    <!-- extensors (gait2392): ext_dig 512, ext_hal 162; r*F_max 13 Nm -->
    <general name="mtp_r_extension_pos" tendon="mtp_r_extension_pos" gainprm="0.75 1.05 674 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 674 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.02 0.01"/>
    <!-- flexors (gait2392): flex_dig 310, flex_hal 322; r*F_max 13 Nm -->
    <general name="mtp_r_extension_neg" tendon="mtp_r_extension_neg" gainprm="0.75 1.05 632 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 632 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.01 0.02"/>
    <!-- flexors (gait2392): iliacus 1073, psoas 1113, rect_fem 1169, sar 156, tfl 233, pect 266; r*F_max 180 Nm -->
    <general name="hip_l_flexion_pos" tendon="hip_l_flexion_pos" gainprm="0.75 1.05 4010 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 4010 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.09 0.0225"/>
    <!-- extensors (gait2392): glut_max1-3 1944, semimem 1288, semiten 410, bifemlh 896, add_mag1-3 1212; r*F_max 288 Nm -->
    <general name="hip_l_flexion_neg" tendon="hip_l_flexion_neg" gainprm="0.75 1.05 5750 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 5750 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.025 0.1"/>
    <!-- adductors (gait2392): add_long 627, add_brev 429, add_mag1-3 1212, grac 162, pect 266; r*F_max 135 Nm -->
    <general name="hip_l_adduction_pos" tendon="hip_l_adduction_pos" gainprm="0.75 1.05 2696 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2696 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.0175 0.026"/>
    <!-- abductors (gait2392): glut_med1-3 2045, glut_min1-3 878, tfl 233, peri 444; r*F_max 180 Nm -->
    <general name="hip_l_adduction_neg" tendon="hip_l_adduction_neg" gainprm="0.75 1.05 3600 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 3600 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.026 0.0175"/>
    <!-- internal_rotators (gait2392): glut_med1 819, glut_min1 270, tfl 233; r*F_max 40 Nm -->
    <general name="hip_l_rotation_pos" tendon="hip_l_rotation_pos" gainprm="0.75 1.05 1322 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1322 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.021 0.021"/>
    <!-- external_rotators (gait2392): quad_fem 381, gem 164, peri 444, glut_med3 653, glut_min3 323; r*F_max 59 Nm -->
    <general name="hip_l_rotation_neg" tendon="hip_l_rotation_neg" gainprm="0.75 1.05 1965 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1965 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.021 0.021"/>
    <!-- flexors (gait2392): semimem 1288, semiten 410, bifemlh 896, bifemsh 804, med_gas 1558, lat_gas 683, grac 162, sar 156; r*F_max 179 Nm -->
    <general name="knee_l_flexion_pos" tendon="knee_l_flexion_pos" gainprm="0.75 1.05 5957 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 5957 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.072 0.0015"/>
    <!-- extensors (gait2392): vas_med 1294, vas_int 1365, vas_lat 1871, rect_fem 1169; r*F_max 228 Nm -->
    <general name="knee_l_flexion_neg" tendon="knee_l_flexion_neg" gainprm="0.75 1.05 5699 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 5699 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.002 0.096"/>
    <!-- dorsiflexors (gait2392): tib_ant 905, ext_dig 512, ext_hal 162, per_tert 180; r*F_max 70 Nm -->
    <general name="ankle_l_dorsiflexion_pos" tendon="ankle_l_dorsiflexion_pos" gainprm="0.75 1.05 1759 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1759 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.02 0.028"/>
    <!-- plantarflexors (gait2392): soleus 3549, med_gas 1558, lat_gas 683, tib_post 1588, flex_dig 310, flex_hal 322, per_brev 435, per_long 943; r*F_max 469 Nm -->
    <general name="ankle_l_dorsiflexion_neg" tendon="ankle_l_dorsiflexion_neg" gainprm="0.75 1.05 9388 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 9388 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.035 0.025"/>
    <!-- extensors (gait2392): ext_dig 512, ext_hal 162; r*F_max 13 Nm -->
    <general name="mtp_l_extension_pos" tendon="mtp_l_extension_pos" gainprm="0.75 1.05 674 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 674 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.02 0.01"/>
    <!-- flexors (gait2392): flex_dig 310, flex_hal 322; r*F_max 13 Nm -->
    <general name="mtp_l_extension_neg" tendon="mtp_l_extension_neg" gainprm="0.75 1.05 632 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 632 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.01 0.02"/>
  </actuator>

  <keyframe>
    <!-- upright rest pose, soles 2 cm above the floor as in the thesis (section 5.2.1) -->
    <key name="rest" qpos="0 0 1.01 1 0 0 0  0 0 0  0 0 0 0 0 0  0 0 0 0 0 0  0 0 0 0 0 0  0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
