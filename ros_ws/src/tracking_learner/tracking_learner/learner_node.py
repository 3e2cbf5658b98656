"""``learner``: ``db/joint_states`` (+ ``limits/velocity/joint_states``) → ``feedforward/effort``.

During a trial (SPEC §3 events) it records the robot's applied torque and joint angles and
the commands, by trial time; at the trial's end it learns the next feedforward for that
trial label (``learning``, parameters in ``config/learner.yaml``); when the label starts
again it publishes that feedforward, one frame per trial frame stamped in the new trial's
time (zeros the first time), so the simulator matches each command with its torque.

A trial is over at its end event once every frame it announced has been recorded, at the
next trial's start, or ``idle_timeout_s`` after the last frame. Frames with NaN, unknown or
missing joints, or values beyond the sanity ranges (``ros_io.MAX_ABS_JOINT_ANGLE``,
``MAX_ABS_JOINT_EFFORT``) are not learned from: counted, logged, and listed at exit.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import rclpy.node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from humanoid_description.files import DEFAULT_ROBOT, robot_files
from humanoid_description.limits import load_limits
from humanoid_description.robot_yaml import robot_config
from puppet_graph import ros_io, topics
from puppet_graph.errors import GraphError
from puppet_graph.joint_stream import Dropped, JointFrameChecker
from puppet_graph.param_spec import check_ranges, option_field, ranged
from puppet_graph.trial import TrialEvent

from .errors import LearningError
from .learning import LearningOptions
from .robot_model import RobotDynamics
from .trial_memory import TrialMemory


@dataclass(frozen=True)
class LearnerParams:
    """Parameters of the ``learner`` node (the first five: :class:`LearningOptions`, where they
    are documented).

    Attributes:
        robot: the robot by name (``db``, ``g1``: humanoid_description's files: the mass
            matrix, damping and rotor inertias); ``robot_description_file`` overrides its URDF.
        robot_description_file: the robot's URDF ('' = the robot's).
        save_dir: also save each learned feedforward there ('' = no files).
        idle_timeout_s: a trial is over this long after its last frame [s].
    """

    DOCS_FROM: ClassVar[tuple[type, ...]] = (LearningOptions,)

    gain: float = option_field(LearningOptions, 'gain')
    lowpass_hz: float = option_field(LearningOptions, 'lowpass_hz')
    actuator_lag_s: float = option_field(LearningOptions, 'actuator_lag_s')
    model_gain: float = option_field(LearningOptions, 'model_gain')
    identify_lag: bool = option_field(LearningOptions, 'identify_lag')
    robot: str = DEFAULT_ROBOT
    robot_description_file: str = ''
    save_dir: str = ''
    idle_timeout_s: float = ranged(1.0, 0.0, low_open=True)

    def __post_init__(self) -> None:
        check_ranges(self, LearningError)
        self.options  # noqa: B018  (LearningOptions checks the first four)

    @property
    def options(self) -> LearningOptions:
        return LearningOptions(
            self.gain, self.lowpass_hz, self.actuator_lag_s, self.model_gain, self.identify_lag
        )


class LearnerNode(rclpy.node.Node):
    def __init__(self) -> None:
        super().__init__('learner')
        p = ros_io.declare_options(self, LearnerParams)
        # gain, lowpass_hz and actuator_lag_s may change live: the next learning uses them
        ros_io.freeze_parameters(self, p, self._set_live)
        urdf = p.robot_description_file or str(robot_files(p.robot)[0])
        names = tuple(load_limits(urdf))
        options = p.options
        config = robot_config(p.robot)
        dynamics = RobotDynamics(names, urdf, config) if options.uses_model else None
        self.memory = TrialMemory(
            names, options, dynamics, Path(p.save_dir) if p.save_dir else None
        )
        self.names = names
        self.idle_timeout_s = p.idle_timeout_s
        self.drops: Counter[str] = Counter()
        self.outside = 0  # frames outside any running trial (not learned from)
        self._end_frames: int | None = None
        self._last_frame = 0.0
        self.robot_checker = JointFrameChecker(names, allow_extra=True)
        self.command_checker = JointFrameChecker(names, allow_extra=True)
        self.output = self.create_publisher(JointState, topics.FEEDFORWARD, ros_io.STREAM_QOS)
        self.create_subscription(JointState, topics.ROBOT_STATE, self._robot, ros_io.STREAM_QOS)
        self.create_subscription(
            JointState, topics.ROBOT_COMMAND, self._command, ros_io.STREAM_QOS
        )
        self.create_subscription(String, topics.TRIAL_EVENTS, self._event, ros_io.EVENT_QOS)
        self.create_timer(0.1, self._check_idle)
        self.get_logger().info(f'{len(names)} joints, learning {options}')

    def _set_live(self, params: LearnerParams) -> None:
        self.memory.options = params.options

    def _drop(self, reason: str, detail: str) -> None:
        ros_io.count_drop(self, self.drops, reason, detail)

    def _event(self, msg: Any) -> None:
        try:
            event = TrialEvent.from_json(msg.data)
        except GraphError as exc:
            self._drop('bad_trial_event', str(exc))
            return
        current = self.memory.current
        if event.kind == 'start':
            self._finish('the next trial started')
            start = (event.trial, event.iteration, event.stamp_ns, event.frames, event.rate_hz)
            learned = event.trial in self.memory.learned
            try:
                trial = self.memory.start(*start)
            except LearningError as exc:
                self.get_logger().error(f'{exc}: this trial gets zero feedforward')
                trial = self.memory.start(*start, resume=False)
            self.robot_checker.reset()
            self.command_checker.reset()
            for i, stamp in enumerate(trial.stamps()):
                msg_out = JointState()
                msg_out.header.stamp = ros_io.stamp_msg(stamp)
                msg_out.name = list(self.names)
                msg_out.effort = [float(v) for v in trial.feedforward[i]]
                ros_io.publish_or_count(self, self.output, msg_out, self.drops)
            origin = 'learned' if learned else 'saved' if trial.feedforward.any() else 'zero'
            self.get_logger().info(
                f'trial {event.trial} #{event.iteration}: {event.frames} frames of '
                f'{origin} feedforward sent'
            )
        elif current is not None and event.trial == current.label:
            self._end_frames = event.frames
            if current.recorded >= event.frames:
                self._finish('its end event')

    def _store(self, msg: Any, checker: JointFrameChecker, into: str, field: str) -> None:
        trial = self.memory.current
        stamp = ros_io.stamp_ns(msg.header.stamp)
        i = trial.index(stamp) if trial is not None else None
        if trial is None or i is None:  # not a frame of the running trial: not checked
            self.outside += 1
            if self.outside == 1 or self.outside % 100 == 0:
                self.get_logger().info(
                    f'{into} frame {stamp} ns is not a frame of a running trial '
                    f'({self.outside} so far; not learned from)'
                )
            return
        q = ros_io.checked_frame(
            checker, stamp, msg.name, getattr(msg, field), ros_io.MAX_ABS_JOINT_ANGLE
        )
        if isinstance(q, Dropped):
            self._drop(f'{into}_{q.reason}', f'{into} {stamp} ns: {q.detail}')
            return
        getattr(trial, into)[i] = q
        self._last_frame = time.monotonic()

    def _robot(self, msg: Any) -> None:
        self._store(msg, self.robot_checker, 'position', 'position')
        trial = self.memory.current
        if trial is None:
            return
        i = trial.index(ros_io.stamp_ns(msg.header.stamp))
        if i is not None and not math.isnan(trial.position[i, 0]):
            effort = self.robot_checker.field(msg.name, msg.effort, 'efforts')
            if not isinstance(effort, Dropped):
                effort = (
                    ros_io.out_of_range(
                        effort, self.names, ros_io.MAX_ABS_JOINT_EFFORT, 'effort', 'N·m'
                    )
                    or effort
                )
            if isinstance(effort, Dropped):
                self._drop(f'effort_{effort.reason}', effort.detail)
            else:
                trial.effort[i] = effort
        if self._end_frames is not None and trial.recorded >= self._end_frames:
            self._finish('its end event')

    def _command(self, msg: Any) -> None:
        self._store(msg, self.command_checker, 'desired', 'position')

    def _check_idle(self) -> None:
        if (
            self.memory.current is not None
            and self._last_frame
            and (time.monotonic() - self._last_frame > self.idle_timeout_s)
        ):
            self._finish(f'no frame for {self.idle_timeout_s:g} s')

    def _finish(self, why: str) -> None:
        self._end_frames = None
        self._last_frame = 0.0
        try:
            result = self.memory.finish()
        except LearningError as exc:
            self.get_logger().error(f'learning failed: {exc}')
            return
        if result is None:
            return
        trial, ff = result
        if ff is None:
            self.get_logger().warning(
                f'trial {trial.label} #{trial.iteration} over ({why}): only {trial.recorded} of '
                f'{trial.frames} frames recorded, nothing learned'
            )
        else:
            self.get_logger().info(
                f'trial {trial.label} #{trial.iteration} over ({why}): learned from '
                f'{trial.recorded} of {trial.frames} frames, actuator lag '
                f'{self.memory.lag_s * 1e3:.1f} ms'
            )

    def close(self) -> None:
        self._finish('shutdown')
        self.get_logger().info(f'dropped {dict(self.drops)}' if self.drops else 'no frame dropped')


def main(args: list[str] | None = None) -> int:
    return ros_io.run(LearnerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
