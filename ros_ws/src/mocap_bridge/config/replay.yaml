# Parameters of `ros2 run mocap_bridge replay --ros-args --params-file replay.yaml`.
# Paths are relative to the working directory (use absolute paths in your own files).
replay:
  ros__parameters:
    file: data/mocap/hdm05/amc/rotateArmsBothBackward1Reps/HDM_bd_rotateArmsBothBackward1Reps_001_120.amc
    serve: false               # true: play each request on trial/requests instead of file
    asf: ''                    # '' = find HDM_bd.asf by the file name
    rate_scale: 1.0            # replay speed; .inf = as fast as possible
    iterations: 1
    first_iteration: 0         # iteration index of the first one (in events and bag names)
    loop: false
    start_delay: 0.0           # [s]
    performer_lead: 0.5        # [s] a new performer's URDF before its first frame (the stages set it up)
    iteration_pause: 0.5       # [s]
    wait_for_robot: 0.0        # [s] at most, for db/joint_states to reach the last frame before the next iteration (0 = no wait)
    trial: ''                  # '' = the file's stem
    frame_id: world
    wait_for_subscribers: 0    # start when this many subscribers match human/joint_states and the URDF
    wait_for_event_subscribers: -1  # the same for trial/events (every buffering stage); -1 = as above
    wait_timeout: 10.0         # [s]
    exit_when_done: true
    length_unit: 0.0           # BVH metres per unit; 0 = infer
    max_gap_s: 0.1             # C3D: longest marker gap filled [s]
