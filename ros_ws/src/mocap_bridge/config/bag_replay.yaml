# Parameters of `ros2 run mocap_bridge bag_replay --ros-args --params-file bag_replay.yaml`.
bag_replay:
  ros__parameters:
    bag: bags/HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0
    topics: []                # [] = every topic in the bag whose type is installed (tf2_msgs is not: /tf is left out, with a warning)
    rate_scale: 1.0           # 1.0 = recorded timing; .inf = as fast as possible
    start_offset: 0.0         # [s] into the bag: earlier messages are not played
    loop: false               # play again from start_offset after the last message, until stopped
    start_delay: 0.0          # [s]
    discovery_wait: 0.5       # [s] at most, for every played topic to have a matched subscriber
    wait_for_subscribers: 0   # wait for this many subscribers on each wait_topics entry
    wait_topics: [human/joint_states, trial/events]   # any topic played, or a graph topic
    wait_for_event_subscribers: -1  # trial/events: wait for this many instead; -1 = as above
    wait_timeout: 10.0        # [s]
    exit_when_done: true
    salvage: false            # true: play what is usable of a bag that does not check out
