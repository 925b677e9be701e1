<mujoco model="ontogeny_humanoid27">
  <compiler angle="radian" autolimits="true" />
  <option timestep="0.002" integrator="Euler" />

  <default>
    <joint type="hinge" armature="0.05" damping="0" limited="true" />
    <geom contype="1" conaffinity="1" condim="3" friction="0.5 0.005 0.0001" rgba="0.75 0.62 0.5 1" />
    <motor gear="1" ctrlrange="-200 200" forcerange="-200 200" />
    <default class="foot">
      <geom type="box" friction="0.8 0.005 0.0001" rgba="0.25 0.25 0.3 1" />
    </default>
  </default>

  <visual>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6" />
    <global offwidth="1280" offheight="720" />
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512" rgb1="0.82 0.84 0.86" rgb2="0.7 0.72 0.75" />
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.05" />
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" />
    <geom name="floor" type="plane" size="20 20 0.1" material="grid" friction="1.2 0.005 0.0001" />

    <body name="pelvis" pos="0 0 1.01">
      <freejoint name="root" />
      <camera name="side" pos="0 -3.2 0.0" xyaxes="1 0 0 0 0 1" mode="trackcom" />
      <camera name="front" pos="3.2 0 0.0" xyaxes="0 1 0 0 0 1" mode="trackcom" />
      <geom name="pelvis" type="capsule" fromto="0 -0.07 0 0 0.07 0" size="0.08" mass="11.7367" friction="1.2 0.005 0.0001" />

      <body name="thorax" pos="0 0 0.10">
        <joint name="lumbar_flexion" axis="0 1 0" range="-0.5 0.9" />
        <joint name="lumbar_bending" axis="1 0 0" range="-0.5 0.5" />
        <joint name="lumbar_rotation" axis="0 0 1" range="-0.6 0.6" />
        <geom name="thorax" type="capsule" fromto="0 0 0.03 0 0 0.40" size="0.13" mass="21.65898" friction="1.2 0.005 0.0001" />
        <geom name="head" type="sphere" pos="0 0 0.61" size="0.10" mass="5.2" friction="1.2 0.005 0.0001" />

        <body name="humerus_r" pos="0 -0.20 0.38">
          <joint name="shoulder_r_flexion" axis="0 -1 0" range="-0.8 3.0" />
          <joint name="shoulder_r_adduction" axis="1 0 0" range="-2.8 0.3" />
          <joint name="shoulder_r_rotation" axis="0 0 1" range="-1.2 1.2" />
          <geom name="humerus_r" type="capsule" fromto="0 0 -0.02 0 0 -0.27" size="0.045" mass="2.03135" friction="1.2 0.005 0.0001" />
          <body name="forearm_r" pos="0 0 -0.29">
            <joint name="elbow_r_flexion" axis="0 -1 0" range="-0.05 2.6" />
            <geom name="forearm_r" type="capsule" fromto="0 0 -0.02 0 0 -0.24" size="0.035" mass="1.20376" friction="1.2 0.005 0.0001" />
            <body name="hand_r" pos="0 0 -0.26">
              <joint name="wrist_r_flexion" axis="1 0 0" range="-1.2 1.2" />
              <joint name="wrist_r_deviation" axis="0 1 0" range="-0.4 0.6" />
              <geom name="hand_r" type="capsule" fromto="0 0 -0.02 0 0 -0.13" size="0.03" mass="0.45141" friction="1.2 0.005 0.0001" />
              <site name="hand_r" pos="0 0 -0.09" size="0.015" rgba="0.9 0.2 0.2 1" />
            </body>
          </body>
        </body>

        <body name="humerus_l" pos="0 0.20 0.38">
          <joint name="shoulder_l_flexion" axis="0 -1 0" range="-0.8 3.0" />
          <joint name="shoulder_l_adduction" axis="-1 0 0" range="-2.8 0.3" />
          <joint name="shoulder_l_rotation" axis="0 0 -1" range="-1.2 1.2" />
          <geom name="humerus_l" type="capsule" fromto="0 0 -0.02 0 0 -0.27" size="0.045" mass="2.03135" friction="1.2 0.005 0.0001" />
          <body name="forearm_l" pos="0 0 -0.29">
            <joint name="elbow_l_flexion" axis="0 -1 0" range="-0.05 2.6" />
            <geom name="forearm_l" type="capsule" fromto="0 0 -0.02 0 0 -0.24" size="0.035" mass="1.20376" friction="1.2 0.005 0.0001" />
            <body name="hand_l" pos="0 0 -0.26">
              <joint name="wrist_l_flexion" axis="-1 0 0" range="-1.2 1.2" />
              <joint name="wrist_l_deviation" axis="0 1 0" range="-0.4 0.6" />
              <geom name="hand_l" type="capsule" fromto="0 0 -0.02 0 0 -0.13" size="0.03" mass="0.45141" friction="1.2 0.005 0.0001" />
              <site name="hand_l" pos="0 0 -0.09" size="0.015" rgba="0.2 0.2 0.9 1" />
            </body>
          </body>
        </body>
      </body>

      <body name="femur_r" pos="0 -0.09 -0.08">
        <joint name="hip_r_flexion" axis="0 -1 0" range="-0.5 2.0" />
        <joint name="hip_r_adduction" axis="1 0 0" range="-0.52 0.35" />
        <joint name="hip_r_rotation" axis="0 0 1" range="-0.7 0.7" />
        <geom name="femur_r" type="capsule" fromto="0 0 -0.03 0 0 -0.39" size="0.06" mass="9.32917" friction="1.2 0.005 0.0001" />
        <body name="tibia_r" pos="0 0 -0.42">
          <joint name="knee_r_flexion" axis="0 1 0" range="-0.05 2.4" />
          <geom name="tibia_r" type="capsule" fromto="0 0 -0.03 0 0 -0.38" size="0.045" mass="3.68653" friction="1.2 0.005 0.0001" />
          <body name="talus_r" pos="0 0 -0.42">
            <joint name="ankle_r_dorsiflexion" axis="0 -1 0" range="-0.7 0.5" />
            <geom name="talus_r" class="foot" pos="0.04 0 -0.045" size="0.085 0.045 0.025" mass="1.35423" friction="1.2 0.005 0.0001" />
            <site name="foot_r" pos="0.04 0 -0.07" size="0.01" />
            <body name="toes_r" pos="0.125 0 -0.055">
              <joint name="mtp_r_extension" axis="0 -1 0" range="-0.5 1.0" />
              <geom name="toes_r" class="foot" pos="0.03 0 0" size="0.03 0.045 0.015" mass="0.22571" friction="1.2 0.005 0.0001" />
            </body>
          </body>
        </body>
      </body>

      <body name="femur_l" pos="0 0.09 -0.08">
        <joint name="hip_l_flexion" axis="0 -1 0" range="-0.5 2.0" />
        <joint name="hip_l_adduction" axis="-1 0 0" range="-0.52 0.35" />
        <joint name="hip_l_rotation" axis="0 0 -1" range="-0.7 0.7" />
        <geom name="femur_l" type="capsule" fromto="0 0 -0.03 0 0 -0.39" size="0.06" mass="9.32917" friction="1.2 0.005 0.0001" />
        <body name="tibia_l" pos="0 0 -0.42">
          <joint name="knee_l_flexion" axis="0 1 0" range="-0.05 2.4" />
          <geom name="tibia_l" type="capsule" fromto="0 0 -0.03 0 0 -0.38" size="0.045" mass="3.68653" friction="1.2 0.005 0.0001" />
          <body name="talus_l" pos="0 0 -0.42">
            <joint name="ankle_l_dorsiflexion" axis="0 -1 0" range="-0.7 0.5" />
            <geom name="talus_l" class="foot" pos="0.04 0 -0.045" size="0.085 0.045 0.025" mass="1.35423" friction="1.2 0.005 0.0001" />
            <site name="foot_l" pos="0.04 0 -0.07" size="0.01" />
            <body name="toes_l" pos="0.125 0 -0.055">
              <joint name="mtp_l_extension" axis="0 -1 0" range="-0.5 1.0" />
              <geom name="toes_l" class="foot" pos="0.03 0 0" size="0.03 0.045 0.015" mass="0.22571" friction="1.2 0.005 0.0001" />
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="lumbar_flexion" joint="lumbar_flexion" />
    <motor name="lumbar_bending" joint="lumbar_bending" />
    <motor name="lumbar_rotation" joint="lumbar_rotation" />
    <motor name="shoulder_r_flexion" joint="shoulder_r_flexion" />
    <motor name="shoulder_r_adduction" joint="shoulder_r_adduction" />
    <motor name="shoulder_r_rotation" joint="shoulder_r_rotation" />
    <motor name="elbow_r_flexion" joint="elbow_r_flexion" />
    <motor name="wrist_r_flexion" joint="wrist_r_flexion" />
    <motor name="wrist_r_deviation" joint="wrist_r_deviation" />
    <motor name="shoulder_l_flexion" joint="shoulder_l_flexion" />
    <motor name="shoulder_l_adduction" joint="shoulder_l_adduction" />
    <motor name="shoulder_l_rotation" joint="shoulder_l_rotation" />
    <motor name="elbow_l_flexion" joint="elbow_l_flexion" />
    <motor name="wrist_l_flexion" joint="wrist_l_flexion" />
    <motor name="wrist_l_deviation" joint="wrist_l_deviation" />
    <motor name="hip_r_flexion" joint="hip_r_flexion" />
    <motor name="hip_r_adduction" joint="hip_r_adduction" />
    <motor name="hip_r_rotation" joint="hip_r_rotation" />
    <motor name="knee_r_flexion" joint="knee_r_flexion" />
    <motor name="ankle_r_dorsiflexion" joint="ankle_r_dorsiflexion" />
    <motor name="mtp_r_extension" joint="mtp_r_extension" />
    <motor name="hip_l_flexion" joint="hip_l_flexion" />
    <motor name="hip_l_adduction" joint="hip_l_adduction" />
    <motor name="hip_l_rotation" joint="hip_l_rotation" />
    <motor name="knee_l_flexion" joint="knee_l_flexion" />
    <motor name="ankle_l_dorsiflexion" joint="ankle_l_dorsiflexion" />
    <motor name="mtp_l_extension" joint="mtp_l_extension" />
  </actuator>

  <keyframe>
    
    <key name="rest" qpos="0 0 1.01 1 0 0 0  0 0 0  0 0 0 0 0 0  0 0 0 0 0 0  0 0 0 0 0 0  0 0 0 0 0 0" />
  </keyframe>
</mujoco>