# `ros2 run limit_filters velocity_limiter --ros-args --params-file velocity_limiter.yaml`
# limits/position/joint_states -> limits/velocity/joint_states (SPEC §2.3)
velocity_limiter:
  ros__parameters:
    robot: db                    # the robot by name (db, g1); the *_file entries override its files
    robot_description_file: ''   # '' = the robot's URDF
    robot_config_file: ''        # '' = humanoid_description/config/<robot>_robot.yaml (its k_s proposal)
    joints: []                   # [] = every joint of the description
    default_k_s: 0.0             # [1/frame^2] 0 = the robot YAML's k_s per joint group
    k_s: []                      # per joint, e.g. ['L_SFE:0.3']
    k_s_rate_hz: 120.0           # [Hz] the rate every k_s is quoted at (the paper's): the
                                 # filter responds the same in seconds at any input rate
                                 # (k_s 0.2: time constants 31.6 ms, 4.2 ms); k_s <= 0.25 then
    latency_budget_s: 0.75       # [s] the chain's lookahead budget, performer frame -> robot
                                 # command: ik_mapper, joint_limit_scaler and velocity_limiter
                                 # share it (puppet_graph/latency_budget.py). 0.75 = profile
                                 # fidelity, 0.15 = live (give all three the same value)
    lookahead_s: -1.0            # [s] -1 = this node's share of the budget; >= 0 overrides it
    predict_s: 0.25              # [s] the backward pass starts this far beyond the newest frame,
                                 # the newest step continued (<= the lookahead; 0 = on it)
    rate_hz: 120.0               # [Hz] until a trial start event gives the rate
    idle_timeout_s: 1.0          # [s] flush the buffer after this long without input (more
                                 # than joint_limit_scaler's 0.75 s: its idle flush first)
    continue_across_trials: true # rate-limit a trial's start from the last frame sent; false:
                                 # each trial from its own first frame (the robot approaches it)
    # Limits can be tightened (never widened) in ros2_control's words, e.g.
    # joint_limits.L_SFE.max_velocity: 2.0 [rad/s]; joint_limits.L_SFE.max_acceleration: 50.0
    # [rad/s²] (the acceleration limits' defaults are the robot YAML's joint_limits)
