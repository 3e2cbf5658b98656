# Robot map of the Unitree H1 upper body (humanoid_description/urdf/h1.urdf) for retarget_core:
# the same roles as the DB's and the G1's maps, the H1's links and joints. Checked against the
# URDF by retarget_core.robot.RobotKinematics. Angles in degrees.
name: unitree_h1
description: >-
  A one-joint torso (yaw), fitted to the rotation; shoulders pitch-roll-yaw with the pitch axis
  tilted 25 degrees (so pitch and yaw are not orthogonal at zero: the split's middle angle is
  offset, as the G1's); one-joint elbows and no wrist, so the forearm bone is given in the
  elbow link's frame. No neck, no hands.
urdf: package://humanoid_description/urdf/h1.urdf

links:
  pelvis: pelvis
  thorax: torso_link
  left_upper_arm: left_shoulder_yaw_link
  left_forearm: left_elbow_link
  right_upper_arm: right_shoulder_yaw_link
  right_forearm: right_elbow_link

groups:
  trunk:
    joints: [torso]                     # z: the torso turns on the pelvis
    parent: pelvis
    child: thorax
    fit: rotation
  left_shoulder:
    joints: [left_shoulder_pitch, left_shoulder_roll, left_shoulder_yaw]
    parent: thorax
    child: left_upper_arm
  right_shoulder:
    joints: [right_shoulder_pitch, right_shoulder_roll, right_shoulder_yaw]
    parent: thorax
    child: right_upper_arm
  left_elbow:
    joints: [left_elbow]                # y: 0 = forearm forward, +90 = straight down
    parent: left_upper_arm
    child: left_forearm
    bone: [1, 0, 0]                     # the forearm runs along the elbow link's x axis
  right_elbow:
    joints: [right_elbow]
    parent: right_upper_arm
    child: right_forearm
    bone: [1, 0, 0]

arms:
  left: [left_upper_arm, left_forearm]  # the forearm's bone: the elbow group's
  right: [right_upper_arm, right_forearm]

# The skeleton maps' reference poses on the H1 (unlisted joints 0). At zero the arms hang down
# with the forearms pointing forward (elbow 0); elbow +90 is the straight arm. The shoulder yaw
# axis points up the arm, as the G1's. Without a wrist the palm's turn in the ASF T-pose and in
# the anatomical pose has no joint to go to.
reference_poses:
  zero: {left_elbow: 90, right_elbow: 90}
  t_pose: {left_shoulder_roll: 90, right_shoulder_roll: -90, left_elbow: 90, right_elbow: 90}
  t_pose_acclaim: {left_shoulder_roll: 90, right_shoulder_roll: -90, left_elbow: 90,
    right_elbow: 90, left_shoulder_yaw: 30, right_shoulder_yaw: -30}
  anatomical: {left_elbow: 90, right_elbow: 90}
