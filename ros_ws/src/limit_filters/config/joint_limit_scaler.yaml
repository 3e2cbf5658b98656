# `ros2 run limit_filters joint_limit_scaler --ros-args --params-file joint_limit_scaler.yaml`
# retarget/joint_states -> limits/position/joint_states (SPEC §2.2)
joint_limit_scaler:
  ros__parameters:
    robot_description_file: ''   # '' = the DB's URDF (db_sim_robot/urdf/db.urdf)
    robot_config_file: ''        # '' = db_sim_robot/config/db_robot.yaml
    joints: []                   # [] = every joint of the description
    margin: 0.2                  # expansion of each excursion, fraction of its length
    default_mode: local          # local | global | clamp | coupled
    modes: []                    # per joint, e.g. ['L_EB:clamp']
    coupled_groups: []           # e.g. ['L_SFE,L_SAA,L_HR']
    lookahead_s: 0.25            # [s] the latency this node adds
    rate_hz: 120.0               # [Hz] until a trial start event gives the rate
    recovery_s: 0.25             # [s] streaming fallback: scale recovery time
    idle_timeout_s: 0.75         # [s] flush the buffer after this long without input (more
                                 # than ik_mapper's 0.5 s: its idle flush comes first)
    # Limits can be tightened (never widened) in ros2_control's words, e.g.:
    # joint_limits.L_EB.max_position: 1.9
