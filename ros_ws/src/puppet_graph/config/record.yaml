# Parameters of `ros2 run puppet_graph record --ros-args --params-file record.yaml`.
record:
  ros__parameters:
    output_dir: bags          # one bag folder per trial: <trial>_iter<k>/
    topics: []                # [] = the graph's topics (SPEC §3); entries 'name' or 'name:pkg/msg/Type'
    end_grace_s: 2.0          # [s] a trial's bag closes when every stream holds the trial's frames,
                              # or (a stream lost frames) this long after the last message
    idle_timeout_s: 2.0       # a bag of a source without trial events closes after this idle time [s]
    flush_period_s: 0.25      # longest a message waits before it is on disk = the most a SIGKILL loses [s]
    tf: true                  # /tf and /tf_static in each bag: the robot's executed links and the performer's
