"""The robots the graph drives, as data: a URDF and a YAML of what a URDF cannot hold.

A robot is ``urdf/<name>.urdf`` with ``config/<name>_robot.yaml`` (:func:`.files.robot_files`).
``urdf/db.urdf`` is the Sarcos DB: the ROS ``robot_description``, and the file Pinocchio and
MuJoCo both load (:func:`.models.pinocchio_model`, :func:`.models.mujoco_model`).
``urdf/g1.urdf``, the Unitree G1, is written from its own MJCF (``scripts/urdf_from_mjcf.py``),
which MuJoCo simulates; the two are checked to be one rigid-body system.
``config/db_robot.yaml`` holds the servo gains, the actuator lag, the physics step, the
assessment joints, the singular 3-DOF joints, the velocity-filter stiffness and the joints'
acceleration limits (:func:`.robot_yaml.load_robot_config`). Joint limits use ros2_control's names
(:class:`.urdf.JointLimits`), SI units throughout: [rad], [rad/s], [rad/s²], [N·m], [s]. As in
ros2_control, position, velocity and effort limits come from the URDF's ``<limit>`` (which
has no acceleration attribute) and acceleration limits from a ``joint_limits`` parameter
section (``has_acceleration_limits``, ``max_acceleration``); :func:`.limits.load_limits` merges
both.

Another robot comes in the same way, as data: its URDF and a YAML of the same schema, by name
or passed by path to every loader here (the defaults are the DB's).

No module but :mod:`.models` imports MuJoCo or Pinocchio: the limits (:mod:`.limits`), the
URDF (:mod:`.urdf`) and the YAML (:mod:`.robot_yaml`) load with numpy and PyYAML alone.
"""
