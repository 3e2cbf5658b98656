# `ros2 run tracking_learner learner --ros-args --params-file learner.yaml`
# db/joint_states (effort) -> feedforward/effort, one learned feedforward per trial label.
# The learning parameters are also the `learn` command's defaults (SPEC §2.4;
# tracking_learner/learning.py has the rule). The paper's rule alone is gain 1.0,
# lowpass_hz 0.0, actuator_lag_s 0.0, model_gain 0.0, identify_lag false (`learn --paper-rule`);
# on the simulated DB it does not converge (docs/assessment.md), these values do.
learner:
  ros__parameters:
    gain: 1.0                    # learning gain (0, 2)
    lowpass_hz: 9.0              # [Hz] zero-phase low-pass of the next feedforward, 0 = none
    actuator_lag_s: 0.02         # [s] the actuators' lag, 0 = learn from the applied torque
    model_gain: 0.8              # weight of the model term (mass matrix on the error), 0 = none
    identify_lag: true           # identify the lag from each trial (servo gains), not actuator_lag_s
    robot: db                    # the robot by name (db, g1); the *_file entries override its files
    robot_description_file: ''   # '' = the robot's URDF (mass matrix, damping)
    save_dir: ''                 # also save each learned feedforward as <trial>_<k>.npz here
