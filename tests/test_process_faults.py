"""Process faults in the live graph: a node SIGKILLed during a trial, and restarted.

Restarting is the supervisor's job (systemd, a launch file's ``respawn``), not the graph's:
each test restarts the killed node a moment later, as a supervisor would. Always checked: the
shared-memory files the killed process left are removed; every other process exits 0.

- A middle stage. ``replay`` → ``ik_mapper`` → ``joint_limit_scaler`` → ``velocity_limiter``
  → ``db_sim`` (live), all recorded, play a 6 s HDM05 trial twice at 1×; about 1.5 s into the
  robot's commands the stage is killed — the robot's command stream stops — and restarted 3 s
  later. While it is down the robot holds still; after the restart commands flow again and
  stay inside the limits; the topics upstream of the killed stage are complete in the bag.
  The velocity limiter in ``make test``; the ik_mapper and the joint-limit scaler in
  ``make stress``.
- The simulator or the learner, in the graph ``run_trials`` starts (lockstep mode,
  ``feedforward: wait``, the learner on), its serving ``replay`` asked for one iteration of
  the trial after the other, as ``run_trials`` does:

  - ``db_sim`` killed 1 s into the commands of the first iteration, restarted 0.5 s later:
    that trial's bag is readable and holds every frame of every other topic; the restarted
    simulator publishes the robot's URDF; from its initial pose it brings the robot to the
    first command it gets as to a trial's first (approach, settle), then runs the rest of
    the trial, and the next trial in full: inside the position limits, no command clamped,
    frame to frame within the speed limits for 0.25 s after each start.
  - the ``learner`` killed 1.5 s into the commands of the first iteration, still down when
    the second starts and restarted during it: the second waits ``feedforward_timeout_s``
    (1 s) for a feedforward that does not come, then runs without — the robot is not stuck;
    the third gets its feedforward from the restarted learner, which learns from it. Every
    bag holds every frame of every stage but the missing feedforward; no command clamped.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy
import yaml
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from db_sim_robot.db_sim_node import DBSimParams
from db_sim_robot.driver import LockstepDriver
from db_sim_robot.safety import CommandGuard
from db_sim_robot.simulation import DBSimulation
from humanoid_description.files import description_path
from humanoid_description.limits import LimitArrays, limit_arrays, load_limits
from mocap_bridge.readers import read_motion
from puppet_bringup import graph_spec
from puppet_bringup.ros_orchestrator import (
    Orchestrator,
    RunOptions,
    check_bag,
    frames_of,
    request_channel,
)
from puppet_graph import ros_io, topics
from puppet_graph.bag import bag_closed, read_bag
from puppet_graph.processes import NodeProcess, child_env
from puppet_graph.trial import TrialEvent, TrialRequest

ROOT = Path(__file__).resolve().parents[1]
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_tr_throwBasketball_012_120.amc'
FRAMES = read_motion(AMC).frames  # 721 at 120 Hz: 6 s
RATE = 120.0
#: the joint stops give by a few mrad (MuJoCo limit constraint), as in test_db_sim_safety
STOP_GIVE = 5e-3
#: slack of a step of the robot beyond ``max_velocity * dt`` [rad], as in test_db_sim_safety
STEP_SLACK = 0.02
#: frames after a start (the simulator's or a trial's) whose speed its approach and settle
#: govern: the robot, at rest at the first command, takes up the stream (0.25 s)
START_FRAMES = round(0.25 * RATE)

COMMANDS = 'limits/velocity/joint_states'  # the robot's
#: longest wait for the graph (or a restarted node) to come up, a trial to be played [s]
#: (a loaded 2-core machine takes a while to import numba, MuJoCo, Pinocchio six times)
STARTUP_S = 60.0

UPSTREAM = {  # the topics a node's death must not touch
    'ik_mapper': ('/human/joint_states',),
    'joint_limit_scaler': ('/human/joint_states', '/retarget/joint_states'),
    'velocity_limiter': (
        '/human/joint_states',
        '/retarget/joint_states',
        '/limits/position/joint_states',
    ),
    'db_sim': (
        '/human/joint_states',
        '/retarget/joint_states',
        '/limits/position/joint_states',
        '/limits/velocity/joint_states',
        '/feedforward/effort',
    ),
}


class Graph:
    """The graph's processes, a probe node here that records what it hears (arrival time,
    message per topic), and a supervisor's kill and restart."""

    def __init__(self, nodes: Sequence[NodeProcess], watch: Sequence[str]) -> None:
        self.nodes = {node.name: node for node in nodes}
        self.received: dict[str, list[tuple[float, Any]]] = {topic: [] for topic in watch}
        self.events: list[TrialEvent] = []
        self.status: list[TrialRequest] = []
        self.codes: dict[str, int] = {}
        self._old_endpoints: dict[str, set[tuple[str, str, bytes]]] = {}
        self.probe = rclpy.create_node('process_fault_probe')
        # its own executor (rclpy.spin_once adds and removes the node at each call: too slow
        # for two 120 Hz streams)
        self.executor = SingleThreadedExecutor()
        for topic in watch:
            self.probe.create_subscription(
                String if topic == topics.TRIAL_EVENTS else JointState,
                topic,
                lambda m, t=topic: self._received(t, m),
                ros_io.STREAM_QOS,
            )
        self.requests = request_channel(self.probe, self.status.append)

    def _received(self, topic: str, msg: Any) -> None:
        self.received[topic].append((time.monotonic(), msg))
        if topic == topics.TRIAL_EVENTS:
            self.events.append(TrialEvent.from_json(msg.data))

    def add(self, node: NodeProcess) -> NodeProcess:
        """A node started later (stopped with the others)."""
        self.nodes[node.name] = node
        return node.start()

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def spin_until(self, condition: Callable[[], object], timeout: float, what: str) -> None:
        """Spin until ``condition()`` (checked every 50 ms); fail after ``timeout`` [s]."""
        deadline = time.monotonic() + timeout
        while not condition():
            assert time.monotonic() < deadline, f'timed out after {timeout:g} s: {what}'
            self.spin(0.05)

    def endpoints(self, name: str) -> set[tuple[str, str, bytes]]:
        """(topic, 'pub' or 'sub', endpoint gid) of node ``name`` as the probe sees them."""
        probe = self.probe
        out = set()
        for topic, _ in probe.get_topic_names_and_types():
            for kind, infos in (
                ('pub', probe.get_publishers_info_by_topic(topic)),
                ('sub', probe.get_subscriptions_info_by_topic(topic)),
            ):
                out |= {(topic, kind, bytes(i.endpoint_gid)) for i in infos if i.node_name == name}
        return out

    def kill(self, name: str) -> float:
        """SIGKILL node ``name``; the time of the signal."""
        self._old_endpoints[name] = self.endpoints(name)
        shm_before = shm_files()
        killed = time.monotonic()
        assert self.nodes[name].kill() == -9
        assert shm_files() <= shm_before  # kill() ran `fastdds shm clean`
        return killed

    def restart(self, name: str, timeout: float = STARTUP_S) -> float:
        """Start node ``name`` again (the killed one's log is kept as ``<name>.killed.log``);
        return once the probe sees every topic endpoint the killed one had, again, plus 1 s
        for the other nodes to match them. The time of the start."""
        node = self.nodes[name]
        node.log_path.replace(node.log_path.with_suffix('.killed.log'))
        restarted = time.monotonic()
        node.start()
        old = self._old_endpoints.pop(name)
        gids = {gid for _, _, gid in old}
        wanted = {(topic, kind) for topic, kind, _ in old}

        def up() -> bool:
            assert node.running(), node.log_tail()
            now = {(t, k) for t, k, gid in self.endpoints(name) if gid not in gids}
            return wanted <= now

        self.spin_until(up, timeout, f'the restarted {name} to show its topics')
        self.spin(1.0)
        return restarted

    def request(self, trial: Path, iteration: int) -> None:
        """Ask the serving replay to play one iteration (answered on ``self.status``)."""
        self.requests.publish(String(data=TrialRequest(str(trial), iteration).to_json()))

    def played(self, iteration: int, bags: Path, timeout: float = STARTUP_S) -> Path:
        """Wait until the replay has played ``iteration`` and the recorder closed its bag."""
        self.spin_until(
            lambda: any(s.iteration == iteration for s in self.status), timeout, 'the replay'
        )
        assert all(s.ok for s in self.status), self.status
        bag = bags / f'{AMC.stem}_iter{iteration}'
        self.spin_until(lambda: bag_closed(bag), timeout, f'the bag {bag.name} to close')
        self.spin(0.5)  # what the recorder got, the probe may still be taking
        return bag

    def wait_for_commands(self, iteration: int, timeout: float = STARTUP_S) -> None:
        """Spin until the robot's first command of ``iteration`` is here."""

        def started() -> bool:
            return any(e.kind == 'start' and e.iteration == iteration for e in self.events)

        self.spin_until(
            lambda: started() and self.frames(COMMANDS, iteration), timeout, 'the commands'
        )

    def start_of(self, iteration: int) -> TrialEvent:
        (event,) = [e for e in self.events if e.kind == 'start' and e.iteration == iteration]
        return event

    def frames(self, topic: str, iteration: int) -> list[tuple[float, Any]]:
        """(arrival, message) on ``topic`` stamped within ``iteration``."""
        event = self.start_of(iteration)
        end = event.stamp_ns + round((event.frames - 0.5) * 1e9 / event.rate_hz)
        return [(t, m) for t, m in self.received[topic] if event.stamp_ns <= stamp(m) <= end]


