"""``ros2 launch puppet_bringup replay.launch.py``: replay alone.

    ros2 launch puppet_bringup replay.launch.py [params_file:=FILE] [namespace:=NS] \\
        [file:=FILE] [iterations:=N] [rate_scale:=X]

One node, ``replay`` of ``mocap_bridge``, with its parameter file (default: the installed
``share/mocap_bridge/config/replay.yaml``), optionally in a namespace.
The other arguments, if given, set the parameter of that name; empty, they leave the file's
value.
"""


def generate_launch_description():
    from puppet_bringup.ros_launch import stage_launch_description

    return stage_launch_description('replay')
