"""The whole graph of SPEC §3 and a source, each node with its package's parameter file.

    ros2 launch puppet_bringup puppet.launch.py file:=/abs/path/take.amc mode:=lockstep
    ros2 launch puppet_bringup puppet.launch.py source:=bag bag:=bags/reference/<bag>
    ros2 launch puppet_bringup puppet.launch.py source:=none mode:=live \\
        human_joint_states:=/your/joint_states
    ros2 launch puppet_bringup puppet.launch.py robot_driver:=none   # your robot driver
    ros2 launch puppet_bringup puppet.launch.py robot:=g1            # the Unitree G1
    ros2 launch puppet_bringup puppet.launch.py tf:=true             # /tf live (RViz, tf2)

``record``, ``ik_mapper``, ``joint_limit_scaler``, ``velocity_limiter``, ``db_sim`` (unless
``robot_driver:=none``) and ``learner`` — the nodes ``run_trials`` starts, with its overrides
for ``mode`` — and the source: ``replay`` (``source:=replay``, default), ``bag_replay``
(``source:=bag``) or none (``source:=none``). Every argument: ``--show-args``.
"""


def generate_launch_description():
    from puppet_bringup.ros_launch import puppet_launch_description

    return puppet_launch_description()
