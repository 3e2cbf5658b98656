# Parameters of `ros2 run mocap_bridge record --ros-args --params-file record.yaml`.
record:
  ros__parameters:
    output_dir: bags          # one bag folder per trial: <trial>_iter<k>/
    topics: []                # [] = the graph's topics (SPEC §3); entries 'name' or 'name:pkg/msg/Type'
    end_grace_s: 0.5          # [s] a trial's bag closes after its end event once this long passes without a message
    idle_timeout_s: 2.0       # a bag of a source without trial events closes after this idle time [s]
    flush_period_s: 0.25      # longest a message waits before it is on disk = the most a SIGKILL loses [s]
