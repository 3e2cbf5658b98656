"""``ros2 launch puppet_bringup velocity_limiter.launch.py``: velocity_limiter alone.

    ros2 launch puppet_bringup velocity_limiter.launch.py [params_file:=FILE] [namespace:=NS]

One node, ``velocity_limiter`` of ``limit_filters``, with its parameter file (default: the
installed ``share/limit_filters/config/velocity_limiter.yaml``), optionally in a namespace.
"""


def generate_launch_description():
    from puppet_bringup.ros_launch import stage_launch_description

    return stage_launch_description('velocity_limiter')
