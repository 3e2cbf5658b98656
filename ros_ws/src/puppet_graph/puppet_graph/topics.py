"""The graph's topics (SPEC §3): the one table that every node, the recorder, the
orchestrator, the launch files, the report and the benchmarks read (no ROS here).

Names are relative, so a namespace or a remapping moves the whole graph; a bag records them
absolute (:func:`in_bag`). ``tests/test_topic_table.py`` fails if a module outside this one
spells a topic name.
"""

from __future__ import annotations

#: The performer's channel values (``replay``, ``bag_replay`` → ``ik_mapper``).
HUMAN_JOINT_STATES = 'human/joint_states'
#: The performer's skeleton as a URDF (latched).
HUMAN_DESCRIPTION = 'human/robot_description'
#: Trial start/end events (:mod:`puppet_graph.trial`).
TRIAL_EVENTS = 'trial/events'
#: To a serving replay: play this trial (not recorded).
TRIAL_REQUESTS = 'trial/requests'
#: A serving replay's answer once it has played a request (not recorded).
TRIAL_REQUEST_STATUS = 'trial/request_status'
#: The robot's joint angles, retargeted (``ik_mapper`` → ``joint_limit_scaler``).
RETARGETED = 'retarget/joint_states'
#: Inside the position limits (``joint_limit_scaler`` → ``velocity_limiter``).
POSITION_LIMITED = 'limits/position/joint_states'
#: Inside the velocity limits too: the robot command (``velocity_limiter`` → ``db_sim``).
ROBOT_COMMAND = 'limits/velocity/joint_states'
#: What the robot did (``db_sim`` → ``learner``).
ROBOT_STATE = 'db/joint_states'
#: The learned feedforward torque for the next trial (``learner`` → ``db_sim``).
FEEDFORWARD = 'feedforward/effort'
#: The robot's URDF (latched; ``ik_mapper`` and ``db_sim`` publish the same one).
ROBOT_DESCRIPTION = 'robot_description'
#: The robot's and the performer's link transforms, derived by ``record`` into each bag
#: (:mod:`puppet_graph.tf_frames`; absolute, as tf2 names them).
TF = '/tf'
TF_STATIC = '/tf_static'

#: The Foxglove live view's WebSocket port (``live_view``; the Foxglove app's default).
LIVE_VIEW_PORT = 8765

JOINT_STATE = 'sensor_msgs/msg/JointState'
STRING = 'std_msgs/msg/String'
TF_MESSAGE = 'tf2_msgs/msg/TFMessage'

#: The recorded topics and their types, recorded by default.
GRAPH_TOPICS: dict[str, str] = {
    HUMAN_JOINT_STATES: JOINT_STATE,
    HUMAN_DESCRIPTION: STRING,
    TRIAL_EVENTS: STRING,
    RETARGETED: JOINT_STATE,
    POSITION_LIMITED: JOINT_STATE,
    ROBOT_COMMAND: JOINT_STATE,
    ROBOT_STATE: JOINT_STATE,
    FEEDFORWARD: JOINT_STATE,
    ROBOT_DESCRIPTION: STRING,
}
#: The descriptions: the latest one is kept for subscribers that join later.
LATCHED_TOPICS = frozenset({HUMAN_DESCRIPTION, ROBOT_DESCRIPTION})
#: The pipeline's joint streams, source first: one frame per performer frame on each.
STAGE_STREAMS = (HUMAN_JOINT_STATES, RETARGETED, POSITION_LIMITED, ROBOT_COMMAND, ROBOT_STATE)


def in_bag(topic: str) -> str:
    """The name a bag records ``topic`` under (absolute, in the root namespace)."""
    return '/' + topic.lstrip('/')
