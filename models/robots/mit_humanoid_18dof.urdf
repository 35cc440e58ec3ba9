<?xml version="1.0" encoding="utf-8"?>
<!--
  MIT Humanoid, public 4-DoF-arm variant: 5-DoF legs, arms with shoulder pitch, ab/ad, yaw and
  elbow (18 revolute joints), ~24.9 kg.

  Figures are taken from these public descriptions of the MIT Humanoid (the file itself is written anew):
    D  hojae-io/ModelBasedFootstepPlanning-IROS2024 @ 1a9f99ef, humanoid_fixed_arms_sf_update.urdf
       ("April 2023, values from Robot-Software"): masses, inertias, joint frames, axes, leg position limits.
       MIT License, Copyright (c) 2024 Ho Jae Lee.
    C  mit-biomimetics/URDF-Parser @ 2b020ae4, examples/mit_humanoid.urdf: shoulder_2 inertia (D's repeats its
       upper_arm's). MIT License, Copyright (c) 2024 MatthewChignoli.
    A  mit-biomimetics/pkGym @ f221dbef, humanoid_F_ht.urdf and meshes_v3: toe/heel positions, shoulder pitch/yaw limits
       and upper shoulder ab/ad limit (3 rad), visual box sizes (mesh extents).
       BSD-3-Clause, Copyright (c) 2021, ETH Zurich, Nikita Rudin; Copyright (c) 2021, NVIDIA CORPORATION & AFFILIATES.
  Effort and velocity limits: the paper's Table I. Every figure's source and every departure: docs/robot-model.md.

  Conventions: root link "torso" is the floating base (no world link, no free joint: the loader adds it).
  q = 0 is the neutral pose: legs straight down (the canted hip frames, yaw -10 deg, ab/ad +25 deg, pitch -15 deg,
  cancel), arms hanging straight down beside the torso. D's arms-down pose is shoulder_pitch = 0.524,
  elbow = -1.57 in these coordinates. Elbow flexion (forearm forward) is negative about +y, like D.
  Mirrored axes (D): positive hip/shoulder ab/ad moves the limb outward on both sides; right inertias are the exact
  y-mirror of the left ones (D's right side flips ixz instead of iyz).
  Contact points (zero-mass fixed links): right_toe, right_heel, left_toe, left_heel on the sole (0.04 m below the
  ankle axis), and collision points named *_contact.

  MIT License text (C and D):
Permission is hereby granted, free of charge, to any person obtaining a copy
of this software and associated documentation files (the "Software"), to deal
in the Software without restriction, including without limitation the rights
to use, copy, modify, merge, publish, distribute, sublicense, and/or sell
copies of the Software, and to permit persons to whom the Software is
furnished to do so, subject to the following conditions:

The above copyright notice and this permission notice shall be included in all
copies or substantial portions of the Software.

THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND, EXPRESS OR
IMPLIED, INCLUDING BUT NOT LIMITED TO THE WARRANTIES OF MERCHANTABILITY,
FITNESS FOR A PARTICULAR PURPOSE AND NONINFRINGEMENT. IN NO EVENT SHALL THE
AUTHORS OR COPYRIGHT HOLDERS BE LIABLE FOR ANY CLAIM, DAMAGES OR OTHER
LIABILITY, WHETHER IN AN ACTION OF CONTRACT, TORT OR OTHERWISE, ARISING FROM,
OUT OF OR IN CONNECTION WITH THE SOFTWARE OR THE USE OR OTHER DEALINGS IN THE
SOFTWARE.

  BSD-3-Clause text (A):
Copyright (c) 2021, ETH Zurich, Nikita Rudin
Copyright (c) 2021, NVIDIA CORPORATION & AFFILIATES
All rights reserved.

Redistribution and use in source and binary forms, with or without modification,
are permitted provided that the following conditions are met:

1. Redistributions of source code must retain the above copyright notice,
   this list of conditions and the following disclaimer.

2. Redistributions in binary form must reproduce the above copyright notice,
   this list of conditions and the following disclaimer in the documentation
   and/or other materials provided with the distribution.

3. Neither the name of the copyright holder nor the names of its contributors
   may be used to endorse or promote products derived from this software without
   specific prior written permission.

THIS SOFTWARE IS PROVIDED BY THE COPYRIGHT HOLDERS AND CONTRIBUTORS "AS IS" AND
ANY EXPRESS OR IMPLIED WARRANTIES, INCLUDING, BUT NOT LIMITED TO, THE IMPLIED
WARRANTIES OF MERCHANTABILITY AND FITNESS FOR A PARTICULAR PURPOSE ARE
DISCLAIMED. IN NO EVENT SHALL THE COPYRIGHT HOLDER OR CONTRIBUTORS BE LIABLE FOR
ANY DIRECT, INDIRECT, INCIDENTAL, SPECIAL, EXEMPLARY, OR CONSEQUENTIAL DAMAGES
(INCLUDING, BUT NOT LIMITED TO, PROCUREMENT OF SUBSTITUTE GOODS OR SERVICES;
LOSS OF USE, DATA, OR PROFITS; OR BUSINESS INTERRUPTION) HOWEVER CAUSED AND
ON ANY THEORY OF LIABILITY, WHETHER IN CONTRACT, STRICT LIABILITY, OR TORT
(INCLUDING NEGLIGENCE OR OTHERWISE) ARISING IN ANY WAY OUT OF THE USE OF THIS
SOFTWARE, EVEN IF ADVISED OF THE POSSIBILITY OF SUCH DAMAGE.
-->
<robot name="mit_humanoid_18dof">
  <material name="shell"><color rgba="0.75 0.75 0.75 1"/></material>
  <material name="motor"><color rgba="0.15 0.15 0.15 1"/></material>
  <material name="foot"><color rgba="0.64 0.12 0.75 1"/></material>
  <material name="contact"><color rgba="0.9 0.1 0.1 1"/></material>

  <!-- TORSO (floating base; the loader adds the 6-DoF free joint) -->
  <link name="torso">
    <inertial>
      <origin xyz="0.009896 0.004771 0.100522" rpy="0 0 0"/>
      <mass value="8.52"/>
      <inertia ixx="0.172699" ixy="0.001419" ixz="0.004023" iyy="0.105949" iyz="-0.001672" izz="0.091906"/>
    </inertial>
    <visual>
      <origin xyz="0.01345 -0.0001 0.11555" rpy="0 0 0"/>
      <geometry><box size="0.1616 0.3524 0.3636"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <link name="head_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="head_contact_joint" type="fixed">
    <origin xyz="0.0135 0 0.2974" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="head_contact"/>
  </joint>
  <link name="torso_front_left_top_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="torso_front_left_top_contact_joint" type="fixed">
    <origin xyz="0.095 0.176 0.298" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="torso_front_left_top_contact"/>
  </joint>
  <link name="torso_front_left_bottom_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="torso_front_left_bottom_contact_joint" type="fixed">
    <origin xyz="0.095 0.176 -0.067" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="torso_front_left_bottom_contact"/>
  </joint>
  <link name="torso_front_right_top_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="torso_front_right_top_contact_joint" type="fixed">
    <origin xyz="0.095 -0.176 0.298" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="torso_front_right_top_contact"/>
  </joint>
  <link name="torso_front_right_bottom_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="torso_front_right_bottom_contact_joint" type="fixed">
    <origin xyz="0.095 -0.176 -0.067" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="torso_front_right_bottom_contact"/>
  </joint>
  <link name="torso_back_left_top_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="torso_back_left_top_contact_joint" type="fixed">
    <origin xyz="-0.068 0.176 0.298" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="torso_back_left_top_contact"/>
  </joint>
  <link name="torso_back_left_bottom_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="torso_back_left_bottom_contact_joint" type="fixed">
    <origin xyz="-0.068 0.176 -0.067" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="torso_back_left_bottom_contact"/>
  </joint>
  <link name="torso_back_right_top_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="torso_back_right_top_contact_joint" type="fixed">
    <origin xyz="-0.068 -0.176 0.298" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="torso_back_right_top_contact"/>
  </joint>
  <link name="torso_back_right_bottom_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="torso_back_right_bottom_contact_joint" type="fixed">
    <origin xyz="-0.068 -0.176 -0.067" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="torso_back_right_bottom_contact"/>
  </joint>

  <!-- RIGHT LEG -->
  <link name="right_hip_yaw">
    <inertial>
      <origin xyz="-0.064842 0.000036 -0.06309" rpy="0 0 0"/>
      <mass value="0.84563"/>
      <inertia ixx="0.0015373" ixy="-0.0000011" ixz="0.0005578" iyy="0.0014252" iyz="-0.0000024" izz="0.0012028"/>
    </inertial>
    <visual>
      <origin xyz="-0.04345 0.0001 -0.0588" rpy="0 0 0"/>
      <geometry><box size="0.1479 0.101 0.125"/></geometry>
      <material name="motor"/>
    </visual>
  </link>
  <joint name="right_hip_yaw" type="revolute">
    <origin xyz="-0.00565 -0.082 -0.05735" rpy="0 -0.174533 0"/>
    <parent link="torso"/>
    <child link="right_hip_yaw"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="33.6" velocity="55"/>
  </joint>
  <link name="right_hip_abad">
    <inertial>
      <origin xyz="0.067232 0.013018 0.0001831" rpy="0 0 0"/>
      <mass value="1.208683"/>
      <inertia ixx="0.0017535" ixy="-0.0000063" ixz="-0.00008" iyy="0.003338" iyz="0.000013" izz="0.0019927"/>
    </inertial>
    <visual>
      <origin xyz="0.067 0.0166 0.00005" rpy="0 0 0"/>
      <geometry><box size="0.134 0.0878 0.1261"/></geometry>
      <material name="motor"/>
    </visual>
  </link>
  <joint name="right_hip_abad" type="revolute">
    <origin xyz="-0.06435 0 -0.07499" rpy="0 0.436332 0"/>
    <parent link="right_hip_yaw"/>
    <child link="right_hip_abad"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="33.6" velocity="55"/>
  </joint>
  <link name="right_upper_leg">
    <inertial>
      <origin xyz="0.0132054 -0.0269864 -0.096021" rpy="0 0 0"/>
      <mass value="2.64093"/>
      <inertia ixx="0.0243761" ixy="-0.0000996" ixz="0.0006548" iyy="0.0259015" iyz="-0.0026713" izz="0.0038929"/>
    </inertial>
    <visual>
      <origin xyz="0.01278 -0.0232 -0.1272" rpy="0 0 0"/>
      <geometry><box size="0.1261 0.123 0.346"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="right_hip_pitch" type="revolute">
    <origin xyz="0.071 0.0018375 0" rpy="0 -0.261799 0"/>
    <parent link="right_hip_abad"/>
    <child link="right_upper_leg"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="68" velocity="45"/>
  </joint>
  <link name="right_lower_leg">
    <inertial>
      <origin xyz="0.00528 -0.0014762 -0.13201" rpy="0 0 0"/>
      <mass value="0.3543355"/>
      <inertia ixx="0.003051" ixy="0" ixz="0.0000873" iyy="0.003033" iyz="-0.0000393" izz="0.0002529"/>
    </inertial>
    <visual>
      <origin xyz="0.00525 0 -0.1382" rpy="0 0 0"/>
      <geometry><box size="0.0717 0.068 0.3268"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="right_knee" type="revolute">
    <origin xyz="0 0 -0.2666" rpy="0 0 0"/>
    <parent link="right_upper_leg"/>
    <child link="right_lower_leg"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="136" velocity="22.5"/>
  </joint>
  <link name="right_foot">
    <inertial>
      <origin xyz="0.022623 0 -0.012826" rpy="0 0 0"/>
      <mass value="0.280951"/>
      <inertia ixx="0.0000842" ixy="0" ixz="-0.0000488" iyy="0.0007959" iyz="0" izz="0.0007681"/>
    </inertial>
    <visual>
      <origin xyz="0.0274 0 -0.00885" rpy="0 0 0"/>
      <geometry><box size="0.1954 0.04 0.0675"/></geometry>
      <material name="foot"/>
    </visual>
  </link>
  <joint name="right_ankle" type="revolute">
    <origin xyz="0 0 -0.2785" rpy="0 0 0"/>
    <parent link="right_lower_leg"/>
    <child link="right_foot"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="52.2" velocity="35"/>
  </joint>
  <link name="right_toe">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="right_toe_joint" type="fixed">
    <origin xyz="0.085 0 -0.04" rpy="0 0 0"/>
    <parent link="right_foot"/>
    <child link="right_toe"/>
  </joint>
  <link name="right_heel">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="right_heel_joint" type="fixed">
    <origin xyz="-0.05 0 -0.04" rpy="0 0 0"/>
    <parent link="right_foot"/>
    <child link="right_heel"/>
  </joint>
  <link name="right_knee_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="right_knee_contact_joint" type="fixed">
    <origin xyz="0.041 0 0" rpy="0 0 0"/>
    <parent link="right_lower_leg"/>
    <child link="right_knee_contact"/>
  </joint>

  <!-- LEFT LEG -->
  <link name="left_hip_yaw">
    <inertial>
      <origin xyz="-0.064842 -0.000036 -0.06309" rpy="0 0 0"/>
      <mass value="0.84563"/>
      <inertia ixx="0.0015373" ixy="0.0000011" ixz="0.0005578" iyy="0.0014252" iyz="0.0000024" izz="0.0012028"/>
    </inertial>
    <visual>
      <origin xyz="-0.04345 -0.0001 -0.0588" rpy="0 0 0"/>
      <geometry><box size="0.1479 0.101 0.125"/></geometry>
      <material name="motor"/>
    </visual>
  </link>
  <joint name="left_hip_yaw" type="revolute">
    <origin xyz="-0.00565 0.082 -0.05735" rpy="0 -0.174533 0"/>
    <parent link="torso"/>
    <child link="left_hip_yaw"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1" upper="1" effort="33.6" velocity="55"/>
  </joint>
  <link name="left_hip_abad">
    <inertial>
      <origin xyz="0.067232 -0.013018 0.0001831" rpy="0 0 0"/>
      <mass value="1.208683"/>
      <inertia ixx="0.0017535" ixy="0.0000063" ixz="-0.00008" iyy="0.003338" iyz="-0.000013" izz="0.0019927"/>
    </inertial>
    <visual>
      <origin xyz="0.067 -0.0166 0.00005" rpy="0 0 0"/>
      <geometry><box size="0.134 0.0878 0.1261"/></geometry>
      <material name="motor"/>
    </visual>
  </link>
  <joint name="left_hip_abad" type="revolute">
    <origin xyz="-0.06435 0 -0.07499" rpy="0 0.436332 0"/>
    <parent link="left_hip_yaw"/>
    <child link="left_hip_abad"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="33.6" velocity="55"/>
  </joint>
  <link name="left_upper_leg">
    <inertial>
      <origin xyz="0.0132054 0.0269864 -0.096021" rpy="0 0 0"/>
      <mass value="2.64093"/>
      <inertia ixx="0.0243761" ixy="0.0000996" ixz="0.0006548" iyy="0.0259015" iyz="0.0026713" izz="0.0038929"/>
    </inertial>
    <visual>
      <origin xyz="0.01278 0.0232 -0.1272" rpy="0 0 0"/>
      <geometry><box size="0.1261 0.123 0.346"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="left_hip_pitch" type="revolute">
    <origin xyz="0.071 -0.0018375 0" rpy="0 -0.261799 0"/>
    <parent link="left_hip_abad"/>
    <child link="left_upper_leg"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="68" velocity="45"/>
  </joint>
  <link name="left_lower_leg">
    <inertial>
      <origin xyz="0.00528 0.0014762 -0.13201" rpy="0 0 0"/>
      <mass value="0.3543355"/>
      <inertia ixx="0.003051" ixy="0" ixz="0.0000873" iyy="0.003033" iyz="0.0000393" izz="0.0002529"/>
    </inertial>
    <visual>
      <origin xyz="0.00525 0 -0.1382" rpy="0 0 0"/>
      <geometry><box size="0.0717 0.068 0.3268"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="left_knee" type="revolute">
    <origin xyz="0 0 -0.2666" rpy="0 0 0"/>
    <parent link="left_upper_leg"/>
    <child link="left_lower_leg"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="136" velocity="22.5"/>
  </joint>
  <link name="left_foot">
    <inertial>
      <origin xyz="0.022623 0 -0.012826" rpy="0 0 0"/>
      <mass value="0.280951"/>
      <inertia ixx="0.0000842" ixy="0" ixz="-0.0000488" iyy="0.0007959" iyz="0" izz="0.0007681"/>
    </inertial>
    <visual>
      <origin xyz="0.0274 0 -0.00885" rpy="0 0 0"/>
      <geometry><box size="0.1954 0.04 0.0675"/></geometry>
      <material name="foot"/>
    </visual>
  </link>
  <joint name="left_ankle" type="revolute">
    <origin xyz="0 0 -0.2785" rpy="0 0 0"/>
    <parent link="left_lower_leg"/>
    <child link="left_foot"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="52.2" velocity="35"/>
  </joint>
  <link name="left_toe">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="left_toe_joint" type="fixed">
    <origin xyz="0.085 0 -0.04" rpy="0 0 0"/>
    <parent link="left_foot"/>
    <child link="left_toe"/>
  </joint>
  <link name="left_heel">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="left_heel_joint" type="fixed">
    <origin xyz="-0.05 0 -0.04" rpy="0 0 0"/>
    <parent link="left_foot"/>
    <child link="left_heel"/>
  </joint>
  <link name="left_knee_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="left_knee_contact_joint" type="fixed">
    <origin xyz="0.041 0 0" rpy="0 0 0"/>
    <parent link="left_lower_leg"/>
    <child link="left_knee_contact"/>
  </joint>

  <!-- RIGHT ARM -->
  <link name="right_shoulder">
    <inertial>
      <origin xyz="0.009265 -0.052623 -0.0001249" rpy="0 0 0"/>
      <mass value="0.788506"/>
      <inertia ixx="0.0013678" ixy="-0.0000266" ixz="0.0000021" iyy="0.0007392" iyz="0.0000012" izz="0.000884"/>
    </inertial>
    <visual>
      <origin xyz="-0.0037 -0.054 -0.00005" rpy="0 0 0"/>
      <geometry><box size="0.0536 0.108 0.1011"/></geometry>
      <material name="motor"/>
    </visual>
  </link>
  <joint name="right_shoulder_pitch" type="revolute">
    <origin xyz="0.01346 -0.17608 0.24657" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="right_shoulder"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="33.6" velocity="55"/>
  </joint>
  <link name="right_shoulder_2">
    <inertial>
      <origin xyz="0.0006041 -0.0001221 -0.082361" rpy="0 0 0"/>
      <mass value="0.80125"/>
      <inertia ixx="0.0011524" ixy="-0.0000007" ixz="0.0000396" iyy="0.0011921" iyz="-0.0000014" izz="0.0012386"/>
    </inertial>
    <visual>
      <origin xyz="0.00015 0 -0.04025" rpy="0 0 0"/>
      <geometry><box size="0.1013 0.101 0.1245"/></geometry>
      <material name="motor"/>
    </visual>
  </link>
  <joint name="right_shoulder_abad" type="revolute">
    <origin xyz="0 -0.0575 0" rpy="0 0 0"/>
    <parent link="right_shoulder"/>
    <child link="right_shoulder_2"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.15" upper="3" effort="33.6" velocity="55"/>
  </joint>
  <link name="right_upper_arm">
    <inertial>
      <origin xyz="0.0001703 0.016797 -0.06" rpy="0 0 0"/>
      <mass value="0.905588"/>
      <inertia ixx="0.0012713" ixy="-0.000001" ixz="-0.000008" iyy="0.0017477" iyz="0.0000225" izz="0.0008191"/>
    </inertial>
    <visual>
      <origin xyz="0.0002 0.02125 -0.0912" rpy="0 0 0"/>
      <geometry><box size="0.1014 0.0865 0.1824"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="right_shoulder_yaw" type="revolute">
    <origin xyz="0 0 -0.1025" rpy="0 0 0"/>
    <parent link="right_shoulder_2"/>
    <child link="right_upper_arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="33.6" velocity="55"/>
  </joint>
  <link name="right_lower_arm">
    <inertial>
      <origin xyz="-0.0059578 -0.000111 -0.0426735" rpy="0 0 0"/>
      <mass value="0.34839"/>
      <inertia ixx="0.00157" ixy="-0.0000002" ixz="0.0000335" iyy="0.0016167" iyz="-0.000003" izz="0.0000619"/>
    </inertial>
    <visual>
      <origin xyz="-0.0033 0 -0.1347" rpy="0 0 0"/>
      <geometry><box size="0.0666 0.0398 0.3294"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="right_elbow" type="revolute">
    <origin xyz="0 0 -0.1455" rpy="0 0 0"/>
    <parent link="right_upper_arm"/>
    <child link="right_lower_arm"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.2" effort="52.2" velocity="35"/>
  </joint>
  <link name="right_hand">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="0.0000025" ixy="0" ixz="0" iyy="0.0000025" iyz="0" izz="0.0000025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.025"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="right_hand_joint" type="fixed">
    <origin xyz="0 0 -0.27" rpy="0 0 0"/>
    <parent link="right_lower_arm"/>
    <child link="right_hand"/>
  </joint>
  <link name="right_elbow_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="right_elbow_contact_joint" type="fixed">
    <origin xyz="0 0 -0.1824" rpy="0 0 0"/>
    <parent link="right_upper_arm"/>
    <child link="right_elbow_contact"/>
  </joint>
  <link name="right_hand_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="right_hand_contact_joint" type="fixed">
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <parent link="right_hand"/>
    <child link="right_hand_contact"/>
  </joint>

  <!-- LEFT ARM -->
  <link name="left_shoulder">
    <inertial>
      <origin xyz="0.009265 0.052623 -0.0001249" rpy="0 0 0"/>
      <mass value="0.788506"/>
      <inertia ixx="0.0013678" ixy="0.0000266" ixz="0.0000021" iyy="0.0007392" iyz="-0.0000012" izz="0.000884"/>
    </inertial>
    <visual>
      <origin xyz="-0.0037 0.054 -0.00005" rpy="0 0 0"/>
      <geometry><box size="0.0536 0.108 0.1011"/></geometry>
      <material name="motor"/>
    </visual>
  </link>
  <joint name="left_shoulder_pitch" type="revolute">
    <origin xyz="0.01346 0.17608 0.24657" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="left_shoulder"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="33.6" velocity="55"/>
  </joint>
  <link name="left_shoulder_2">
    <inertial>
      <origin xyz="0.0006041 0.0001221 -0.082361" rpy="0 0 0"/>
      <mass value="0.80125"/>
      <inertia ixx="0.0011524" ixy="0.0000007" ixz="0.0000396" iyy="0.0011921" iyz="0.0000014" izz="0.0012386"/>
    </inertial>
    <visual>
      <origin xyz="0.00015 0 -0.04025" rpy="0 0 0"/>
      <geometry><box size="0.1013 0.101 0.1245"/></geometry>
      <material name="motor"/>
    </visual>
  </link>
  <joint name="left_shoulder_abad" type="revolute">
    <origin xyz="0 0.0575 0" rpy="0 0 0"/>
    <parent link="left_shoulder"/>
    <child link="left_shoulder_2"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.15" upper="3" effort="33.6" velocity="55"/>
  </joint>
  <link name="left_upper_arm">
    <inertial>
      <origin xyz="0.0001703 -0.016797 -0.06" rpy="0 0 0"/>
      <mass value="0.905588"/>
      <inertia ixx="0.0012713" ixy="0.000001" ixz="-0.000008" iyy="0.0017477" iyz="-0.0000225" izz="0.0008191"/>
    </inertial>
    <visual>
      <origin xyz="0.0002 -0.02125 -0.0912" rpy="0 0 0"/>
      <geometry><box size="0.1014 0.0865 0.1824"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="left_shoulder_yaw" type="revolute">
    <origin xyz="0 0 -0.1025" rpy="0 0 0"/>
    <parent link="left_shoulder_2"/>
    <child link="left_upper_arm"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="33.6" velocity="55"/>
  </joint>
  <link name="left_lower_arm">
    <inertial>
      <origin xyz="-0.0059578 0.000111 -0.0426735" rpy="0 0 0"/>
      <mass value="0.34839"/>
      <inertia ixx="0.00157" ixy="0.0000002" ixz="0.0000335" iyy="0.0016167" iyz="0.000003" izz="0.0000619"/>
    </inertial>
    <visual>
      <origin xyz="-0.0033 0 -0.1347" rpy="0 0 0"/>
      <geometry><box size="0.0666 0.0398 0.3294"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="left_elbow" type="revolute">
    <origin xyz="0 0 -0.1455" rpy="0 0 0"/>
    <parent link="left_upper_arm"/>
    <child link="left_lower_arm"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.2" effort="52.2" velocity="35"/>
  </joint>
  <link name="left_hand">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="0.0000025" ixy="0" ixz="0" iyy="0.0000025" iyz="0" izz="0.0000025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.025"/></geometry>
      <material name="shell"/>
    </visual>
  </link>
  <joint name="left_hand_joint" type="fixed">
    <origin xyz="0 0 -0.27" rpy="0 0 0"/>
    <parent link="left_lower_arm"/>
    <child link="left_hand"/>
  </joint>
  <link name="left_elbow_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="left_elbow_contact_joint" type="fixed">
    <origin xyz="0 0 -0.1824" rpy="0 0 0"/>
    <parent link="left_upper_arm"/>
    <child link="left_elbow_contact"/>
  </joint>
  <link name="left_hand_contact">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="contact"/>
    </visual>
  </link>
  <joint name="left_hand_contact_joint" type="fixed">
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <parent link="left_hand"/>
    <child link="left_hand_contact"/>
  </joint>

</robot>
