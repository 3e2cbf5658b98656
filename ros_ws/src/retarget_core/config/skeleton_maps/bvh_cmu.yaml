# Skeleton map: CMU-style BVH (the cgspeed/MotionBuilder conversions of the CMU ASF/AMC data;
# joints Hips, LowerBack, Spine, Spine1, Neck, Neck1, Head, LeftShoulder, LeftArm,
# LeftForeArm, LeftHand, ...). Read by retarget_core.config.load_skeleton_map.
family: bvh_cmu
description: >-
  Every joint frame is world-aligned at rest and the rest pose is the source ASF's T-pose
  (arms out sideways, palms down); the elbow turns about the axis of the ASF humerus, rolled
  30 deg outwards (measured on the fixture cmu_style_HDM_bd_rotateArmsBothBackward1Reps_001:
  within 2 deg, test_skeleton_maps.py).
formats: [bvh]
pelvis: Hips
triangle:
  role: thorax
  waist: LowerBack              # origin = the Hips position
  left_shoulder: LeftArm
  right_shoulder: RightArm
links:
  head: Head
  left_upper_arm: LeftArm
  left_forearm: LeftForeArm
  left_hand: LeftFingerBase       # CMU BVH LeftHand is the ASF lwrist (the forearm's twist)
  right_upper_arm: RightArm
  right_forearm: RightForeArm
  right_hand: RightFingerBase
bones:
  left_upper_arm: [LeftArm, LeftForeArm]
  left_forearm: [LeftForeArm, LeftHand]
  right_upper_arm: [RightArm, RightForeArm]
  right_forearm: [RightForeArm, RightHand]
reference:
  human: rest
  robot: t_pose_acclaim
