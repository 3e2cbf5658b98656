# `ros2 run limit_filters joint_limit_scaler --ros-args --params-file joint_limit_scaler.yaml`
# retarget/joint_states -> limits/position/joint_states (SPEC §2.2)
joint_limit_scaler:
  ros__parameters:
    robot: db                    # the robot by name (db, g1); the *_file entries override its files
    robot_description_file: ''   # '' = the robot's URDF (humanoid_description/urdf/<robot>.urdf)
    robot_config_file: ''        # '' = humanoid_description/config/<robot>_robot.yaml
    joints: []                   # [] = every joint of the description
    margin: 0.2                  # expansion of each excursion, fraction of its length
    default_mode: local          # local | global | clamp | coupled
    modes: []                    # per joint, e.g. ['L_EB:clamp']
    coupled_groups: []           # e.g. ['L_SFE,L_SAA,L_HR']
    latency_budget_s: 0.75       # [s] the chain's lookahead budget, performer frame -> robot
                                 # command: ik_mapper, joint_limit_scaler and velocity_limiter
                                 # share it (puppet_graph/latency_budget.py). 0.75 = profile
                                 # fidelity, 0.15 = live (give all three the same value)
    lookahead_s: -1.0            # [s] -1 = this node's share of the budget; >= 0 overrides it
    rate_hz: 120.0               # [Hz] until a trial start event gives the rate
    recovery_s: 0.25             # [s] streaming fallback: its factor rises from 0 to 1 in
                                 # at least this, once the input is back inside the limits
    idle_timeout_s: 0.75         # [s] flush the buffer after this long without input (more
                                 # than ik_mapper's 0.5 s: its idle flush comes first)
    repair_self_collision: true  # move frames that sink one link into another out (Jacobian)
    # Limits can be tightened (never widened) in ros2_control's words, e.g.:
    # joint_limits.L_EB.max_position: 1.9
