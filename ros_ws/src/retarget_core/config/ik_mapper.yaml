# `ros2 run retarget_core ik_mapper --ros-args --params-file ik_mapper.yaml`
# human/joint_states + human/robot_description -> retarget/joint_states (SPEC §2.1)
ik_mapper:
  ros__parameters:
    robot: db                    # the robot by name (db, g1); the *_file entries override its files
    robot_description_file: ''    # '' = the robot map's URDF
    robot_map_file: ''            # '' = retarget_core/config/robots/<robot>.yaml
    skeleton_map_file: ''         # '' = the shipped map that fits the performer's segments
    singular_threshold_deg: 10.0  # [deg] shoulder singular-region half width
    latency_budget_s: 0.75        # [s] the chain's lookahead budget, performer frame -> robot
                                  # command: ik_mapper, joint_limit_scaler and velocity_limiter
                                  # share it (puppet_graph/latency_budget.py). 0.75 = profile
                                  # fidelity, 0.15 = live (give all three the same value)
    lookahead_s: -1.0             # [s] -1 = this node's share of the budget; >= 0 overrides it
    kinematics_delay_s: 0.004     # [s] a frame that released the one due waits this long for
                                  # its kinematics (<= half a period): downstream goes first
    rate_hz: 120.0                # [Hz] until a trial start event gives the rate
    idle_timeout_s: 0.5           # [s] flush the buffer after this long without input
    hold_s: 2.0                   # [s] frames wait this long for their performer's URDF
    publish_robot_description: true  # the robot's URDF on robot_description (transient local)
