# Skeleton map: the Bandai Namco Research motion datasets' BVH skeleton (joint_Root, Hips,
# Spine, Chest, Neck, Head, Shoulder_L, UpperArm_L, LowerArm_L, Hand_L, ...).
# Read by retarget_core.config.load_skeleton_map.
family: bvh_bandai
description: >-
  Every bone runs along its joint's local x axis and all channel values zero put every bone
  along the world x axis, so the rest pose means nothing: the reference is a virtual T-pose
  given by segment axes. Axes measured over the 43 files of ../shared/mocap/bandai_namco:
  spine, chest, neck and head have x up, y forward, z left when the performer stands; Hips
  has x up, y right, z forward (Hips -> Spine is a steady 90 deg about x); the elbow turns
  about the upper arm's -y axis (flexion positive; principal axis of the relative rotation,
  0.95 of it), and the wrist about the forearm's z axis. So at the T-pose (arms out, palms
  down, elbow axes vertical) the upper arm, forearm and hand frames have x along the bone
  pointing to the performer's left on both sides, and y up on the left, down on the right.
formats: [bvh]
pelvis: Hips
triangle:
  role: thorax
  waist: Spine                  # origin = the end of the Hips bone, waist height
  left_shoulder: UpperArm_L
  right_shoulder: UpperArm_R
links:
  head: Head
  left_upper_arm: UpperArm_L
  left_forearm: LowerArm_L
  left_hand: Hand_L
  right_upper_arm: UpperArm_R
  right_forearm: LowerArm_R
  right_hand: Hand_R
bones:
  left_upper_arm: [UpperArm_L, LowerArm_L]
  left_forearm: [LowerArm_L, Hand_L]
  right_upper_arm: [UpperArm_R, LowerArm_R]
  right_forearm: [LowerArm_R, Hand_R]
reference:
  human: axes
  robot: t_pose
  axes:                         # segment: {local axis: its world direction}, x fwd, y left, z up
    Hips: {x: [0, 0, 1], y: [0, -1, 0]}
    Spine: {x: [0, 0, 1], y: [1, 0, 0]}
    Chest: {x: [0, 0, 1], y: [1, 0, 0]}
    Neck: {x: [0, 0, 1], y: [1, 0, 0]}
    Head: {x: [0, 0, 1], y: [1, 0, 0]}
    Shoulder_L: {x: [0, 1, 0], y: [0, 0, 1]}
    UpperArm_L: {x: [0, 1, 0], y: [0, 0, 1]}
    LowerArm_L: {x: [0, 1, 0], y: [0, 0, 1]}
    Hand_L: {x: [0, 1, 0], y: [0, 0, 1]}
    Shoulder_R: {x: [0, 1, 0], y: [0, 0, -1]}
    UpperArm_R: {x: [0, 1, 0], y: [0, 0, -1]}
    LowerArm_R: {x: [0, 1, 0], y: [0, 0, -1]}
    Hand_R: {x: [0, 1, 0], y: [0, 0, -1]}