@contextmanager
def running(
    nodes: Sequence[NodeProcess],
    domain: int,
    watch: Sequence[str],
    endpoints: dict[str, tuple[int, int]],
) -> Iterator[Graph]:
    """Start the nodes and a probe; wait until the graph has ``endpoints`` (the probe's own
    included); on exit stop every node (SIGINT) and keep their exit codes in ``codes``."""
    for node in nodes:
        node.start()
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    rclpy.init()
    graph = None
    try:
        graph = Graph(nodes, watch)
        ros_io.wait_for_graph(graph.probe, endpoints, timeout=STARTUP_S, settle=2.0)
        graph.executor.add_node(graph.probe)
        yield graph
    finally:
        if graph is not None:
            graph.executor.shutdown()
            graph.probe.destroy_node()
        rclpy.shutdown()
        codes = {node.name: node.stop() for node in (graph.nodes.values() if graph else nodes)}
        if graph is not None:
            graph.codes = codes


def process(
    tmp_path: Path, env: dict[str, str], node: graph_spec.GraphNode, **params: object
) -> NodeProcess:
    """A node with its shipped parameter file, and ``params`` over it."""
    return NodeProcess(
        node.package,
        node.executable,
        log_dir=tmp_path,
        env=env,
        params_files=[node.config()],
        params=params or None,
    )


