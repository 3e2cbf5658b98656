# Robot map of the Unitree G1 upper body (humanoid_description/urdf/g1.urdf) for retarget_core:
# the same roles as the DB's map, the G1's links and joints. Checked against the URDF by
# retarget_core.robot.RobotKinematics. Angles in degrees.
name: unitree_g1
description: >-
  The G1's shoulder pitch axis is tilted 0.279 rad about x, so pitch and yaw are not orthogonal
  at zero; retarget_core.robot splits such a group with the middle angle offset (its singular
  roll angles are found from the axes). No neck: the head is part of the torso link.
urdf: package://humanoid_description/urdf/g1.urdf

links:
  pelvis: pelvis
  thorax: torso_link
  left_upper_arm: left_shoulder_yaw_link
  left_forearm: left_elbow_link
  left_wrist: left_wrist_roll_link      # the forearm bone's end (the wrist roll joint)
  left_hand: left_wrist_yaw_link
  right_upper_arm: right_shoulder_yaw_link
  right_forearm: right_elbow_link
  right_wrist: right_wrist_roll_link
  right_hand: right_wrist_yaw_link

groups:
  trunk:
    joints: [waist_yaw_joint, waist_roll_joint, waist_pitch_joint]   # z, x, y
    parent: pelvis
    child: thorax
  left_shoulder:
    joints: [left_shoulder_pitch_joint, left_shoulder_roll_joint, left_shoulder_yaw_joint]
    parent: thorax
    child: left_upper_arm
  right_shoulder:
    joints: [right_shoulder_pitch_joint, right_shoulder_roll_joint, right_shoulder_yaw_joint]
    parent: thorax
    child: right_upper_arm
  left_elbow:
    joints: [left_elbow_joint]          # y: 0 = forearm forward, +90 = straight down
    parent: left_upper_arm
    child: left_forearm
    fit: bone_direction
  right_elbow:
    joints: [right_elbow_joint]
    parent: right_upper_arm
    child: right_forearm
    fit: bone_direction
  left_wrist:
    joints: [left_wrist_roll_joint, left_wrist_pitch_joint, left_wrist_yaw_joint]  # x, y, z
    parent: left_forearm
    child: left_hand
  right_wrist:
    joints: [right_wrist_roll_joint, right_wrist_pitch_joint, right_wrist_yaw_joint]
    parent: right_forearm
    child: right_hand

arms:
  left: [left_upper_arm, left_forearm, left_wrist]
  right: [right_upper_arm, right_forearm, right_wrist]

# The skeleton maps' reference poses on the G1 (unlisted joints 0). At zero the G1's arms hang
# down with the forearms pointing forward (elbow 0); elbow +90 is the straight arm. The shoulder
# yaw axis points up the arm (the DB's humeral rotation axis points down it) and the wrist
# roll axis down the straight forearm, so the DB's poses map with these signs.
reference_poses:
  zero: {left_elbow_joint: 90, right_elbow_joint: 90}
  t_pose: {left_shoulder_roll_joint: 90, right_shoulder_roll_joint: -90,
    left_elbow_joint: 90, right_elbow_joint: 90}
  t_pose_acclaim: {left_shoulder_roll_joint: 90, right_shoulder_roll_joint: -90,
    left_elbow_joint: 90, right_elbow_joint: 90, left_shoulder_yaw_joint: 30,
    right_shoulder_yaw_joint: -30, left_wrist_roll_joint: 30, right_wrist_roll_joint: -30}
  anatomical: {left_elbow_joint: 90, right_elbow_joint: 90, left_wrist_roll_joint: -90,
    right_wrist_roll_joint: 90}
