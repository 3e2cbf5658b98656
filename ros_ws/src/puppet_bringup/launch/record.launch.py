"""``ros2 launch puppet_bringup record.launch.py``: record alone.

    ros2 launch puppet_bringup record.launch.py [params_file:=FILE] [namespace:=NS] \\
        [output_dir:=DIR]

One node, ``record`` of ``puppet_graph``, with its parameter file (default: the installed
``share/puppet_graph/config/record.yaml``), optionally in a namespace.
The other arguments, if given, set the parameter of that name; empty, they leave the file's
value.
"""


def generate_launch_description():
    from puppet_bringup.ros_launch import stage_launch_description

    return stage_launch_description('record')
