# Robot map of the Sarcos DB upper body (humanoid_description/urdf/db.urdf) for retarget_core.
# Read and validated by retarget_core.robot_map.load_robot_map; checked against the URDF by
# retarget_core.robot.RobotKinematics (joints, links, serial chains, orthogonal axes, and the
# group formula against Pinocchio's forward kinematics). Angles in degrees.
name: sarcos_db
description: >-
  Roles are the vocabulary shared with the skeleton maps: a skeleton map drives a role with a
  human segment (or the torso triangle), this file says which URDF link plays the role.
urdf: package://humanoid_description/urdf/db.urdf

links:
  pelvis: pelvis              # the fixed root; the human pelvis maps onto it
  thorax: thorax
  head: head
  left_upper_arm: L_upper_arm
  left_forearm: L_forearm
  left_hand: L_hand
  right_upper_arm: R_upper_arm
  right_forearm: R_forearm
  right_hand: R_hand

# Joint groups, parents before children. 3 joints: a 3-DOF joint split by its axis order
# (the axes are read from the URDF; for the DB they are mutually orthogonal at zero). Where
# the middle joint is at +-90 deg the outer two axes align (singular_*; SPEC section 2.1).
# 1 joint: a hinge fitted to the child role's bone direction (fit: bone_direction); its
# residual rotation goes to the next group (the elbow's to the wrist, WR first).
groups:
  trunk:
    joints: [B_TR, B_TAA, B_TFE]       # z, x, y
    parent: pelvis
    child: thorax
    singular_joint: B_TAA
    singular_at_deg: [90, -90]
  neck:
    joints: [B_HN, B_HT, B_HR]         # y, x, z
    parent: thorax
    child: head
    singular_joint: B_HT
    singular_at_deg: [90, -90]
  left_shoulder:
    joints: [L_SFE, L_SAA, L_HR]       # -y, x, -z: at SAA = 90 HR's axis lies on SFE's
    parent: thorax
    child: left_upper_arm
    singular_joint: L_SAA
    singular_at_deg: [90, -90]
  right_shoulder:
    joints: [R_SFE, R_SAA, R_HR]       # -y, -x, z
    parent: thorax
    child: right_upper_arm
    singular_joint: R_SAA
    singular_at_deg: [90, -90]
  left_elbow:
    joints: [L_EB]                     # -y
    parent: left_upper_arm
    child: left_forearm
    fit: bone_direction
  right_elbow:
    joints: [R_EB]
    parent: right_upper_arm
    child: right_forearm
    fit: bone_direction
  left_wrist:
    joints: [L_WR, L_WFE, L_WAA]       # -z (along the forearm), -x, -y
    parent: left_forearm
    child: left_hand
    singular_joint: L_WFE
    singular_at_deg: [90, -90]
  right_wrist:
    joints: [R_WR, R_WFE, R_WAA]       # z, x, -y
    parent: right_forearm
    child: right_hand
    singular_joint: R_WFE
    singular_at_deg: [90, -90]

# Arm roles from the shoulder outwards: the bones (upper arm, forearm) run between the link
# origins of consecutive roles (shoulder centre -> elbow -> wrist centre).
arms:
  left: [left_upper_arm, left_forearm, left_hand]
  right: [right_upper_arm, right_forearm, right_hand]

# Named robot poses for the calibration (unlisted joints 0). A skeleton map names the pose
# that matches its human reference pose.
reference_poses:
  zero: {}                             # standing, arms down, palms to the body, thumbs forward
  # Arms straight out sideways, palms down: SAA = 90 (exactly the shoulder singularity; only
  # the rotation of this pose is used, which is well defined).
  t_pose: {L_SAA: 90, R_SAA: 90}
  # The T-pose of Acclaim ASF skeletons (CMU, HDM05): there the humerus frame, and the elbow
  # hinge with it (the radius turns about the humerus x axis, `axis 180 -30 -90 XYZ`), is
  # rolled 30 deg outwards, so the elbow axis points forward-down at 60 deg from the vertical:
  # HR = -30 (external) aligns the DB's elbow axis with it, WR = +30 keeps the palm down.
  t_pose_acclaim: {L_SAA: 90, R_SAA: 90, L_HR: -30, R_HR: -30, L_WR: 30, R_WR: 30}
  # The anatomical standing pose (arms down, palms forward): the forearm supinated 90 deg.
  anatomical: {L_WR: -90, R_WR: -90}
