# Skeleton map: segments built from C3D markers by mocap_bridge.c3d (pelvis, thorax, head,
# l/r_upperarm, l/r_forearm, l/r_hand). Read by retarget_core.config.load_skeleton_map.
family: c3d_segments
description: >-
  Every segment frame is x forward, y left, z up in the anatomical standing pose (arms down,
  palms forward) and the limbs point along -z; the upper arm's y is the elbow flexion axis.
  So the rest pose (identity frames) is the anatomical pose: the DB with its forearms
  supinated 90 deg (WR = -90), elbow axes lined up.
formats: [c3d]
pelvis: pelvis
triangle:
  role: thorax
  waist: pelvis                 # origin = centroid of the four waist markers
  left_shoulder: l_upperarm     # origin = the acromion marker
  right_shoulder: r_upperarm
links:
  head: head
  left_upper_arm: l_upperarm
  left_forearm: l_forearm
  left_hand: l_hand
  right_upper_arm: r_upperarm
  right_forearm: r_forearm
  right_hand: r_hand
bones:
  left_upper_arm: [l_upperarm, l_forearm]
  left_forearm: [l_forearm, l_hand]
  right_upper_arm: [r_upperarm, r_forearm]
  right_forearm: [r_forearm, r_hand]
reference:
  human: rest
  robot: anatomical
