"""The node graph of SPEC §3 as data (no ROS here): which nodes, their parameter files, the
topics between them. ``run_trials`` (``ros_orchestrator``) and the launch files
(``launch/*.launch.py``) are both built from this, so they start the same graph.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from puppet_graph import topics
from puppet_graph.files import package_file


@dataclass(frozen=True)
class GraphNode:
    """One node of the graph.

    Attributes:
        package, executable: what ``ros2 run`` starts; the node is named ``executable``.
        params_file: its parameter file, ``share/<package>/config/<params_file>``.
        subscribes, publishes: its topics (relative names, remappable).
        stage: a stage of the pipeline (not the source, the recorder or the learner).
    """

    package: str
    executable: str
    params_file: str
    subscribes: tuple[str, ...] = ()
    publishes: tuple[str, ...] = ()
    stage: bool = True
    events: bool = field(default=True)  # listens to trial events

    def config(self) -> Path:
        """The parameter file: installed, else the source tree's."""
        return package_file(self.package, Path('config') / self.params_file)


REPLAY = GraphNode(
    'mocap_bridge',
    'replay',
    'replay.yaml',
    subscribes=(topics.ROBOT_STATE,),  # with wait_for_robot (the launch file, lockstep)
    publishes=(topics.HUMAN_JOINT_STATES, topics.HUMAN_DESCRIPTION, topics.TRIAL_EVENTS),
    stage=False,
    events=False,
)
BAG_REPLAY = GraphNode(
    'mocap_bridge',
    'bag_replay',
    'bag_replay.yaml',
    publishes=(topics.HUMAN_JOINT_STATES, topics.HUMAN_DESCRIPTION, topics.TRIAL_EVENTS),
    stage=False,
    events=False,
)
RECORD = GraphNode(
    'puppet_graph',
    'record',
    'record.yaml',
    subscribes=(
        topics.HUMAN_JOINT_STATES,
        topics.HUMAN_DESCRIPTION,
        topics.TRIAL_EVENTS,
        topics.RETARGETED,
        topics.POSITION_LIMITED,
        topics.ROBOT_COMMAND,
        topics.ROBOT_STATE,
        topics.FEEDFORWARD,
        topics.ROBOT_DESCRIPTION,
    ),
    stage=False,
)
IK_MAPPER = GraphNode(
    'retarget_core',
    'ik_mapper',
    'ik_mapper.yaml',
    subscribes=(topics.HUMAN_JOINT_STATES, topics.HUMAN_DESCRIPTION, topics.TRIAL_EVENTS),
    publishes=(topics.RETARGETED, topics.ROBOT_DESCRIPTION),
)
JOINT_LIMIT_SCALER = GraphNode(
    'limit_filters',
    'joint_limit_scaler',
    'joint_limit_scaler.yaml',
    subscribes=(topics.RETARGETED, topics.TRIAL_EVENTS),
    publishes=(topics.POSITION_LIMITED,),
)
VELOCITY_LIMITER = GraphNode(
    'limit_filters',
    'velocity_limiter',
    'velocity_limiter.yaml',
    subscribes=(topics.POSITION_LIMITED, topics.TRIAL_EVENTS),
    publishes=(topics.ROBOT_COMMAND,),
)
DB_SIM = GraphNode(
    'db_sim_robot',
    'db_sim',
    'db_sim.yaml',
    subscribes=(topics.ROBOT_COMMAND, topics.FEEDFORWARD, topics.TRIAL_EVENTS),
    publishes=(topics.ROBOT_STATE, topics.ROBOT_DESCRIPTION),
)
LEARNER = GraphNode(
    'tracking_learner',
    'learner',
    'learner.yaml',
    subscribes=(topics.ROBOT_STATE, topics.ROBOT_COMMAND, topics.TRIAL_EVENTS),
    publishes=(topics.FEEDFORWARD,),
    stage=False,
)

#: Live TF of the robot and the performer (``run_trials --tf``): not in the graph by default.
TF_PUBLISHER = GraphNode(
    'puppet_graph',
    'tf_publisher',
    'tf_publisher.yaml',
    subscribes=(
        topics.ROBOT_DESCRIPTION,
        topics.ROBOT_STATE,
        topics.HUMAN_DESCRIPTION,
        topics.HUMAN_JOINT_STATES,
    ),
    publishes=(topics.TF, topics.TF_STATIC),
    stage=False,
    events=False,
)

#: The Foxglove live view (``run_trials --view``): not in the graph by default.
LIVE_VIEW = GraphNode(
    'puppet_graph',
    'live_view',
    'live_view.yaml',
    subscribes=(
        topics.ROBOT_DESCRIPTION,
        topics.ROBOT_STATE,
        topics.HUMAN_DESCRIPTION,
        topics.HUMAN_JOINT_STATES,
        topics.ROBOT_COMMAND,
    ),
    stage=False,
    events=False,
)

#: Every node but the source, in start order (sinks first, so nothing sent is unheard).
NODES = (RECORD, IK_MAPPER, JOINT_LIMIT_SCALER, VELOCITY_LIMITER, DB_SIM, LEARNER)


def graph_nodes(tf: bool = False, view: bool = False) -> tuple[GraphNode, ...]:
    """The nodes ``run_trials`` starts: :data:`NODES`, the live TF with ``tf`` and the
    Foxglove live view with ``view``."""
    return (*((TF_PUBLISHER,) if tf else ()), *((LIVE_VIEW,) if view else ()), *NODES)


def endpoints(nodes: tuple[GraphNode, ...] = NODES) -> dict[str, tuple[int, int]]:
    """topic → (publishers, subscribers) the nodes give the graph, latched topics excepted
    (their late joiners get the last message anyway)."""
    latched = topics.LATCHED_TOPICS
    out: dict[str, list[int]] = {}
    for node in nodes:
        for topic in node.publishes:
            out.setdefault(topic, [0, 0])[0] += 1
        for topic in node.subscribes:
            out.setdefault(topic, [0, 0])[1] += 1
    return {topic: (p, s) for topic, (p, s) in out.items() if topic not in latched}
