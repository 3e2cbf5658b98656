"""``db_sim``: ``limits/velocity/joint_states`` (+ ``feedforward/effort``) → ``db/joint_states``.

The simulated DB (``simulation``) driven by the command stream (``driver``), behind the
command guard (``safety``). ``db/joint_states`` carries position [rad], velocity [rad/s] and
effort = the torque applied [N·m]; the robot's URDF is published on ``robot_description``.

- ``mode: lockstep`` — the physics advances per command frame by its stamp; each output
  frame is the state reached at the command's stamp and carries it. At a trial's first
  frame (and at the first frame a simulator gets before any trial start: one restarted
  mid-trial) the robot first moves to it (at ``approach_speed`` times its speed limits) and
  settles (``settle_s``) — simulated time before the trial, as a real robot is brought to
  its start posture — so every iteration of a trial starts at rest at the same pose; the
  wall time between trials is not simulated, so a run of trials is deterministic whatever
  the replay speed.
- ``mode: live`` — the physics runs on the node's clock at the physics rate with the latest
  command held, catching up with the clock ``live_tick_s`` after each command and every
  ``live_tick_s`` after that; an output frame follows the first physics step after each
  command, taken when the command arrives, and while the robot holds, one every
  ``1 / hold_publish_hz``.

What a live stamp means: **command time**, the time base of the frames the robot is sent. A
frame answering a command carries that command's stamp (the state the robot reached one physics
step after the command came), so the recorder, the learner and ``run_trials`` pair robot frames
with commands by stamp exactly as in lockstep. A hold frame carries the last command's stamp
plus the robot's clock time since it began to hold (``stale_timeout_s`` after that command
came): command time runs on with the robot's clock while no command comes, offset from it by
the chain's latency. Before the first command there is no command time yet, and no hold frame
(a source's stamps need not be the node's clock: a recorded bag is played with its own). So
``db/joint_states`` stamps strictly increase: a hold frame is published only when its stamp is
past the last one sent, and never within the stamps of a trial whose frames are still expected
(from its start event until its frames are all answered): the trial's own commands fill that
span — unless the robot has held for :data:`STALL_S` after the trial's commands had begun (the
chain stalled), when its state goes out again. A command whose stamp is not past a hold frame
already sent (a stream whose chain stalled mid-trial beyond its trial's announced frames, or
without trial events, while its source ran on) still drives the robot and its frame is
published (pairing by stamp needs it): that break of the order is logged and counted
(``stamps_behind_hold``, in the log at exit).

The output is paced as every stage's (:class:`puppet_graph.ros_io.StageNode`): commands come
at the frame rate (the stages before pace their end-of-trial flushes) and each is answered
by one frame; a backlog — answers a live tick reports together, commands that waited for
their feedforward — goes out at most at ``ros_io.CATCH_UP_RATE`` times the command rate, so
a reader with ROS's default QoS (keep last 10) loses no frame. Commands of the last trial
that come after the next trial's start (sent at once by a stage when that trial starts) are
answered as such: they do not count as the new trial's.

Feedforward frames are matched to commands by stamp (the learner stamps them in trial time).
``feedforward: wait`` (lockstep) holds each command until its feedforward frame is there, at
most ``feedforward_timeout_s`` (then the trial runs without: counted and logged);
``optional`` uses what has arrived; ``off`` ignores the topic.

Safety, always on: commands outside the position or speed limits are clamped (counted per
reason and joint); NaN, malformed or out-of-order frames, and frames beyond the sanity ranges
(``ros_io.MAX_ABS_JOINT_ANGLE``, ``_VELOCITY``, ``_EFFORT``) are dropped (counted); without a
command for ``stale_timeout_s`` the robot holds (gravity fed forward): in lockstep where it is,
in live mode at its last setpoint (``driver.LiveDriver``).
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from humanoid_description.collision import MARGIN_M
from humanoid_description.files import DEFAULT_ROBOT, robot_files
from humanoid_description.robot_yaml import load_robot_config
from puppet_graph import ros_io, topics
from puppet_graph.joint_stream import Dropped, JointFrameChecker
from puppet_graph.param_spec import check_ranges, ranged
from puppet_graph.trial import TrialEvent

from .driver import LiveDriver, LockstepDriver
from .errors import SimulationError
from .plant import load_mismatch
from .safety import CommandGuard
from .simulation import DBSimulation

MODES = ('lockstep', 'live')
FEEDFORWARD_MODES = ('off', 'optional', 'wait')


#: Sanity bound of ``rate_hz`` [Hz]: more is no command rate (a typo, not a setting).
MAX_RATE_HZ = ros_io.MAX_RATE_HZ
#: A hold this long inside a trial's stamps [s] is a stall (a stage of the chain died or hangs),
#: not the wait for the trial's next command: hold frames go out again, so the robot's state
#: is seen while it holds (at the price of commands behind them when the chain comes back:
#: published, counted as ``stamps_behind_hold``).
STALL_S = 0.5


@dataclass(frozen=True)
class DBSimParams:
    """Parameters of the ``db_sim`` node.

    Attributes:
        mode: ``lockstep`` (physics per command frame, by stamps) or ``live`` (own clock).
        robot: the robot by name (``db``, ``g1``: humanoid_description's files); the two
            ``*_file`` parameters below override them.
        robot_description_file: the robot's URDF ('' = the robot's).
        robot_config_file: gains, lag, time step ('' = the robot's ``<robot>_robot.yaml``).
        rate_hz: nominal command rate [Hz]: lockstep gives a stream's first frame 1/rate; at
            most :data:`MAX_RATE_HZ`.
        stale_timeout_s: without a command for this long the robot holds [s].
        feedforward: ``off``, ``optional`` or ``wait`` (see the module docstring).
        feedforward_timeout_s: longest wait for a command's feedforward [s].
        initial_position: the robot's pose at start, entries ``JOINT:value`` [rad] (others 0).
        hold_publish_hz: live mode: state frames per second while holding (0 = none).
        live_tick_s: live mode: the physics catches up with the clock this often [s] (the
            same physics as stepping every physics step; fewer wake-ups of the process).
        approach_speed: lockstep: speed of the move to a trial's first frame, as a fraction
            of the speed limits, in (0, 1] (0 = no move: the guard's step limit approaches it).
        settle_s: lockstep: rest at a trial's first frame before it starts [s].
        plant_mismatch: how the simulated plant differs from the robot's description (the
            learner keeps the description): ``exact`` (none), ``realistic``, or a YAML file
            (:mod:`db_sim_robot.plant`).
        self_collision: refuse (hold, count, log) a command that sinks one link into another
            by more than ``self_collision_margin_m`` (:mod:`humanoid_description.collision`):
            the last line of safety; the ``joint_limit_scaler`` repairs such frames upstream.
        self_collision_margin_m: the interpenetration tolerated [m].
    """

    mode: str = 'lockstep'
    robot: str = DEFAULT_ROBOT
    robot_description_file: str = ''
    robot_config_file: str = ''
    rate_hz: float = ranged(120.0, 0.0, MAX_RATE_HZ, low_open=True)
    stale_timeout_s: float = ranged(0.1, 0.0, low_open=True)
    feedforward: str = 'optional'
    feedforward_timeout_s: float = ranged(1.0, 0.0, low_open=True)
    initial_position: tuple[str, ...] = ()
    hold_publish_hz: float = ranged(50.0, 0.0)
    live_tick_s: float = ranged(0.005, 0.0, low_open=True)
    approach_speed: float = ranged(0.5, 0.0, 1.0)
    settle_s: float = ranged(0.5, 0.0)
    plant_mismatch: str = 'exact'
    self_collision: bool = True
    self_collision_margin_m: float = ranged(MARGIN_M, 0.0)

    def __post_init__(self) -> None:
        check_ranges(self, SimulationError)
        if self.mode not in MODES:
            raise SimulationError(f'mode: expected one of {MODES}, got {self.mode!r}')
        if self.feedforward not in FEEDFORWARD_MODES:
            raise SimulationError(
                f'feedforward: expected one of {FEEDFORWARD_MODES}, got {self.feedforward!r}'
            )

    def initial(self, names: tuple[str, ...]) -> np.ndarray:
        """The initial pose in ``names`` order [rad]."""
        q = np.zeros(len(names))
        for entry in self.initial_position:
            name, sep, value = entry.partition(':')
            try:
                q[names.index(name)] = float(value)
            except ValueError:
                raise SimulationError(
                    f"initial_position: expected 'JOINT:value' with a joint of the robot, "
                    f'got {entry!r}'
                ) from None
            if not sep:
                raise SimulationError(f"initial_position: expected 'JOINT:value', got {entry!r}")
        return q


@dataclass
class _Command:
    stamp: int
    q: np.ndarray
    qd: np.ndarray
    arrived: float


class DBSimNode(ros_io.StageNode):
    #: no lookahead buffer: a trial's start is taken at once, and commands of the last trial
    #: that come after it are answered all the same (they do not count as the new trial's)
    defers_start = False

    def __init__(self) -> None:
        super().__init__('db_sim', topics.ROBOT_COMMAND, topics.ROBOT_STATE)
        p = ros_io.declare_options(self, DBSimParams)
        ros_io.freeze_parameters(self)
        self.params = p
        urdf_file, config_file = robot_files(p.robot)
        urdf = p.robot_description_file or str(urdf_file)
        config = load_robot_config(p.robot_config_file or config_file, urdf)
        plant = load_mismatch(p.plant_mismatch)
        margin = p.self_collision_margin_m if p.self_collision else None
        self.sim = DBSimulation(
            urdf_path=urdf, config=config, plant=plant, self_collision_margin=margin
        )
        names = self.sim.names
        self.names = names
        initial = p.initial(names)
        if not np.array_equal(self.sim.envelope.clip(initial), initial):
            raise SimulationError(f'initial_position: outside the position limits: {initial}')
        self.sim.reset(initial)
        self.guard = CommandGuard(self.sim.envelope, self.sim.q, self.sim.self_collision)
        self.checker = JointFrameChecker(names, allow_extra=True)
        self.ff_checker = JointFrameChecker(names, allow_extra=True)
        self.feedforward: dict[int, np.ndarray] = {}
        self.feedforward_missing = 0
        self._ff_absent = False
        self._pending: deque[_Command] = deque()
        self._trial_t0: int | None = None
        self._last_q: np.ndarray | None = None
        if p.mode == 'lockstep':
            self.lockstep = LockstepDriver(
                self.sim, self.guard, 1.0 / p.rate_hz, p.stale_timeout_s
            )
            self.create_timer(0.02, self._process_pending)
        else:
            self.live = LiveDriver(self.sim, self.guard, p.stale_timeout_s)
            self._live_stamps: deque[int] = deque()
            self._last_hold_publish = 0.0
            self._last_command_stamp: int | None = None
            self._last_stamp_out: int | None = None  # the stamps sent strictly increase
            self._window: tuple[int, int] | None = None  # the stamps of a trial under way
            self._window_frames = 0  # and its frames
            self._window_answered = False  # a command of that trial came
            self.stamps_behind_hold = 0  # commands not past a hold frame sent (see above)
            self.tick = self.create_timer(p.live_tick_s, self._tick)
        if p.feedforward != 'off':
            self.create_subscription(
                JointState, topics.FEEDFORWARD, self._feedforward_received, ros_io.STREAM_QOS
            )
        self.description = self.create_publisher(
            String, topics.ROBOT_DESCRIPTION, ros_io.LATCHED_QOS
        )
        with open(urdf, encoding='utf-8') as handle:
            self.description.publish(String(data=handle.read()))
        self.get_logger().info(
            f'{p.mode} mode, {len(names)} joints, physics {1 / self.sim.dt:g} Hz, '
            f'actuator lag {config.actuator_lag:g} s, feedforward {p.feedforward}, plant '
            f'{plant.name}'
        )

    # --- input ------------------------------------------------------------------------------
    def _velocity(self, msg: Any, q: np.ndarray) -> np.ndarray | Dropped:
        if len(msg.velocity) == 0:  # a position-only source: the backward difference
            if self._last_q is None or self.checker.last_stamp_ns is None:
                return np.zeros_like(q)
            return (q - self._last_q) * self.params.rate_hz
        return self.checker.field(msg.name, msg.velocity, 'velocities')

    def on_frame(self, stamp: int, msg: Any) -> None:
        previous_stamp = self.checker.last_stamp_ns
        q = ros_io.checked_frame(
            self.checker, stamp, msg.name, msg.position, ros_io.MAX_ABS_JOINT_ANGLE
        )
        if isinstance(q, Dropped):
            self.drop(q.reason, f'command {stamp} ns: {q.detail}')
            return
        qd = self._velocity(msg, q)
        if not isinstance(qd, Dropped):
            qd = (
                ros_io.out_of_range(
                    qd, self.names, ros_io.MAX_ABS_JOINT_VELOCITY, 'velocity', 'rad/s'
                )
                or qd
            )
        if isinstance(qd, Dropped):
            self.checker.last_stamp_ns = previous_stamp
            self.drop(qd.reason, f'command {stamp} ns: {qd.detail}')
            return
        self._last_q = q
        self.frame_used(stamp)
        if self.params.mode == 'live':
            self._last_command_stamp = stamp
            window = self._window
            # a command of the trial under way (not a late one of the last trial)
            self._window_answered |= window is not None and window[0] <= stamp
            ff = self._take_feedforward(stamp)
            if self.live.command(time.monotonic(), stamp, q, qd, ff) and not self._live_stamps:
                self._publish_state(stamp)
                # the next catch-up one tick after this command, not at a phase of its own:
                # on a steady stream the ticks fall between frames, off the next one's path
                self.tick.reset()
            else:  # the physics is a step ahead already: the next tick reports it
                self._live_stamps.append(stamp)
            return
        self._pending.append(_Command(stamp, q, qd, time.monotonic()))
        self._process_pending()

    def _feedforward_received(self, msg: Any) -> None:
        stamp = ros_io.stamp_ns(msg.header.stamp)
        tau = self._checked_feedforward(stamp, msg)
        if isinstance(tau, Dropped):
            if tau.reason != 'stamp_out_of_order':
                self.drop(f'feedforward_{tau.reason}', f'feedforward {stamp} ns: {tau.detail}')
                return
            self.ff_checker.reset()  # the next trial's feedforward restarts its stamps
            tau = self._checked_feedforward(stamp, msg)
            if isinstance(tau, Dropped):
                self.drop(f'feedforward_{tau.reason}', f'feedforward {stamp} ns: {tau.detail}')
                return
        self.feedforward[stamp] = tau
        self._ff_absent = False
        if self.params.mode == 'lockstep':
            self._process_pending()

    def _checked_feedforward(self, stamp: int, msg: Any) -> np.ndarray | Dropped:
        return ros_io.checked_frame(
            self.ff_checker,
            stamp,
            msg.name,
            msg.effort,
            ros_io.MAX_ABS_JOINT_EFFORT,
            'effort',
            'N·m',
        )

    def _take_feedforward(self, stamp: int) -> np.ndarray:
        tau = self.feedforward.pop(stamp, None)
        if tau is None:
            if self.params.feedforward != 'off':
                self.feedforward_missing += 1
            return np.zeros(len(self.names))
        return tau

    def on_trial_start(self, event: TrialEvent, early: int) -> None:
        self._trial_t0 = event.stamp_ns
        if self.params.mode == 'live':  # no hold frame among this trial's stamps
            self._window_frames = event.frames
            self._window_answered = False  # no command of the trial yet
            self._window = (
                event.stamp_ns,
                event.stamp_ns + round(event.frames / event.rate_hz * 1e9),
            )
        self._ff_absent = False
        # feedforward of trials that are over is never used
        for stamp in [s for s in self.feedforward if s < event.stamp_ns]:
            del self.feedforward[stamp]

    # --- lockstep -------------------------------------------------------------------------
    def _process_pending(self) -> None:
        wait = self.params.feedforward == 'wait'
        while self._pending:
            command = self._pending[0]
            if wait and not self._ff_absent and command.stamp not in self.feedforward:
                if time.monotonic() - command.arrived < self.params.feedforward_timeout_s:
                    return
                self._ff_absent = True
                self.get_logger().warning(
                    f'no feedforward for command {command.stamp} ns after '
                    f'{self.params.feedforward_timeout_s:g} s: running without'
                )
            self._pending.popleft()
            self._execute(command)

    def _execute(self, c: _Command) -> None:
        driver = self.lockstep
        t0 = self._trial_t0
        if t0 is None:
            # no trial start seen (a simulator restarted mid-trial missed it): the stream's
            # first frame is approached as a trial's is, from the robot's initial pose
            starts = driver.last_stamp_ns is None
        else:
            starts = c.stamp >= t0 and (driver.last_stamp_ns is None or driver.last_stamp_ns < t0)
        if starts:
            # a trial's first frame: the time between trials is not simulated
            if self.params.approach_speed > 0:
                driver.approach(c.q, self.params.approach_speed, self.params.settle_s)
            else:
                driver.restart()
        state = driver.command(c.stamp, c.q, c.qd, self._take_feedforward(c.stamp))
        self.publish_frame(c.stamp, self.names, state.position, state.velocity, state.effort)

    # --- live ------------------------------------------------------------------------------
    def _tick(self) -> None:
        now = time.monotonic()
        if self.live.advance(now) == 0:
            return
        while self._live_stamps:
            self._publish_state(self._live_stamps.popleft())
        rate = self.params.hold_publish_hz
        if self.live.holding and rate > 0 and now - self._last_hold_publish >= 1.0 / rate:
            stamp = self._hold_stamp(now)
            window = self._window
            since = self.live.hold_since_s
            # a stall: the trial's commands had begun, then none for STALL_S
            stalled = self._window_answered and since is not None and now - since >= STALL_S
            within = window is not None and window[0] <= stamp <= window[1] if stamp else False
            if stamp is not None and (stalled or not within):
                self._last_hold_publish = now
                self._publish_state(stamp)

    def _hold_stamp(self, now: float) -> int | None:
        """A hold frame's stamp (command time, see the module docstring), or None while it
        would not be past the last stamp sent."""
        since = self.live.hold_since_s
        if self._last_command_stamp is None or since is None:
            return None  # no command time yet
        stamp = self._last_command_stamp + round(max(0.0, now - since) * 1e9)
        if self._last_stamp_out is not None and stamp <= self._last_stamp_out:
            return None
        return stamp

    def _publish_state(self, stamp: int) -> None:
        if self._last_stamp_out is not None and stamp <= self._last_stamp_out:
            self.stamps_behind_hold += 1  # published all the same: its command needs it
            if self.stamps_behind_hold == 1 or self.stamps_behind_hold % 100 == 0:
                self.get_logger().warning(
                    f'command {stamp} ns is not past the hold frame {self._last_stamp_out} ns '
                    f'sent ({self.stamps_behind_hold} so far): db/joint_states goes back'
                )
        self._last_stamp_out = max(stamp, self._last_stamp_out or stamp)
        s = self.live.state()
        self.publish_frame(stamp, self.names, s.position, s.velocity, s.effort)

    def flush(self) -> None:
        """The trial's frames are all answered: hold frames may take stamps past its last
        command again. (An idle flush with frames still to come keeps the trial's stamps for
        them: the stages before this one flush later, their idle timeouts are longer; hold
        frames resume once their stamps pass the trial's last.)"""
        if self.params.mode == 'live' and self._window is not None:
            if self.trial_frames >= self._window_frames:
                self._window = None

    # --- end ------------------------------------------------------------------------------
    def close(self) -> None:
        driver = self.lockstep if self.params.mode == 'lockstep' else self.live
        guard = self.guard
        worst = int(guard.acceleration_ratio.argmax())
        self.get_logger().info(
            f'safety: clamped {dict(guard.clamped)} '
            f'(per joint {dict(guard.clamped_joints)}), beyond a checked limit '
            f'{dict(guard.exceeded)}, largest |acceleration| / limit '
            f'{guard.acceleration_ratio[worst]:.3f} ({guard.envelope.names[worst]}), '
            f'holds {driver.holds}, '
            f'feedforward missing {self.feedforward_missing}'
            + (
                f', stamps behind hold {behind}'
                if (behind := getattr(self, 'stamps_behind_hold', 0))
                else ''
            )
        )
        super().close()


def main(args: list[str] | None = None) -> int:
    return ros_io.run(DBSimNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
