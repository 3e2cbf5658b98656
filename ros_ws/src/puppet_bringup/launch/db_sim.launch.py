"""``ros2 launch puppet_bringup db_sim.launch.py``: db_sim alone.

    ros2 launch puppet_bringup db_sim.launch.py [params_file:=FILE] [namespace:=NS] \\
        [mode:=lockstep|live]

One node, ``db_sim`` of ``db_sim_robot``, with its parameter file (default: the installed
``share/db_sim_robot/config/db_sim.yaml``), optionally in a namespace.
The other arguments, if given, set the parameter of that name; empty, they leave the file's
value.
"""


def generate_launch_description():
    from puppet_bringup.ros_launch import stage_launch_description

    return stage_launch_description('db_sim')