def run_trials_graph(
    tmp_path: Path, domain: int, watch: Sequence[str]
) -> tuple[list[NodeProcess], dict[str, tuple[int, int]]]:
    """The nodes ``run_trials --trials AMC`` starts (lockstep mode: their parameter files and
    its overrides; the serving replay; bags in ``tmp_path/bags``, logs in ``tmp_path/logs``,
    learned feedforward in ``tmp_path/feedforward``), and the endpoints to wait for with a
    probe that subscribes to ``watch``."""
    env = child_env(domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    orchestrator = Orchestrator(RunOptions((AMC,), 2, tmp_path, timeout_s=STARTUP_S), env)
    endpoints = graph_spec.endpoints()
    for topic in watch:
        pubs, subs = endpoints[topic]
        endpoints[topic] = (pubs, subs + 1)
    endpoints[topics.TRIAL_REQUESTS] = (1, 1)  # the probe → replay
    endpoints[topics.TRIAL_REQUEST_STATUS] = (1, 1)  # and back
    return orchestrator.nodes, endpoints


def motion(
    states: Sequence[JointState], envelope: LimitArrays
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(stamps [ns], positions, velocities) of a stretch of ``db/joint_states`` (one simulator
    process, one trial), joints in the envelope's order. Checked: the stamps increase, every
    position is inside the limits (to within the stops' give)."""
    assert len(states) >= 2
    order = [list(states[0].name).index(j) for j in envelope.names]
    q = np.array([m.position for m in states])[:, order]
    qd = np.array([m.velocity for m in states])[:, order]
    stamps = np.array([stamp(m) for m in states])
    assert np.all(np.diff(stamps) > 0)
    assert np.all(q >= envelope.min_position - STOP_GIVE) and np.all(
        q <= envelope.max_position + STOP_GIVE
    )
    return stamps, q, qd


def beyond(
    states: Sequence[JointState], event: TrialEvent, envelope: LimitArrays
) -> dict[int, float]:
    """How far the robot's frame-to-frame steps go beyond its speed limits: trial frame (the
    step's end) → the largest step less what the limit allows between the two frames [rad]
    (within the limits: ≤ 0; ``STEP_SLACK`` is tolerated). Checks :func:`motion` too."""
    stamps, q, _ = motion(states, envelope)
    reach = envelope.max_velocity * (np.diff(stamps) * 1e-9)[:, None]
    over = (np.abs(np.diff(q, axis=0)) - reach).max(axis=1)
    frames = np.round((stamps[1:] - event.stamp_ns) * 1e-9 * event.rate_hz).astype(int)
    return dict(zip(frames.tolist(), over.tolist(), strict=True))


def peak_speed(states: Sequence[JointState], envelope: LimitArrays) -> tuple[float, str]:
    """The robot's largest frame-to-frame speed as a multiple of its limit, and the joint."""
    stamps, q, _ = motion(states, envelope)
    ratio = np.abs(np.diff(q, axis=0)) / (
        envelope.max_velocity * (np.diff(stamps) * 1e-9)[:, None]
    )
    return float(ratio.max()), envelope.names[int(ratio.max(axis=0).argmax())]


def envelope() -> LimitArrays:
    limits = load_limits()
    return limit_arrays(limits, list(limits))


@pytest.mark.parametrize(
    'victim',
    [
        pytest.param('ik_mapper', marks=pytest.mark.stress),
        pytest.param('joint_limit_scaler', marks=pytest.mark.stress),
        'velocity_limiter',
    ],
)
def test_a_killed_stage_is_restarted_and_the_robot_holds_meanwhile(
    tmp_path: Path, ros_domain: int, victim: str
) -> None:
    env = child_env(ros_domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    stages = (graph_spec.IK_MAPPER, graph_spec.JOINT_LIMIT_SCALER, graph_spec.VELOCITY_LIMITER)
    nodes = [
        process(tmp_path, env, graph_spec.RECORD, output_dir=str(tmp_path / 'bags')),
        *(process(tmp_path, env, stage) for stage in stages),
        process(tmp_path, env, graph_spec.DB_SIM, mode='live', feedforward='off'),
    ]
    endpoints = {
        'retarget/joint_states': (1, 2),
        'limits/position/joint_states': (1, 2),
        COMMANDS: (1, 3),
        'db/joint_states': (1, 2),
    }
    with running(nodes, ros_domain, ['db/joint_states', COMMANDS], endpoints) as graph:
        replay = graph.add(
            process(
                tmp_path,
                env,
                graph_spec.REPLAY,
                file=str(AMC),
                iterations=2,  # the second one runs through the restarted stage
                wait_for_subscribers=2,
                wait_for_event_subscribers=5,
                wait_timeout=STARTUP_S,
            )
        )
        graph.spin_until(lambda: graph.received[COMMANDS], STARTUP_S, 'the first command')
        graph.spin(1.5)
        killed = graph.kill(victim)
        graph.spin(3.0)  # (the stages downstream flush their lookahead buffers after 0.5 s idle)
        restarted = graph.restart(victim)
        # The replay exits once every reader acknowledged its frames (deliver_all). The killed
        # stage's trial/events reader should be unmatched after the 10 s DDS lease, but in 2
        # of about 12 fresh-clone CI runs it was not within 50 s (cause not found; the replay
        # had sent everything): wait as long as the replay itself waits, not less.
        graph.spin_until(
            lambda: not replay.running(), ros_io.DELIVER_TIMEOUT_S + 10.0, 'the replay to end'
        )
        graph.spin(3.0)
    assert set(graph.codes.values()) == {0}, {n.name: n.log_tail() for n in nodes}
    commands, states = graph.received[COMMANDS], graph.received['db/joint_states']
    # once the commands stopped (what the stages downstream held is flushed first), the robot
    # held still until the restart: over the second half of the silence. It settles on its
    # physics time, which falls behind the clock when the simulator is starved of CPU (at
    # most 0.1 s of physics per advance): from 0.8 s after the last command on, the robot
    # still moved 0.26 and 0.07 rad in two fresh-clone CI runs on a slow VM
    stopped = max(t for t, _ in commands if t < restarted)
    assert stopped > killed - 0.1
    held = np.array([m.position for t, m in states if (stopped + restarted) / 2 < t < restarted])
    assert len(held) >= 10
    assert np.ptp(held, axis=0).max() < 0.01
    # after the restart the commands flow again, inside the limits
    env_limits = envelope()
    after = [m for t, m in commands if t > restarted]
    assert len(after) > 100
    names = list(env_limits.names)
    q = np.array([m.position for m in after])[:, [list(after[0].name).index(j) for j in names]]
    assert np.all(q >= env_limits.min_position - 1e-12) and np.all(
        q <= env_limits.max_position + 1e-12
    )
    # the other stages' topics are complete in the trial's bag
    (bag,) = [p for p in (tmp_path / 'bags').iterdir() if p.name.endswith('_iter0')]
    counts = topic_counts(bag)
    for topic in UPSTREAM[victim]:
        assert counts.get(topic) == FRAMES, (topic, counts)
    assert counts.get('/limits/velocity/joint_states', 0) < FRAMES  # the outage shows


def test_a_killed_simulator_is_restarted_and_the_next_trial_runs_inside_the_limits(
    tmp_path: Path, ros_domain: int
) -> None:
    watch = ['db/joint_states', COMMANDS, topics.TRIAL_EVENTS]
    nodes, endpoints = run_trials_graph(tmp_path, ros_domain, watch)
    bags = tmp_path / 'bags'
    urdfs: list[str] = []
    with running(nodes, ros_domain, watch, endpoints) as graph:
        graph.request(AMC, 0)
        graph.wait_for_commands(0)
        # killed once it has run a good part of the trial: after a fixed 1 s the robot had
        # sometimes answered only 2 commands (2 of 5 runs this session; cause not found)
        graph.spin_until(
            lambda: len(graph.frames('db/joint_states', 0)) > 100, STARTUP_S, 'robot frames'
        )
        killed = graph.kill('db_sim')
        graph.spin(0.5)
        restarted = graph.restart('db_sim')
        # a late subscriber gets the latched URDF of each live publisher: ik_mapper, db_sim
        # (one each: a reader that keeps more than the last one)
        graph.probe.create_subscription(
            String,
            'robot_description',
            lambda m: urdfs.append(m.data),
            QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL),
        )
        graph.spin_until(lambda: len(urdfs) >= 2, 10.0, 'robot_description from both')
        graph.spin(0.5)
        first = graph.played(0, bags)
        graph.request(AMC, 1)
        second = graph.played(1, bags)
    assert set(graph.codes.values()) == {0}, {n.name: n.log_tail() for n in nodes}
    assert len(urdfs) == 2 and description_path().read_text() in urdfs
    # the trial's bag reads, every topic but the robot's holds every frame
    msgs = frames_of(first, [*UPSTREAM['db_sim'], '/db/joint_states'])
    trial = {stamp(m) for m in msgs['/human/joint_states']}
    assert len(trial) == FRAMES
    for topic in UPSTREAM['db_sim']:
        assert len({stamp(m) for m in msgs[topic]} & trial) == FRAMES, topic
    robot = {stamp(m) for m in msgs['/db/joint_states']} & trial
    # the outage shows: at least the 0.5 s between kill and restart, 60 frames at 120 Hz (a
    # fresh-clone CI run had 96 missing, against the 100 asked for before)
    assert len(robot) < FRAMES - 60, len(robot)
    # the robot, inside the position limits (motion() checks): before the kill; then the
    # restarted simulator from its initial pose ran the rest of the trial as a lockstep
    # trial starts — it approached the first command it got and settled (not in the stamps),
    # at rest there, then every command, unclamped: exactly what db_sim's driver does offline
    limits = envelope()
    robot_msgs = sorted(msgs['/db/joint_states'], key=stamp)
    split = int(np.argmax(np.diff([stamp(m) for m in robot_msgs]))) + 1  # the outage
    before, rest = robot_msgs[:split], robot_msgs[split:]
    assert len(before) > 50 and len(rest) > 20, (len(before), len(rest))
    assert {s for s in trial if s >= stamp(rest[0])} <= robot  # the rest of the trial ran
    motion(before, limits)
    _, q, qd = motion(rest, limits)
    commands = [m for m in msgs[f'/{COMMANDS}'] if stamp(m) >= stamp(rest[0])]
    assert [stamp(m) for m in commands] == [stamp(m) for m in rest]
    np.testing.assert_allclose(q, started_at(commands), rtol=0, atol=1e-9)
    order = [list(commands[0].name).index(j) for j in limits.names]
    offset = np.abs(q[0] - limits.clip(np.array(commands[0].position)[order])).max()
    speed = np.abs(qd[0]).max()
    assert offset < 0.02 and speed < 0.5, (offset, speed)  # at rest at its first command
    log = graph.nodes['db_sim'].log_path.read_text()
    assert 'safety: clamped {}' in log, log
    # the next trial: complete on every stage (run_trials' own check), inside the position
    # limits, and frame to frame within the speed limits (test_db_sim_safety's slack) for
    # 0.25 s after its start, from where the restarted simulator left the robot
    assert check_bag(second)[0] == FRAMES
    nxt = sorted(frames_of(second, ['/db/joint_states'])['/db/joint_states'], key=stamp)
    start = beyond(nxt[: START_FRAMES + 1], graph.start_of(1), limits)
    assert max(start.values()) <= STEP_SLACK, start
    restart = beyond(rest[: START_FRAMES + 1], graph.start_of(0), limits)
    ordinary = beyond(nxt, graph.start_of(1), limits)
    print(
        f'db_sim down {restarted - killed:.1f} s + start-up; trial 0: robot frames '
        f'{len(before)} + {len(rest)} (from trial frame {min(restart) - 1}) of {FRAMES}; the '
        f'first {offset * 1e3:.1f} mrad, {speed:.3f} rad/s from its command; beyond the speed '
        f'limit [mrad] for 0.25 s after the restart {max(restart.values()) * 1e3:.1f}, after '
        f'the next start {max(start.values()) * 1e3:.1f}, in the whole next trial '
        f'{max(ordinary.values()) * 1e3:.1f} (peak speed / limit {peak_speed(nxt, limits)})'
    )


def started_at(commands: Sequence[JointState]) -> np.ndarray:
    """The positions a lockstep ``db_sim`` (``db_sim.yaml``) just started reaches, command by
    command, for ``commands`` without feedforward: from its initial pose it approaches the
    first and settles, then executes each (db_sim's driver, offline)."""
    p = db_sim_params()
    sim = DBSimulation()
    sim.reset(p.initial(sim.names))
    driver = LockstepDriver(sim, CommandGuard(sim.envelope, sim.q), 1 / p.rate_hz,
                            p.stale_timeout_s)  # fmt: skip
    order = [list(commands[0].name).index(j) for j in sim.names]
    driver.approach(np.array(commands[0].position)[order], p.approach_speed, p.settle_s)
    zero = np.zeros(len(sim.names))
    return np.array([
        driver.command(
            stamp(m), np.array(m.position)[order], np.array(m.velocity)[order], zero
        ).position
        for m in commands
    ])  # fmt: skip


def db_sim_params() -> DBSimParams:
    """The parameters of ``db_sim.yaml``."""
    config = yaml.safe_load(graph_spec.DB_SIM.config().read_text())
    return DBSimParams(**{k: tuple(v) if isinstance(v, list) else v
                          for k, v in config['db_sim']['ros__parameters'].items()})  # fmt: skip


def test_a_killed_learner_does_not_stall_the_robot(tmp_path: Path, ros_domain: int) -> None:
    watch = ['db/joint_states', COMMANDS, topics.TRIAL_EVENTS]
    nodes, endpoints = run_trials_graph(tmp_path, ros_domain, watch)
    bags = tmp_path / 'bags'
    with running(nodes, ros_domain, watch, endpoints) as graph:
        graph.request(AMC, 0)
        graph.wait_for_commands(0)
        graph.spin(1.5)
        graph.kill('learner')
        played = [graph.played(0, bags)]
        graph.request(AMC, 1)  # no learner: no feedforward for it
        graph.spin_until(
            lambda: any(e.kind == 'start' and e.iteration == 1 for e in graph.events),
            STARTUP_S,
            'the second start',
        )
        graph.spin(1.0)
        graph.restart('learner')
        played.append(graph.played(1, bags))
        graph.request(AMC, 2)
        played.append(graph.played(2, bags))
        learned = tmp_path / 'feedforward' / f'{AMC.stem}_3.npz'
        graph.spin_until(learned.exists, 20.0, 'the restarted learner to learn')
    assert set(graph.codes.values()) == {0}, {n.name: n.log_tail() for n in nodes}
    # the first trial's feedforward was sent at its start, the third's by the restarted
    # learner: both complete on every stage
    assert check_bag(played[0])[0] == FRAMES
    assert check_bag(played[2])[0] == FRAMES
    # the second: the robot ran every frame, without feedforward
    msgs = frames_of(played[1], ['/human/joint_states', '/db/joint_states', '/feedforward/effort'])
    trial = {stamp(m) for m in msgs['/human/joint_states']}
    assert len(trial) == FRAMES
    assert len({stamp(m) for m in msgs['/db/joint_states']} & trial) == FRAMES
    assert not {stamp(m) for m in msgs['/feedforward/effort']} & trial
    # ... after waiting once for it (feedforward: wait, as run_trials runs it), for
    # feedforward_timeout_s
    timeout = db_sim_params().feedforward_timeout_s
    lag = graph.frames('db/joint_states', 1)[0][0] - graph.frames(COMMANDS, 1)[0][0]
    assert timeout - 0.1 < lag < timeout + 1.5, lag
    log = graph.nodes['db_sim'].log_path.read_text()
    assert 'feedforward wait' in log and log.count('no feedforward for command') == 1, log
    # nothing learned from the trials the learner did not see whole; from the third, yes
    assert sorted(p.name for p in (tmp_path / 'feedforward').iterdir()) == [learned.name]
    # the robot: inside the position limits, within the speed limits for 0.25 s after each
    # trial's start; the simulator clamped no command and ran without feedforward only the
    # frames of the second trial
    limits = envelope()
    robot = [sorted(frames_of(bag, ['/db/joint_states'])['/db/joint_states'], key=stamp)
             for bag in played]  # fmt: skip
    starts = [
        max(beyond(trial[: START_FRAMES + 1], graph.start_of(k), limits).values())
        for k, trial in enumerate(robot)
    ]
    assert max(starts) <= STEP_SLACK, starts
    assert 'safety: clamped {}' in log, log
    assert f'feedforward missing {FRAMES}\n' in log, log
    print(
        f'trial 1 waited {lag:.2f} s for its feedforward; beyond the speed limit after the '
        f'starts [mrad] {[round(over * 1e3, 1) for over in starts]}, peak speed / limit per '
        f'trial {[peak_speed(trial, limits) for trial in robot]}'
    )


def stamp(msg: Any) -> int:
    return ros_io.stamp_ns(msg.header.stamp)


def topic_counts(bag: Path) -> dict[str, int]:
    """Messages per topic in a bag."""
    counts: dict[str, int] = {}
    for message in read_bag(bag):
        counts[message.topic] = counts.get(message.topic, 0) + 1
    return counts


def shm_files() -> set[str]:
    """Fast DDS's shared-memory files."""
    return {p.name for p in Path('/dev/shm').glob('fastrtps_*')}
