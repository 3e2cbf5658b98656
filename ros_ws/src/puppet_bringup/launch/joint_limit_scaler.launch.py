"""``ros2 launch puppet_bringup joint_limit_scaler.launch.py``: joint_limit_scaler alone.

    ros2 launch puppet_bringup joint_limit_scaler.launch.py [params_file:=FILE] [namespace:=NS]

One node, ``joint_limit_scaler`` of ``limit_filters``, with its parameter file (default: the
installed ``share/limit_filters/config/joint_limit_scaler.yaml``), optionally in a namespace.
"""


def generate_launch_description():
    from puppet_bringup.ros_launch import stage_launch_description

    return stage_launch_description('joint_limit_scaler')
