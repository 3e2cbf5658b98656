"""``ros2 launch puppet_bringup ik_mapper.launch.py``: ik_mapper alone.

    ros2 launch puppet_bringup ik_mapper.launch.py [params_file:=FILE] [namespace:=NS]

One node, ``ik_mapper`` of ``retarget_core``, with its parameter file (default: the installed
``share/retarget_core/config/ik_mapper.yaml``), optionally in a namespace.
"""


def generate_launch_description():
    from puppet_bringup.ros_launch import stage_launch_description

    return stage_launch_description('ik_mapper')
