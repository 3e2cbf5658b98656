# Skeleton map: Acclaim ASF/AMC skeletons of the CMU and HDM05 databases (segments root,
# lowerback, upperback, thorax, lowerneck, upperneck, head, l/rclavicle, l/rhumerus,
# l/rradius, l/rwrist, l/rhand, ...). Read by retarget_core.config.load_skeleton_map.
family: asf_cmu_hdm05
description: >-
  Bones start at their parent's end; the AMC rest pose (all values zero) is the ASF's T-pose:
  arms straight out sideways, palms down (the thumbs point forward), head level.
formats: [amc]
pelvis: root                    # hip centre; everything is relative to it
triangle:                       # torso triangle, from segment origins (world positions)
  role: thorax
  waist: lowerback              # origin = the root: the base of the spine
  left_shoulder: lhumerus       # origin = the end of the clavicle: the shoulder joint
  right_shoulder: rhumerus
links:                          # robot role -> the human segment whose orientation it takes
  head: head
  left_upper_arm: lhumerus
  left_forearm: lradius         # a 1-DOF hinge (rx) on the humerus
  left_hand: lhand              # after lwrist (ry: the forearm's twist)
  right_upper_arm: rhumerus
  right_forearm: rradius
  right_hand: rhand
bones:                          # role -> [segment, tip segment]: bone from origin to origin
  left_upper_arm: [lhumerus, lradius]
  left_forearm: [lradius, lwrist]
  right_upper_arm: [rhumerus, rradius]
  right_forearm: [rradius, rwrist]
reference:
  human: rest
  # The ASF T-pose, with the humerus (and elbow hinge) rolled 30 deg outwards as its
  # `axis 180 -30 -90 XYZ` says: see the robot map's t_pose_acclaim.
  robot: t_pose_acclaim
