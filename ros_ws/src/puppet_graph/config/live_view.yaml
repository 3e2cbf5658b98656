# Parameters of `ros2 run puppet_graph live_view --ros-args --params-file live_view.yaml`.
live_view:
  ros__parameters:
    host: 127.0.0.1   # this machine only; 0.0.0.0 opens the view to the network (logged)
    port: 8765        # the Foxglove app's default; 0 = any free port (logged)
    performer: true   # the performer's tree too (performer/<segment>, 1.5 m beside the robot)
