<?xml version="1.0"?>
<!--
  Sarcos DB humanoid, upper body (SPEC §4): the robot_description of db_sim_robot
  and the one file Pinocchio and MuJoCo load. Written by scripts/make_db_urdf.py
  (edit the tables there and rerun it).

  Frames (REP 103): x forward, y left, z up. Every link frame is parallel to the pelvis
  frame at the zero configuration: standing, arms hanging straight down (-z), palms
  facing the body, thumbs forward, head level.
  The root link `pelvis` is fixed (MuJoCo fuses it into the world); its origin is
  1.0 m above the floor, so the floor is the plane z = -1.0.
  Signs: positive angles mean the anatomical name on both arms (the right arm mirrors
  the left through the x-z plane). Limits: SPEC §4, degrees → rad with math.radians.
  Mass: 80.0 kg in all; moving upper body 45.8 kg; the pelvis link
  stands for pelvis and fixed legs (34.2 kg).
  Effort limits (estimates for a hydraulic 80 kg humanoid): trunk 300, shoulder 150,
  elbow 100, wrist and neck 30 N·m. Damping/friction: oil flow and seals, estimates.
  Collision primitives on pelvis and legs, thorax, head, upper arms, forearms and
  hands; the zero-length actuator links between coincident joints are visual only.
