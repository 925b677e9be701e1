<!--
  Ontogeny's second muscle humanoid: humanoid27.xml's skeleton, masses, joints, contacts and keyframe,
  the legs' muscles on spatial tendons (sites, wrapping cylinders at the knees and ankles) with
  moment arms that change with the angle, the two-joint hamstrings, rectus femoris and
  gastrocnemius among them; the other DoF keep humanoid27_muscles.xml's fixed-tendon pairs.
  Written by hierarchies/muscle_paths.py (python -m ontogeny.muscle_model, option write): edit that,
  not this file; its docstring gives the design and the sources. F_max: OpenSim gait2392
  (Delp et al. 1990) for the legs and trunk, Holzbaur et al. 2005 for the arms, named per muscle.
  ctrl is the excitation in [0, 1]; each actuator is a <general> with MuJoCo's muscle dynamics,
  gain and bias and actearly="true". Wrapping geoms: group 3, massless, no contacts.
-->
<mujoco model="ontogeny_humanoid27_muscles_spatial">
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
      <geom name="hip_r_wrap" type="cylinder" pos="0 -0.09 -0.08" zaxis="0 1 0" size="0.045 0.06" contype="0" conaffinity="0" mass="0" group="3" rgba="0.5 0.5 0.8 0.3"/>
      <site name="hip_front_r" pos="0.08 -0.09 -0.08" size="0.004"/>
      <site name="iliopsoas_r_0" pos="0.02 -0.05 0.06" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="gluteus_maximus_r_0" pos="-0.1 -0.04 0.03" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="gluteus_maximus_r_1" pos="-0.07 -0.11 -0.1" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="gluteus_medius_r_0" pos="-0.01 -0.14 0.07" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="adductors_r_0" pos="0.02 -0.03 -0.12" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="hamstrings_r_0" pos="-0.06 -0.07 -0.12" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="rectus_femoris_r_0" pos="0.05 -0.09 -0.03" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <geom name="hip_l_wrap" type="cylinder" pos="0 0.09 -0.08" zaxis="0 1 0" size="0.045 0.06" contype="0" conaffinity="0" mass="0" group="3" rgba="0.5 0.5 0.8 0.3"/>
      <site name="hip_front_l" pos="0.08 0.09 -0.08" size="0.004"/>
      <site name="iliopsoas_l_0" pos="0.02 0.05 0.06" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="gluteus_maximus_l_0" pos="-0.1 0.04 0.03" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="gluteus_maximus_l_1" pos="-0.07 0.11 -0.1" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="gluteus_medius_l_0" pos="-0.01 0.14 0.07" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="adductors_l_0" pos="0.02 0.03 -0.12" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="hamstrings_l_0" pos="-0.06 0.07 -0.12" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
      <site name="rectus_femoris_l_0" pos="0.05 0.09 -0.03" size="0.006" rgba="0.8 0.3 0.3 0.6"/>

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
        <geom name="knee_r_wrap" type="cylinder" pos="0 0 -0.42" zaxis="0 1 0" size="0.04 0.06" contype="0" conaffinity="0" mass="0" group="3" rgba="0.5 0.5 0.8 0.3"/>
        <site name="knee_front_r" pos="0.06 0 -0.48" size="0.004"/>
        <site name="knee_back_r" pos="-0.08 0 -0.42" size="0.004"/>
        <site name="iliopsoas_r_1" pos="0.01 0.015 -0.07" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="gluteus_maximus_r_2" pos="-0.02 -0.04 -0.14" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="gluteus_medius_r_1" pos="-0.01 -0.07 -0.05" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="adductors_r_1" pos="-0.01 0.02 -0.24" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="hamstrings_r_1" pos="-0.05 0 -0.3" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="rectus_femoris_r_1" pos="0.055 0 -0.34" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="vasti_r_0" pos="0.04 0 -0.18" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="vasti_r_1" pos="0.055 0 -0.34" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="biceps_femoris_sh_r_0" pos="-0.03 -0.02 -0.22" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="gastrocnemius_r_0" pos="-0.03 0 -0.37" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <body name="tibia_r" pos="0 0 -0.42">
          <joint name="knee_r_flexion" axis="0 1 0" range="-0.05 2.4"/>
          <geom name="tibia_r" type="capsule" fromto="0 0 -0.03 0 0 -0.38" size="0.045" mass="3.68653"/>
          <geom name="ankle_r_wrap" type="cylinder" pos="0 0 -0.42" zaxis="0 1 0" size="0.03 0.05" contype="0" conaffinity="0" mass="0" group="3" rgba="0.5 0.5 0.8 0.3"/>
          <site name="ankle_front_r" pos="0.07 0 -0.42" size="0.004"/>
          <site name="hamstrings_r_2" pos="-0.03 0 -0.08" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="rectus_femoris_r_2" pos="0.05 0 -0.07" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="vasti_r_2" pos="0.05 0 -0.07" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="biceps_femoris_sh_r_1" pos="-0.02 -0.03 -0.05" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="gastrocnemius_r_1" pos="-0.04 0 -0.15" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="soleus_r_0" pos="-0.03 0 -0.15" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="dorsiflexors_r_0" pos="0.03 0 -0.12" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <body name="talus_r" pos="0 0 -0.42">
            <joint name="ankle_r_dorsiflexion" axis="0 -1 0" range="-0.7 0.5"/>
            <geom name="talus_r" class="foot" pos="0.04 0 -0.045" size="0.085 0.045 0.025" mass="1.35423"/>
            <site name="gastrocnemius_r_2" pos="-0.05 0 -0.03" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
            <site name="soleus_r_1" pos="-0.05 0 -0.03" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
            <site name="dorsiflexors_r_1" pos="0.045 0 -0.02" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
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
        <geom name="knee_l_wrap" type="cylinder" pos="0 -0 -0.42" zaxis="0 1 0" size="0.04 0.06" contype="0" conaffinity="0" mass="0" group="3" rgba="0.5 0.5 0.8 0.3"/>
        <site name="knee_front_l" pos="0.06 -0 -0.48" size="0.004"/>
        <site name="knee_back_l" pos="-0.08 -0 -0.42" size="0.004"/>
        <site name="iliopsoas_l_1" pos="0.01 -0.015 -0.07" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="gluteus_maximus_l_2" pos="-0.02 0.04 -0.14" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="gluteus_medius_l_1" pos="-0.01 0.07 -0.05" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="adductors_l_1" pos="-0.01 -0.02 -0.24" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="hamstrings_l_1" pos="-0.05 -0 -0.3" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="rectus_femoris_l_1" pos="0.055 -0 -0.34" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="vasti_l_0" pos="0.04 -0 -0.18" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="vasti_l_1" pos="0.055 -0 -0.34" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="biceps_femoris_sh_l_0" pos="-0.03 0.02 -0.22" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <site name="gastrocnemius_l_0" pos="-0.03 -0 -0.37" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
        <body name="tibia_l" pos="0 0 -0.42">
          <joint name="knee_l_flexion" axis="0 1 0" range="-0.05 2.4"/>
          <geom name="tibia_l" type="capsule" fromto="0 0 -0.03 0 0 -0.38" size="0.045" mass="3.68653"/>
          <geom name="ankle_l_wrap" type="cylinder" pos="0 -0 -0.42" zaxis="0 1 0" size="0.03 0.05" contype="0" conaffinity="0" mass="0" group="3" rgba="0.5 0.5 0.8 0.3"/>
          <site name="ankle_front_l" pos="0.07 -0 -0.42" size="0.004"/>
          <site name="hamstrings_l_2" pos="-0.03 -0 -0.08" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="rectus_femoris_l_2" pos="0.05 -0 -0.07" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="vasti_l_2" pos="0.05 -0 -0.07" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="biceps_femoris_sh_l_1" pos="-0.02 0.03 -0.05" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="gastrocnemius_l_1" pos="-0.04 -0 -0.15" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="soleus_l_0" pos="-0.03 -0 -0.15" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <site name="dorsiflexors_l_0" pos="0.03 -0 -0.12" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
          <body name="talus_l" pos="0 0 -0.42">
            <joint name="ankle_l_dorsiflexion" axis="0 -1 0" range="-0.7 0.5"/>
            <geom name="talus_l" class="foot" pos="0.04 0 -0.045" size="0.085 0.045 0.025" mass="1.35423"/>
            <site name="gastrocnemius_l_2" pos="-0.05 -0 -0.03" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
            <site name="soleus_l_1" pos="-0.05 -0 -0.03" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
            <site name="dorsiflexors_l_1" pos="0.045 -0 -0.02" size="0.006" rgba="0.8 0.3 0.3 0.6"/>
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
    <fixed name="hip_r_rotation_pos"><joint joint="hip_r_rotation" coef="-0.03"/></fixed>
    <fixed name="hip_r_rotation_neg"><joint joint="hip_r_rotation" coef="0.03"/></fixed>
    <fixed name="mtp_r_extension_pos"><joint joint="mtp_r_extension" coef="-0.02"/></fixed>
    <fixed name="mtp_r_extension_neg"><joint joint="mtp_r_extension" coef="0.02"/></fixed>
    <fixed name="hip_l_rotation_pos"><joint joint="hip_l_rotation" coef="-0.03"/></fixed>
    <fixed name="hip_l_rotation_neg"><joint joint="hip_l_rotation" coef="0.03"/></fixed>
    <fixed name="mtp_l_extension_pos"><joint joint="mtp_l_extension" coef="-0.02"/></fixed>
    <fixed name="mtp_l_extension_neg"><joint joint="mtp_l_extension" coef="0.02"/></fixed>
    <spatial name="iliopsoas_r" width="0.005"><site site="iliopsoas_r_0"/><geom geom="hip_r_wrap" sidesite="hip_front_r"/><site site="iliopsoas_r_1"/></spatial>
    <spatial name="gluteus_maximus_r" width="0.005"><site site="gluteus_maximus_r_0"/><site site="gluteus_maximus_r_1"/><site site="gluteus_maximus_r_2"/></spatial>
    <spatial name="gluteus_medius_r" width="0.005"><site site="gluteus_medius_r_0"/><site site="gluteus_medius_r_1"/></spatial>
    <spatial name="adductors_r" width="0.005"><site site="adductors_r_0"/><site site="adductors_r_1"/></spatial>
    <spatial name="hamstrings_r" width="0.005"><site site="hamstrings_r_0"/><site site="hamstrings_r_1"/><geom geom="knee_r_wrap" sidesite="knee_back_r"/><site site="hamstrings_r_2"/></spatial>
    <spatial name="rectus_femoris_r" width="0.005"><site site="rectus_femoris_r_0"/><site site="rectus_femoris_r_1"/><geom geom="knee_r_wrap" sidesite="knee_front_r"/><site site="rectus_femoris_r_2"/></spatial>
    <spatial name="vasti_r" width="0.005"><site site="vasti_r_0"/><site site="vasti_r_1"/><geom geom="knee_r_wrap" sidesite="knee_front_r"/><site site="vasti_r_2"/></spatial>
    <spatial name="biceps_femoris_sh_r" width="0.005"><site site="biceps_femoris_sh_r_0"/><geom geom="knee_r_wrap" sidesite="knee_back_r"/><site site="biceps_femoris_sh_r_1"/></spatial>
    <spatial name="gastrocnemius_r" width="0.005"><site site="gastrocnemius_r_0"/><geom geom="knee_r_wrap" sidesite="knee_back_r"/><site site="gastrocnemius_r_1"/><site site="gastrocnemius_r_2"/></spatial>
    <spatial name="soleus_r" width="0.005"><site site="soleus_r_0"/><site site="soleus_r_1"/></spatial>
    <spatial name="dorsiflexors_r" width="0.005"><site site="dorsiflexors_r_0"/><geom geom="ankle_r_wrap" sidesite="ankle_front_r"/><site site="dorsiflexors_r_1"/></spatial>
    <spatial name="iliopsoas_l" width="0.005"><site site="iliopsoas_l_0"/><geom geom="hip_l_wrap" sidesite="hip_front_l"/><site site="iliopsoas_l_1"/></spatial>
    <spatial name="gluteus_maximus_l" width="0.005"><site site="gluteus_maximus_l_0"/><site site="gluteus_maximus_l_1"/><site site="gluteus_maximus_l_2"/></spatial>
    <spatial name="gluteus_medius_l" width="0.005"><site site="gluteus_medius_l_0"/><site site="gluteus_medius_l_1"/></spatial>
    <spatial name="adductors_l" width="0.005"><site site="adductors_l_0"/><site site="adductors_l_1"/></spatial>
    <spatial name="hamstrings_l" width="0.005"><site site="hamstrings_l_0"/><site site="hamstrings_l_1"/><geom geom="knee_l_wrap" sidesite="knee_back_l"/><site site="hamstrings_l_2"/></spatial>
    <spatial name="rectus_femoris_l" width="0.005"><site site="rectus_femoris_l_0"/><site site="rectus_femoris_l_1"/><geom geom="knee_l_wrap" sidesite="knee_front_l"/><site site="rectus_femoris_l_2"/></spatial>
    <spatial name="vasti_l" width="0.005"><site site="vasti_l_0"/><site site="vasti_l_1"/><geom geom="knee_l_wrap" sidesite="knee_front_l"/><site site="vasti_l_2"/></spatial>
    <spatial name="biceps_femoris_sh_l" width="0.005"><site site="biceps_femoris_sh_l_0"/><geom geom="knee_l_wrap" sidesite="knee_back_l"/><site site="biceps_femoris_sh_l_1"/></spatial>
    <spatial name="gastrocnemius_l" width="0.005"><site site="gastrocnemius_l_0"/><geom geom="knee_l_wrap" sidesite="knee_back_l"/><site site="gastrocnemius_l_1"/><site site="gastrocnemius_l_2"/></spatial>
    <spatial name="soleus_l" width="0.005"><site site="soleus_l_0"/><site site="soleus_l_1"/></spatial>
    <spatial name="dorsiflexors_l" width="0.005"><site site="dorsiflexors_l_0"/><geom geom="ankle_l_wrap" sidesite="ankle_front_l"/><site site="dorsiflexors_l_1"/></spatial>
  </tendon>

  <actuator>
    <!-- abdominals (gait2392): intobl_r 900, intobl_l 900, extobl_r 900, extobl_l 900; fixed tendon, r*F_max 288 Nm -->
    <general name="lumbar_flexion_pos" tendon="lumbar_flexion_pos" gainprm="0.75 1.05 3600 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 3600 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.072 0.04"/>
    <!-- erector_spinae (gait2392): ercspn_r 2500, ercspn_l 2500; fixed tendon, r*F_max 250 Nm -->
    <general name="lumbar_flexion_neg" tendon="lumbar_flexion_neg" gainprm="0.75 1.05 5000 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 5000 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.025 0.045"/>
    <!-- side_flexors_a (gait2392): ercspn 2500, intobl 900, extobl 900; fixed tendon, r*F_max 344 Nm -->
    <general name="lumbar_bending_pos" tendon="lumbar_bending_pos" gainprm="0.75 1.05 4300 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 4300 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.04 0.04"/>
    <!-- side_flexors_b (gait2392): ercspn 2500, intobl 900, extobl 900; fixed tendon, r*F_max 344 Nm -->
    <general name="lumbar_bending_neg" tendon="lumbar_bending_neg" gainprm="0.75 1.05 4300 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 4300 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.04 0.04"/>
    <!-- rotators_a (gait2392): intobl 900, extobl (other side) 900; fixed tendon, r*F_max 108 Nm -->
    <general name="lumbar_rotation_pos" tendon="lumbar_rotation_pos" gainprm="0.75 1.05 1800 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1800 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.036 0.036"/>
    <!-- rotators_b (gait2392): intobl 900, extobl (other side) 900; fixed tendon, r*F_max 108 Nm -->
    <general name="lumbar_rotation_neg" tendon="lumbar_rotation_neg" gainprm="0.75 1.05 1800 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1800 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.036 0.036"/>
    <!-- flexors (Holzbaur 2005): DELT1 1142.6, PECM1 364.4, CORB 242.5, BIClong 624.3; fixed tendon, r*F_max 71 Nm -->
    <general name="shoulder_r_flexion_pos" tendon="shoulder_r_flexion_pos" gainprm="0.75 1.05 2373.8 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2373.8 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.09 0.024"/>
    <!-- extensors (Holzbaur 2005): DELT3 259.9, LAT1-3 1059.9, TMAJ 425.4, TRIlong 798.5; fixed tendon, r*F_max 89 Nm -->
    <general name="shoulder_r_flexion_neg" tendon="shoulder_r_flexion_neg" gainprm="0.75 1.05 2543.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2543.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.028 0.105"/>
    <!-- adductors (Holzbaur 2005): PECM2 515.4, PECM3 390.6, LAT1-3 1059.9, TMAJ 425.4; fixed tendon, r*F_max 84 Nm -->
    <general name="shoulder_r_adduction_pos" tendon="shoulder_r_adduction_pos" gainprm="0.75 1.05 2391.3 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2391.3 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.0105 0.098"/>
    <!-- abductors (Holzbaur 2005): DELT2 1142.6, SUPSP 487.8; fixed tendon, r*F_max 49 Nm -->
    <general name="shoulder_r_adduction_neg" tendon="shoulder_r_adduction_neg" gainprm="0.75 1.05 1630.4 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1630.4 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.084 0.009"/>
    <!-- internal_rotators (Holzbaur 2005): SUBSC 1377.8, PECM2 515.4; fixed tendon, r*F_max 38 Nm -->
    <general name="shoulder_r_rotation_pos" tendon="shoulder_r_rotation_pos" gainprm="0.75 1.05 1893.2 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1893.2 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.024 0.024"/>
    <!-- external_rotators (Holzbaur 2005): INFSP 1210.8, TMIN 354.3; fixed tendon, r*F_max 31 Nm -->
    <general name="shoulder_r_rotation_neg" tendon="shoulder_r_rotation_neg" gainprm="0.75 1.05 1565.1 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1565.1 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.024 0.024"/>
    <!-- flexors (Holzbaur 2005): BIClong 624.3, BICshort 435.6, BRA 987.3, BRD 261.3; fixed tendon, r*F_max 81 Nm -->
    <general name="elbow_r_flexion_pos" tendon="elbow_r_flexion_pos" gainprm="0.75 1.05 2308.5 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2308.5 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.091 0.00175"/>
    <!-- extensors (Holzbaur 2005): TRIlong 798.5, TRIlat 624.3, TRImed 624.3; fixed tendon, r*F_max 41 Nm -->
    <general name="elbow_r_flexion_neg" tendon="elbow_r_flexion_neg" gainprm="0.75 1.05 2047.1 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2047.1 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.001 0.052"/>
    <!-- flexors (Holzbaur 2005): FCR 407.9, FCU 479.8; fixed tendon, r*F_max 13 Nm -->
    <general name="wrist_r_flexion_pos" tendon="wrist_r_flexion_pos" gainprm="0.75 1.05 887.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 887.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.018 0.018"/>
    <!-- extensors (Holzbaur 2005): ECRL 337.3, ECRB 252.5, ECU 192.9; fixed tendon, r*F_max 12 Nm -->
    <general name="wrist_r_flexion_neg" tendon="wrist_r_flexion_neg" gainprm="0.75 1.05 782.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 782.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.018 0.018"/>
    <!-- ulnar_deviators (Holzbaur 2005): FCU 479.8, ECU 192.9; fixed tendon, r*F_max 10 Nm -->
    <general name="wrist_r_deviation_pos" tendon="wrist_r_deviation_pos" gainprm="0.75 1.05 672.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 672.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.009 0.006"/>
    <!-- radial_deviators (Holzbaur 2005): FCR 407.9, ECRL 337.3; fixed tendon, r*F_max 11 Nm -->
    <general name="wrist_r_deviation_neg" tendon="wrist_r_deviation_neg" gainprm="0.75 1.05 745.2 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 745.2 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.006 0.009"/>
    <!-- flexors (Holzbaur 2005): DELT1 1142.6, PECM1 364.4, CORB 242.5, BIClong 624.3; fixed tendon, r*F_max 71 Nm -->
    <general name="shoulder_l_flexion_pos" tendon="shoulder_l_flexion_pos" gainprm="0.75 1.05 2373.8 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2373.8 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.09 0.024"/>
    <!-- extensors (Holzbaur 2005): DELT3 259.9, LAT1-3 1059.9, TMAJ 425.4, TRIlong 798.5; fixed tendon, r*F_max 89 Nm -->
    <general name="shoulder_l_flexion_neg" tendon="shoulder_l_flexion_neg" gainprm="0.75 1.05 2543.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2543.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.028 0.105"/>
    <!-- adductors (Holzbaur 2005): PECM2 515.4, PECM3 390.6, LAT1-3 1059.9, TMAJ 425.4; fixed tendon, r*F_max 84 Nm -->
    <general name="shoulder_l_adduction_pos" tendon="shoulder_l_adduction_pos" gainprm="0.75 1.05 2391.3 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2391.3 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.0105 0.098"/>
    <!-- abductors (Holzbaur 2005): DELT2 1142.6, SUPSP 487.8; fixed tendon, r*F_max 49 Nm -->
    <general name="shoulder_l_adduction_neg" tendon="shoulder_l_adduction_neg" gainprm="0.75 1.05 1630.4 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1630.4 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.084 0.009"/>
    <!-- internal_rotators (Holzbaur 2005): SUBSC 1377.8, PECM2 515.4; fixed tendon, r*F_max 38 Nm -->
    <general name="shoulder_l_rotation_pos" tendon="shoulder_l_rotation_pos" gainprm="0.75 1.05 1893.2 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1893.2 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.024 0.024"/>
    <!-- external_rotators (Holzbaur 2005): INFSP 1210.8, TMIN 354.3; fixed tendon, r*F_max 31 Nm -->
    <general name="shoulder_l_rotation_neg" tendon="shoulder_l_rotation_neg" gainprm="0.75 1.05 1565.1 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1565.1 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.024 0.024"/>
    <!-- flexors (Holzbaur 2005): BIClong 624.3, BICshort 435.6, BRA 987.3, BRD 261.3; fixed tendon, r*F_max 81 Nm -->
    <general name="elbow_l_flexion_pos" tendon="elbow_l_flexion_pos" gainprm="0.75 1.05 2308.5 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2308.5 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.091 0.00175"/>
    <!-- extensors (Holzbaur 2005): TRIlong 798.5, TRIlat 624.3, TRImed 624.3; fixed tendon, r*F_max 41 Nm -->
    <general name="elbow_l_flexion_neg" tendon="elbow_l_flexion_neg" gainprm="0.75 1.05 2047.1 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2047.1 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.001 0.052"/>
    <!-- flexors (Holzbaur 2005): FCR 407.9, FCU 479.8; fixed tendon, r*F_max 13 Nm -->
    <general name="wrist_l_flexion_pos" tendon="wrist_l_flexion_pos" gainprm="0.75 1.05 887.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 887.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.018 0.018"/>
    <!-- extensors (Holzbaur 2005): ECRL 337.3, ECRB 252.5, ECU 192.9; fixed tendon, r*F_max 12 Nm -->
    <general name="wrist_l_flexion_neg" tendon="wrist_l_flexion_neg" gainprm="0.75 1.05 782.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 782.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.018 0.018"/>
    <!-- ulnar_deviators (Holzbaur 2005): FCU 479.8, ECU 192.9; fixed tendon, r*F_max 10 Nm -->
    <general name="wrist_l_deviation_pos" tendon="wrist_l_deviation_pos" gainprm="0.75 1.05 672.7 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 672.7 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.009 0.006"/>
    <!-- radial_deviators (Holzbaur 2005): FCR 407.9, ECRL 337.3; fixed tendon, r*F_max 11 Nm -->
    <general name="wrist_l_deviation_neg" tendon="wrist_l_deviation_neg" gainprm="0.75 1.05 745.2 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 745.2 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.006 0.009"/>
    <!-- internal_rotators (gait2392): glut_med1 819, glut_min1 270, tfl 233; fixed tendon, r*F_max 40 Nm -->
    <general name="hip_r_rotation_pos" tendon="hip_r_rotation_pos" gainprm="0.75 1.05 1322 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1322 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.021 0.021"/>
    <!-- external_rotators (gait2392): quad_fem 381, gem 164, peri 444, glut_med3 653, glut_min3 323; fixed tendon, r*F_max 59 Nm -->
    <general name="hip_r_rotation_neg" tendon="hip_r_rotation_neg" gainprm="0.75 1.05 1965 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1965 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.021 0.021"/>
    <!-- extensors (gait2392): ext_dig 512, ext_hal 162; fixed tendon, r*F_max 13 Nm -->
    <general name="mtp_r_extension_pos" tendon="mtp_r_extension_pos" gainprm="0.75 1.05 674 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 674 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.02 0.01"/>
    <!-- flexors (gait2392): flex_dig 310, flex_hal 322; fixed tendon, r*F_max 13 Nm -->
    <general name="mtp_r_extension_neg" tendon="mtp_r_extension_neg" gainprm="0.75 1.05 632 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 632 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.01 0.02"/>
    <!-- internal_rotators (gait2392): glut_med1 819, glut_min1 270, tfl 233; fixed tendon, r*F_max 40 Nm -->
    <general name="hip_l_rotation_pos" tendon="hip_l_rotation_pos" gainprm="0.75 1.05 1322 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1322 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.021 0.021"/>
    <!-- external_rotators (gait2392): quad_fem 381, gem 164, peri 444, glut_med3 653, glut_min3 323; fixed tendon, r*F_max 59 Nm -->
    <general name="hip_l_rotation_neg" tendon="hip_l_rotation_neg" gainprm="0.75 1.05 1965 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1965 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.021 0.021"/>
    <!-- extensors (gait2392): ext_dig 512, ext_hal 162; fixed tendon, r*F_max 13 Nm -->
    <general name="mtp_l_extension_pos" tendon="mtp_l_extension_pos" gainprm="0.75 1.05 674 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 674 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.02 0.01"/>
    <!-- flexors (gait2392): flex_dig 310, flex_hal 322; fixed tendon, r*F_max 13 Nm -->
    <general name="mtp_l_extension_neg" tendon="mtp_l_extension_neg" gainprm="0.75 1.05 632 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 632 200 0.5 1.6 1.5 1.3 1.2" lengthrange="-0.01 0.02"/>
    <!-- iliopsoas, hip flexion (gait2392): iliacus 1073, psoas 1113 -->
    <general name="iliopsoas_r" tendon="iliopsoas_r" gainprm="0.75 1.05 2186 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2186 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.103041 0.257751"/>
    <!-- gluteus maximus, hip extension (gait2392): glut_max1 573, glut_max2 819, glut_max3 552 -->
    <general name="gluteus_maximus_r" tendon="gluteus_maximus_r" gainprm="0.75 1.05 1944 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1944 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.23758 0.372608"/>
    <!-- gluteus medius, hip abduction (gait2392): glut_med1-3 2045, glut_min1-3 878 -->
    <general name="gluteus_medius_r" tendon="gluteus_medius_r" gainprm="0.75 1.05 2923 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2923 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.103338 0.233708"/>
    <!-- adductors, hip adduction (gait2392): add_long 627, add_brev 429, add_mag1-3 1212, pect 266 -->
    <general name="adductors_r" tendon="adductors_r" gainprm="0.75 1.05 2534 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2534 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.178831 0.274845"/>
    <!-- hamstrings, hip extension + knee flexion (gait2392): semimem 1288, semiten 410, bifemlh 896 -->
    <general name="hamstrings_r" tendon="hamstrings_r" gainprm="0.75 1.05 2594 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2594 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.278329 0.579688"/>
    <!-- rectus femoris, hip flexion + knee extension (gait2392): rect_fem 1169 -->
    <general name="rectus_femoris_r" tendon="rectus_femoris_r" gainprm="0.75 1.05 1169 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1169 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.422923 0.658327"/>
    <!-- vasti, knee extension (gait2392): vas_med 1294, vas_int 1365, vas_lat 1871 -->
    <general name="vasti_r" tendon="vasti_r" gainprm="0.75 1.05 4530 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 4530 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.308123 0.408749"/>
    <!-- biceps femoris sh, knee flexion (gait2392): bifemsh 804 -->
    <general name="biceps_femoris_sh_r" tendon="biceps_femoris_sh_r" gainprm="0.75 1.05 804 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 804 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.150356 0.256769"/>
    <!-- gastrocnemius, knee flexion + ankle plantarflexion (gait2392): med_gas 1558, lat_gas 683 -->
    <general name="gastrocnemius_r" tendon="gastrocnemius_r" gainprm="0.75 1.05 2241 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2241 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.358423 0.523519"/>
    <!-- soleus, ankle plantarflexion (gait2392): soleus 3549, tib_post 1588, flex_dig 310, flex_hal 322, per_brev 435, per_long 943 -->
    <general name="soleus_r" tendon="soleus_r" gainprm="0.75 1.05 7147 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 7147 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.262188 0.320299"/>
    <!-- dorsiflexors, ankle dorsiflexion (gait2392): tib_ant 905, ext_dig 512, ext_hal 162, per_tert 180 -->
    <general name="dorsiflexors_r" tendon="dorsiflexors_r" gainprm="0.75 1.05 1759 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1759 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.296592 0.345126"/>
    <!-- iliopsoas, hip flexion (gait2392): iliacus 1073, psoas 1113 -->
    <general name="iliopsoas_l" tendon="iliopsoas_l" gainprm="0.75 1.05 2186 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2186 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.103041 0.257751"/>
    <!-- gluteus maximus, hip extension (gait2392): glut_max1 573, glut_max2 819, glut_max3 552 -->
    <general name="gluteus_maximus_l" tendon="gluteus_maximus_l" gainprm="0.75 1.05 1944 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1944 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.23758 0.372608"/>
    <!-- gluteus medius, hip abduction (gait2392): glut_med1-3 2045, glut_min1-3 878 -->
    <general name="gluteus_medius_l" tendon="gluteus_medius_l" gainprm="0.75 1.05 2923 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2923 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.103338 0.233708"/>
    <!-- adductors, hip adduction (gait2392): add_long 627, add_brev 429, add_mag1-3 1212, pect 266 -->
    <general name="adductors_l" tendon="adductors_l" gainprm="0.75 1.05 2534 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2534 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.178831 0.274845"/>
    <!-- hamstrings, hip extension + knee flexion (gait2392): semimem 1288, semiten 410, bifemlh 896 -->
    <general name="hamstrings_l" tendon="hamstrings_l" gainprm="0.75 1.05 2594 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2594 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.278329 0.579688"/>
    <!-- rectus femoris, hip flexion + knee extension (gait2392): rect_fem 1169 -->
    <general name="rectus_femoris_l" tendon="rectus_femoris_l" gainprm="0.75 1.05 1169 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1169 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.422923 0.658327"/>
    <!-- vasti, knee extension (gait2392): vas_med 1294, vas_int 1365, vas_lat 1871 -->
    <general name="vasti_l" tendon="vasti_l" gainprm="0.75 1.05 4530 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 4530 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.308123 0.408749"/>
    <!-- biceps femoris sh, knee flexion (gait2392): bifemsh 804 -->
    <general name="biceps_femoris_sh_l" tendon="biceps_femoris_sh_l" gainprm="0.75 1.05 804 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 804 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.150356 0.256769"/>
    <!-- gastrocnemius, knee flexion + ankle plantarflexion (gait2392): med_gas 1558, lat_gas 683 -->
    <general name="gastrocnemius_l" tendon="gastrocnemius_l" gainprm="0.75 1.05 2241 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 2241 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.358423 0.523519"/>
    <!-- soleus, ankle plantarflexion (gait2392): soleus 3549, tib_post 1588, flex_dig 310, flex_hal 322, per_brev 435, per_long 943 -->
    <general name="soleus_l" tendon="soleus_l" gainprm="0.75 1.05 7147 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 7147 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.262188 0.320299"/>
    <!-- dorsiflexors, ankle dorsiflexion (gait2392): tib_ant 905, ext_dig 512, ext_hal 162, per_tert 180 -->
    <general name="dorsiflexors_l" tendon="dorsiflexors_l" gainprm="0.75 1.05 1759 200 0.5 1.6 1.5 1.3 1.2" biasprm="0.75 1.05 1759 200 0.5 1.6 1.5 1.3 1.2" lengthrange="0.296592 0.345126"/>
  </actuator>

  <keyframe>
    <!-- upright rest pose, soles 2 cm above the floor as in the thesis (section 5.2.1) -->
    <key name="rest" qpos="0 0 1.01 1 0 0 0  0 0 0  0 0 0 0 0 0  0 0 0 0 0 0  0 0 0 0 0 0  0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
