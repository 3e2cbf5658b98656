"""The node graph of SPEC §3 as data (no ROS here): which nodes, their parameter files, the
topics between them. ``run_trials`` (``ros_orchestrator``) and the launch files
(``launch/*.launch.py``) are both built from this, so they start the same graph.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ament_index_python.packages import get_package_share_directory

TRIAL_EVENTS = 'trial/events'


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
        """The installed parameter file."""
        share = Path(get_package_share_directory(self.package))
        return share / 'config' / self.params_file


REPLAY = GraphNode(
    'mocap_bridge',
    'replay',
    'replay.yaml',
    publishes=('human/joint_states', 'human/robot_description', TRIAL_EVENTS),
    stage=False,
    events=False,
)
BAG_REPLAY = GraphNode(
    'mocap_bridge',
    'bag_replay',
    'bag_replay.yaml',
    publishes=('human/joint_states', 'human/robot_description', TRIAL_EVENTS),
    stage=False,
    events=False,
)
RECORD = GraphNode(
    'mocap_bridge',
    'record',
    'record.yaml',
    subscribes=(
        'human/joint_states',
        'human/robot_description',
        TRIAL_EVENTS,
        'retarget/joint_states',
        'limits/position/joint_states',
        'limits/velocity/joint_states',
        'db/joint_states',
        'feedforward/effort',
        'robot_description',
    ),
    stage=False,
)
IK_MAPPER = GraphNode(
    'retarget_core',
    'ik_mapper',
    'ik_mapper.yaml',
    subscribes=('human/joint_states', 'human/robot_description', TRIAL_EVENTS),
    publishes=('retarget/joint_states', 'robot_description'),
)
JOINT_LIMIT_SCALER = GraphNode(
    'limit_filters',
    'joint_limit_scaler',
    'joint_limit_scaler.yaml',
    subscribes=('retarget/joint_states', TRIAL_EVENTS),
    publishes=('limits/position/joint_states',),
)
VELOCITY_LIMITER = GraphNode(
    'limit_filters',
    'velocity_limiter',
    'velocity_limiter.yaml',
    subscribes=('limits/position/joint_states', TRIAL_EVENTS),
    publishes=('limits/velocity/joint_states',),
)
DB_SIM = GraphNode(
    'db_sim_robot',
    'db_sim',
    'db_sim.yaml',
    subscribes=('limits/velocity/joint_states', 'feedforward/effort', TRIAL_EVENTS),
    publishes=('db/joint_states', 'robot_description'),
)
LEARNER = GraphNode(
    'tracking_learner',
    'learner',
    'learner.yaml',
    subscribes=('db/joint_states', 'limits/velocity/joint_states', TRIAL_EVENTS),
    publishes=('feedforward/effort',),
    stage=False,
)

#: Every node but the source, in start order (sinks first, so nothing sent is unheard).
NODES = (RECORD, IK_MAPPER, JOINT_LIMIT_SCALER, VELOCITY_LIMITER, DB_SIM, LEARNER)


def endpoints(nodes: tuple[GraphNode, ...] = NODES) -> dict[str, tuple[int, int]]:
    """topic → (publishers, subscribers) the nodes give the graph, latched topics excepted
    (their late joiners get the last message anyway)."""
    latched = {'human/robot_description', 'robot_description'}
    out: dict[str, list[int]] = {}
    for node in nodes:
        for topic in node.publishes:
            out.setdefault(topic, [0, 0])[0] += 1
        for topic in node.subscribes:
            out.setdefault(topic, [0, 0])[1] += 1
    return {topic: (p, s) for topic, (p, s) in out.items() if topic not in latched}
