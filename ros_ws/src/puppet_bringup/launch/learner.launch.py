"""``ros2 launch puppet_bringup learner.launch.py``: learner alone.

    ros2 launch puppet_bringup learner.launch.py [params_file:=FILE] [namespace:=NS] \\
        [save_dir:=DIR]

One node, ``learner`` of ``tracking_learner``, with its parameter file (default: the installed
``share/tracking_learner/config/learner.yaml``), optionally in a namespace.
The other arguments, if given, set the parameter of that name; empty, they leave the file's
value.
"""


def generate_launch_description():
    from puppet_bringup.ros_launch import stage_launch_description

    return stage_launch_description('learner')