-->
<robot name="sarcos_db">
  <material name="grey"><color rgba="0.45 0.45 0.5 1"/></material>
  <material name="blue"><color rgba="0.25 0.4 0.7 1"/></material>
  <material name="skin"><color rgba="0.85 0.7 0.6 1"/></material>
  <material name="legs"><color rgba="0.3 0.3 0.35 1"/></material>

  <!-- root link, fixed (the DB is mounted at the pelvis); stands for pelvis and legs: 34.2 kg -->
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 -0.4" rpy="0 0 0"/>
      <mass value="34.2"/>
      <inertia ixx="3.07344" ixy="0" ixz="0" iyy="2.964" iyz="0" izz="0.33744"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.28 0.16"/></geometry>
      <material name="legs"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.28 0.16"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.09 -0.54" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.92"/></geometry>
      <material name="legs"/>
    </visual>
    <collision>
      <origin xyz="0 0.09 -0.54" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.92"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 -0.09 -0.54" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.92"/></geometry>
      <material name="legs"/>
    </visual>
    <collision>
      <origin xyz="0 -0.09 -0.54" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.92"/></geometry>
    </collision>
  </link>

  <!-- B_TR: positive = trunk rotation, turns the thorax left; -30..30 deg, 60 deg/s -->
  <joint name="B_TR" type="revolute">
    <parent link="pelvis"/>
    <child link="trunk_rot"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5235987755982988" upper="0.5235987755982988"
           velocity="1.0471975511965976" effort="300"/>
    <dynamics damping="8" friction="2"/>
  </joint>
  <!-- waist: B_TR actuator: 1.5 kg -->
  <link name="trunk_rot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.00285" ixy="0" ixz="0" iyy="0.00285" iyz="0" izz="0.0048"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.06"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- B_TAA: positive = trunk ab/adduction, leans right (-y); -15..15 deg, 60 deg/s -->
  <joint name="B_TAA" type="revolute">
    <parent link="trunk_rot"/>
    <child link="trunk_aa"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2617993877991494" upper="0.2617993877991494"
           velocity="1.0471975511965976" effort="300"/>
    <dynamics damping="8" friction="2"/>
  </joint>
  <!-- waist: B_TAA actuator: 1.5 kg -->
  <link name="trunk_aa">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0027" ixy="0" ixz="0" iyy="0.0038" iyz="0" izz="0.0038"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- B_TFE: positive = trunk flexion, leans forward (+x); -15..30 deg, 60 deg/s -->
  <joint name="B_TFE" type="revolute">
    <parent link="trunk_aa"/>
    <child link="thorax"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2617993877991494" upper="0.5235987755982988"
           velocity="1.0471975511965976" effort="300"/>
    <dynamics damping="8" friction="2"/>
  </joint>
  <!-- chest, shoulder girdle, hydraulic valves; shoulders 0.45 m above: 24.0 kg -->
  <link name="thorax">
    <inertial>
      <origin xyz="0 0 0.28" rpy="0 0 0"/>
      <mass value="24"/>
      <inertia ixx="0.6352" ixy="0" ixz="0" iyy="0.5968" iyz="0" izz="0.232"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.28" rpy="0 0 0"/>
      <geometry><box size="0.22 0.26 0.5"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.28" rpy="0 0 0"/>
      <geometry><box size="0.22 0.26 0.5"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.45" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.45" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
  </link>

  <!-- B_HN: positive = head nod, chin down (face turns to -z); -30..30 deg, 120 deg/s -->
  <joint name="B_HN" type="revolute">
    <parent link="thorax"/>
    <child link="neck_nod"/>
    <origin xyz="0 0 0.53" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5235987755982988" upper="0.5235987755982988"
           velocity="2.0943951023931953" effort="30"/>
    <dynamics damping="0.3" friction="0.05"/>
  </joint>
  <!-- B_HN actuator: 0.3 kg -->
  <link name="neck_nod">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001575" ixy="0" ixz="0" iyy="0.000135" iyz="0" izz="0.0001575"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.03" length="0.06"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- B_HT: positive = head tilt, ear to the right shoulder; -20..20 deg, 120 deg/s -->
  <joint name="B_HT" type="revolute">
    <parent link="neck_nod"/>
    <child link="neck_tilt"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3490658503988659" upper="0.3490658503988659"
           velocity="2.0943951023931953" effort="30"/>
    <dynamics damping="0.3" friction="0.05"/>
  </joint>
  <!-- B_HT actuator: 0.3 kg -->
  <link name="neck_tilt">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000135" ixy="0" ixz="0" iyy="0.0001575" iyz="0" izz="0.0001575"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.06"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- B_HR: positive = head rotation, looks left; -45..45 deg, 120 deg/s -->
  <joint name="B_HR" type="revolute">
    <parent link="neck_tilt"/>
    <child link="head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7853981633974483" upper="0.7853981633974483"
           velocity="2.0943951023931953" effort="30"/>
    <dynamics damping="0.3" friction="0.05"/>
  </joint>
  <!-- head (cameras), centre 0.12 m above the neck joints: 4.4 kg -->
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.12" rpy="0 0 0"/>
      <mass value="4.4"/>
      <inertia ixx="0.0176" ixy="0" ixz="0" iyy="0.0176" iyz="0" izz="0.0176"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.12" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.12" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.03"/></geometry>
      <material name="skin"/>
    </visual>
  </link>

  <!-- L_SFE: positive = shoulder flexion, arm forward (+x); -45..100 deg, 100 deg/s -->
  <joint name="L_SFE" type="revolute">
    <parent link="thorax"/>
    <child link="L_shoulder_fe"/>
    <origin xyz="0 0.2 0.45" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.7853981633974483" upper="1.7453292519943295"
           velocity="1.7453292519943295" effort="150"/>
    <dynamics damping="1" friction="0.2"/>
  </joint>
  <!-- shoulder housing of the SFE actuator: 0.8 kg -->
  <link name="L_shoulder_fe">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001145" ixy="0" ixz="0" iyy="0.00121" iyz="0" izz="0.001145"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.09"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- L_SAA: positive = shoulder abduction, arm sideways out; -10..100 deg, 100 deg/s -->
  <joint name="L_SAA" type="revolute">
    <parent link="L_shoulder_fe"/>
    <child link="L_shoulder_aa"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.17453292519943295" upper="1.7453292519943295"
           velocity="1.7453292519943295" effort="150"/>
    <dynamics damping="1" friction="0.2"/>
  </joint>
  <!-- SAA actuator: 0.8 kg -->
  <link name="L_shoulder_aa">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.00116667" iyz="0" izz="0.00116667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- L_HR: positive = humeral rotation, internal (medial); -60..60 deg, 150 deg/s -->
  <joint name="L_HR" type="revolute">
    <parent link="L_shoulder_aa"/>
    <child link="L_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976"
           velocity="2.6179938779914944" effort="150"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <!-- shoulder to elbow, 0.258 m: 2.6 kg -->
  <link name="L_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.129" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.0157384" ixy="0" ixz="0" iyy="0.0157384" iyz="0" izz="0.0026325"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.129" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.198"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.129" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.198"/></geometry>
    </collision>
  </link>

  <!-- L_EB: positive = elbow flexion, forearm forward/up; 0..120 deg, 150 deg/s -->
  <joint name="L_EB" type="revolute">
    <parent link="L_upper_arm"/>
    <child link="L_forearm"/>
    <origin xyz="0 0 -0.258" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.0943951023931953"
           velocity="2.6179938779914944" effort="100"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <!-- elbow to wrist, 0.241 m: 1.6 kg -->
  <link name="L_forearm">
    <inertial>
      <origin xyz="0 0 -0.1205" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00838413" ixy="0" ixz="0" iyy="0.00838413" iyz="0" izz="0.00128"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1205" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.191"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1205" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.191"/></geometry>
    </collision>
  </link>

  <!-- L_WR: positive = wrist rotation, pronation; -60..60 deg, 150 deg/s -->
  <joint name="L_WR" type="revolute">
    <parent link="L_forearm"/>
    <child link="L_wrist_rot"/>
    <origin xyz="0 0 -0.241" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976"
           velocity="2.6179938779914944" effort="30"/>
    <dynamics damping="0.1" friction="0.02"/>
  </joint>
  <!-- WR actuator at the wrist: 0.3 kg -->
  <link name="L_wrist_rot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000131875" ixy="0" ixz="0" iyy="0.000131875" iyz="0" izz="0.00018375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.04"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- L_WFE: positive = wrist flexion, hand to the palm side; -45..45 deg, 150 deg/s -->
  <joint name="L_WFE" type="revolute">
    <parent link="L_wrist_rot"/>
    <child link="L_wrist_fe"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.7853981633974483" upper="0.7853981633974483"
           velocity="2.6179938779914944" effort="30"/>
    <dynamics damping="0.1" friction="0.02"/>
  </joint>
  <!-- WFE actuator: 0.2 kg -->
  <link name="L_wrist_fe">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="6.25e-05" ixy="0" ixz="0" iyy="9.125e-05" iyz="0" izz="9.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.06"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- L_WAA: positive = wrist abduction (radial dev.), hand fwd; -20..20 deg, 150 deg/s -->
  <joint name="L_WAA" type="revolute">
    <parent link="L_wrist_fe"/>
    <child link="L_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3490658503988659" upper="0.3490658503988659"
           velocity="2.6179938779914944" effort="30"/>
    <dynamics damping="0.1" friction="0.02"/>
  </joint>
  <!-- hand, 0.08 m, palm towards the body: 0.6 kg -->
  <link name="L_hand">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.000365" ixy="0" ixz="0" iyy="0.00064" iyz="0" izz="0.000365"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.08 0.03 0.07"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.08 0.03 0.07"/></geometry>
    </collision>
  </link>

  <!-- R_SFE: positive = shoulder flexion, arm forward (+x); -45..100 deg, 100 deg/s -->
  <joint name="R_SFE" type="revolute">
    <parent link="thorax"/>
    <child link="R_shoulder_fe"/>
    <origin xyz="0 -0.2 0.45" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.7853981633974483" upper="1.7453292519943295"
           velocity="1.7453292519943295" effort="150"/>
    <dynamics damping="1" friction="0.2"/>
  </joint>
  <!-- shoulder housing of the SFE actuator: 0.8 kg -->
  <link name="R_shoulder_fe">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001145" ixy="0" ixz="0" iyy="0.00121" iyz="0" izz="0.001145"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.09"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- R_SAA: positive = shoulder abduction, arm sideways out; -10..100 deg, 100 deg/s -->
  <joint name="R_SAA" type="revolute">
    <parent link="R_shoulder_fe"/>
    <child link="R_shoulder_aa"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.17453292519943295" upper="1.7453292519943295"
           velocity="1.7453292519943295" effort="150"/>
    <dynamics damping="1" friction="0.2"/>
  </joint>
  <!-- SAA actuator: 0.8 kg -->
  <link name="R_shoulder_aa">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.00116667" iyz="0" izz="0.00116667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- R_HR: positive = humeral rotation, internal (medial); -60..60 deg, 150 deg/s -->
  <joint name="R_HR" type="revolute">
    <parent link="R_shoulder_aa"/>
    <child link="R_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976"
           velocity="2.6179938779914944" effort="150"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <!-- shoulder to elbow, 0.258 m: 2.6 kg -->
  <link name="R_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.129" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.0157384" ixy="0" ixz="0" iyy="0.0157384" iyz="0" izz="0.0026325"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.129" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.198"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.129" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.198"/></geometry>
    </collision>
  </link>

  <!-- R_EB: positive = elbow flexion, forearm forward/up; 0..120 deg, 150 deg/s -->
  <joint name="R_EB" type="revolute">
    <parent link="R_upper_arm"/>
    <child link="R_forearm"/>
    <origin xyz="0 0 -0.258" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.0943951023931953"
           velocity="2.6179938779914944" effort="100"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <!-- elbow to wrist, 0.241 m: 1.6 kg -->
  <link name="R_forearm">
    <inertial>
      <origin xyz="0 0 -0.1205" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00838413" ixy="0" ixz="0" iyy="0.00838413" iyz="0" izz="0.00128"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1205" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.191"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1205" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.191"/></geometry>
    </collision>
  </link>

  <!-- R_WR: positive = wrist rotation, pronation; -60..60 deg, 150 deg/s -->
  <joint name="R_WR" type="revolute">
    <parent link="R_forearm"/>
    <child link="R_wrist_rot"/>
    <origin xyz="0 0 -0.241" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976"
           velocity="2.6179938779914944" effort="30"/>
    <dynamics damping="0.1" friction="0.02"/>
  </joint>
  <!-- WR actuator at the wrist: 0.3 kg -->
  <link name="R_wrist_rot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000131875" ixy="0" ixz="0" iyy="0.000131875" iyz="0" izz="0.00018375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.04"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- R_WFE: positive = wrist flexion, hand to the palm side; -45..45 deg, 150 deg/s -->
  <joint name="R_WFE" type="revolute">
    <parent link="R_wrist_rot"/>
    <child link="R_wrist_fe"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.7853981633974483" upper="0.7853981633974483"
           velocity="2.6179938779914944" effort="30"/>
    <dynamics damping="0.1" friction="0.02"/>
  </joint>
  <!-- WFE actuator: 0.2 kg -->
  <link name="R_wrist_fe">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="6.25e-05" ixy="0" ixz="0" iyy="9.125e-05" iyz="0" izz="9.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.06"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <!-- R_WAA: positive = wrist abduction (radial dev.), hand fwd; -20..20 deg, 150 deg/s -->
  <joint name="R_WAA" type="revolute">
    <parent link="R_wrist_fe"/>
    <child link="R_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3490658503988659" upper="0.3490658503988659"
           velocity="2.6179938779914944" effort="30"/>
    <dynamics damping="0.1" friction="0.02"/>
  </joint>
  <!-- hand, 0.08 m, palm towards the body: 0.6 kg -->
  <link name="R_hand">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.000365" ixy="0" ixz="0" iyy="0.00064" iyz="0" izz="0.000365"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.08 0.03 0.07"/></geometry>
      <material name="skin"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.08 0.03 0.07"/></geometry>
    </collision>
  </link>
</robot>
