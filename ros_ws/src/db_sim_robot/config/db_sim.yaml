# `ros2 run db_sim_robot db_sim --ros-args --params-file db_sim.yaml`
# limits/velocity/joint_states (+ feedforward/effort) -> db/joint_states, robot_description
db_sim:
  ros__parameters:
    mode: lockstep               # lockstep: physics per command frame by stamp; live: own clock
    robot: db                    # the robot by name (db, g1); the *_file entries override its files
    robot_description_file: ''   # '' = the robot's URDF
    robot_config_file: ''        # '' = humanoid_description/config/<robot>_robot.yaml (gains, lag, step)
    rate_hz: 120.0               # [Hz] nominal command rate (a stream's first frame)
    stale_timeout_s: 0.1         # [s] without a command for this long the robot holds
    feedforward: optional        # off | optional | wait (lockstep: wait for each frame's)
    feedforward_timeout_s: 1.0   # [s] longest wait for a command's feedforward
    initial_position: []         # e.g. ['L_EB:0.5'] [rad]; others 0
    hold_publish_hz: 50.0        # [Hz] live mode: state frames while holding (0 = none)
    live_tick_s: 0.005           # [s] live mode: the physics catches up with the clock this often
    approach_speed: 0.5          # lockstep: move to a trial's first frame at this fraction of
                                 # the speed limits, then rest (0 = no move)
    settle_s: 0.5                # [s] lockstep: rest at a trial's first frame
    plant_mismatch: exact        # exact | realistic | a YAML file: the plant differs from the description
    self_collision: true         # refuse (hold) commands that sink one link into another
    self_collision_margin_m: 0.005  # [m] interpenetration tolerated
