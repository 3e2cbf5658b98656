# Parameters of `ros2 run mocap_bridge bag_replay --ros-args --params-file bag_replay.yaml`.
bag_replay:
  ros__parameters:
    bag: bags/HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0
    topics: []                # [] = every topic in the bag whose type is installed (tf2_msgs is not: /tf is left out, with a warning)
    rate_scale: 1.0           # 1.0 = recorded timing; .inf = as fast as possible
    start_delay: 0.0          # [s]
    wait_for_subscribers: 0   # wait for this many subscribers on each wait_topics entry
    wait_topics: [human/joint_states, trial/events]
    wait_for_event_subscribers: -1  # trial/events: wait for this many instead; -1 = as above
    wait_timeout: 10.0        # [s]
    exit_when_done: true
    salvage: false            # true: play what is usable of a bag that does not check out
