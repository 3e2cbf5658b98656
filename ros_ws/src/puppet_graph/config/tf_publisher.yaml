# Parameters of `ros2 run puppet_graph tf_publisher --ros-args --params-file tf_publisher.yaml`.
tf_publisher:
  ros__parameters:
    performer: true   # the performer's tree too (performer/<segment>, 1.5 m beside the robot)
