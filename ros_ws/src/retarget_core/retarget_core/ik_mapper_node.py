"""``ik_mapper``: ``human/joint_states`` + ``human/robot_description`` → ``retarget/joint_states``.

The performer's URDF gives, with Pinocchio, the world pose of each segment from a joint-state
frame (:class:`retarget_core.poses.HumanUrdfKinematics`); the streaming retargeter maps them
onto the robot's joints (SPEC §2.1, limits not applied) with a lookahead — its share of
``latency_budget_s``, or ``lookahead_s`` — for the singular-region interpolation and the glitch
repair. Output frames keep the input frames' stamps.

Frames that arrive before the performer's URDF — or while the node still holds another
performer's (a trial's start event names the one it needs by digest) — wait, up to
``hold_s``; older ones are dropped and counted. Frames with unknown, missing or duplicate
joints, NaN, values beyond the sanity range (|value| <= ``ros_io.MAX_ABS_HUMAN_CHANNEL``,
m or rad), or stale stamps are dropped and counted (:mod:`puppet_graph.joint_stream`).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from std_msgs.msg import String

from puppet_graph import latency_budget, ros_io, topics
from puppet_graph.joint_stream import Dropped, JointFrameChecker
from puppet_graph.param_spec import check_ranges, ranged
from puppet_graph.trial import TrialEvent, description_digest

from .config import (
    DEFAULT_ROBOT,
    SkeletonMap,
    choose_skeleton_map,
    load_skeleton_map,
    robot_map_path,
)
from .errors import RetargetConfigError, RetargetError
from .options import RetargetOptions
from .poses import HumanUrdfKinematics
from .retarget import Retargeter
from .robot import RobotKinematics
from .robot_map import load_robot_map
from .streaming import RetargetFrame, StreamingRetargeter

#: Sanity bounds of the parameters (a value beyond them is a typo, not a setting): a lookahead
#: longer than this [s] delays the robot by as much; more than this [Hz] is no mocap rate;
#: the kinematics delay is at most half a frame period, which is this [s] at 1 Hz.
MAX_LOOKAHEAD_S = ros_io.MAX_LOOKAHEAD_S
MAX_RATE_HZ = ros_io.MAX_RATE_HZ
MAX_KINEMATICS_DELAY_S = 0.5


@dataclass(frozen=True)
class IkParams(latency_budget.BudgetedStage):
    """Parameters of ``ik_mapper``.

    Attributes:
        robot: the robot by name (``db``, ``g1``: humanoid_description's files, and its
            robot map); the ``*_file`` parameters below override its files.
        robot_description_file: the robot's URDF ('' = the robot map's).
        robot_map_file: the robot map YAML ('' = the shipped ``robots/<robot>.yaml``).
        skeleton_map_file: the skeleton map YAML ('' = the shipped map that fits the
            performer's segments).
        singular_threshold_deg: a shoulder within this of its singularity gets the
            singular-region treatment [deg].
        latency_budget_s: the chain's lookahead budget [s] (performer frame → robot command,
            :mod:`puppet_graph.latency_budget`: 0.75 ``fidelity``, 0.15 ``live``); this stage
            takes its share by the module's rule.
        lookahead_s: -1 (the share), or this stage's own lookahead [s] = the latency it adds,
            at most :data:`MAX_LOOKAHEAD_S`.
        kinematics_delay_s: a frame whose arrival released the frame then due is taken
            through the kinematics this much later [s], at most half a frame period (0 = at
            once): the stages downstream get the cores first; the output is the same. A
            longer setting is cut to half the frame period; above
            :data:`MAX_KINEMATICS_DELAY_S` (half the period of a 1 Hz stream) it is refused.
        rate_hz: frame rate until a trial's start event gives it [Hz], at most
            :data:`MAX_RATE_HZ`.
        idle_timeout_s: flush the buffer after this long without input [s].
        hold_s: how long frames wait for their performer's URDF [s].
        publish_robot_description: publish the robot's URDF on ``robot_description``
            (transient local) for RViz / Foxglove.
    """

    STAGE: ClassVar[str] = 'ik_mapper'

    robot: str = DEFAULT_ROBOT
    robot_description_file: str = ''
    robot_map_file: str = ''
    skeleton_map_file: str = ''
    singular_threshold_deg: float = ranged(10.0, 0.0, 45.0, low_open=True, high_open=True)
    latency_budget_s: float = latency_budget.budget_field()
    lookahead_s: float = latency_budget.lookahead_field()
    kinematics_delay_s: float = ranged(0.004, 0.0, MAX_KINEMATICS_DELAY_S)
    rate_hz: float = ranged(120.0, 0.0, MAX_RATE_HZ, low_open=True)
    idle_timeout_s: float = ranged(0.5, 0.0, low_open=True)
    hold_s: float = ranged(2.0, 0.0)
    publish_robot_description: bool = True

    def __post_init__(self) -> None:
        check_ranges(self, RetargetConfigError)

    def lookahead_frames(self, rate_hz: float) -> int:
        """The lookahead [frames] at ``rate_hz``: ``lookahead_s``, or this stage's budget
        share."""
        return max(0, math.ceil(self.lookahead_at(rate_hz) * rate_hz - 1e-9))

    def kinematics_delay_ns(self, rate_hz: float) -> int:
        return round(min(self.kinematics_delay_s, 0.5 / rate_hz) * 1e9)


def fitting_skeleton_map(segments: list[str]) -> SkeletonMap:
    """The one shipped skeleton map whose segments the performer has (any format)."""
    found: dict[str, SkeletonMap] = {}
    for fmt in ('amc', 'bvh', 'c3d'):
        try:
            smap = choose_skeleton_map(fmt, segments)
        except RetargetConfigError:
            continue
        found[smap.family] = smap
    if len(found) != 1:
        raise RetargetConfigError(
            f'skeleton map: {len(found)} shipped maps fit segments {segments[:8]}...; '
            'set skeleton_map_file'
        )
    return next(iter(found.values()))


class IkMapperNode(ros_io.StageNode):
    """Streams human joint states through the retargeter."""

    def __init__(self) -> None:
        super().__init__('ik_mapper', topics.HUMAN_JOINT_STATES, topics.RETARGETED)
        self.params = ros_io.declare_options(self, IkParams)
        ros_io.freeze_parameters(self)
        p = self.params
        self.robot = RobotKinematics(
            load_robot_map(p.robot_map_file or robot_map_path(p.robot)),
            p.robot_description_file or None,
        )
        self.fixed_map = load_skeleton_map(p.skeleton_map_file) if p.skeleton_map_file else None
        self.options = RetargetOptions(singular_threshold=math.radians(p.singular_threshold_deg))
        self.idle_timeout_s = p.idle_timeout_s
        self.human: HumanUrdfKinematics | None = None
        self.human_digest = ''
        self.wanted_digest = ''
        self.retargeter: Retargeter | None = None
        self.segments: tuple[str, ...] = ()
        self.stream: StreamingRetargeter | None = None
        self.checker: JointFrameChecker | None = None
        self.q_order: np.ndarray | None = None
        self.held: deque[tuple[int, Any]] = deque()
        # a frame waiting for its kinematics (see IkParams.kinematics_delay_s), and its timer
        self.waiting: tuple[int, np.ndarray] | None = None
        # the frame due at the next arrival, computed after the last push when it cannot
        # depend on the next frame (StreamingRetargeter.release): that arrival only sends it
        self.ready: list[RetargetFrame] = []
        self.kinematics_timer = self.create_timer(1.0, self.catch_up)
        self.kinematics_timer.cancel()
        self._set_rate(p.rate_hz)
        self.create_subscription(
            String, topics.HUMAN_DESCRIPTION, self._description, ros_io.LATCHED_QOS
        )
        if p.publish_robot_description:
            self.robot_description = self.create_publisher(
                String, topics.ROBOT_DESCRIPTION, ros_io.LATCHED_QOS
            )
            self.robot_description.publish(String(data=self.robot.urdf_path.read_text()))
        self.get_logger().info(
            f'robot {self.robot.urdf_path.name}: {len(self.robot.robot_map.joints)} joints; '
            f'lookahead {p.lookahead_frames(p.rate_hz)} frames at {p.rate_hz:g} Hz '
            f'(latency budget {p.latency_budget_s:g} s); waiting for {topics.HUMAN_DESCRIPTION}'
        )

    # --- the performer --------------------------------------------------------------------
    def _description(self, msg: String) -> None:
        digest = description_digest(msg.data)
        if digest == self.human_digest:
            return
        try:
            human = HumanUrdfKinematics(msg.data)
            smap = self.fixed_map or fitting_skeleton_map(list(human.segment_names))
            retargeter = Retargeter(self.robot, smap, human.body(), options=self.options)
        except RetargetError as exc:
            self.drop('bad_description', f'{topics.HUMAN_DESCRIPTION}: {exc}')
            return
        self.catch_up()
        self.flush()
        self.human, self.human_digest, self.retargeter = human, digest, retargeter
        self.segments = retargeter.required_segments  # forward kinematics of these only
        self.stream = StreamingRetargeter(retargeter, self.params.lookahead_frames(self.rate_hz))
        self.checker = JointFrameChecker(human.joint_names)
        self.q_order = human.joint_order(human.joint_names)
        self.get_logger().info(
            f'performer {digest}: {len(human.segment_names)} segments, map {smap.family}'
        )
        self._release_held()

    def _ready(self) -> bool:
        return self.stream is not None and (
            not self.wanted_digest or self.wanted_digest == self.human_digest
        )

    def _release_held(self) -> None:
        while self.held and self._ready():
            stamp, msg = self.held.popleft()
            self._process(stamp, msg)

    # --- frames ---------------------------------------------------------------------------
    def on_frame(self, stamp: int, msg: Any) -> None:
        if not self._ready():
            self.held.append((stamp, msg))
            limit = max(1, round(self.params.hold_s * self.rate_hz))
            while len(self.held) > limit:
                old, _ = self.held.popleft()
                self.drop('no_description', f'frame {old} ns: no matching performer URDF yet')
            return
        self._process(stamp, msg)

    def _process(self, stamp: int, msg: Any) -> None:
        assert self.checker is not None and self.human is not None and self.stream is not None
        q = ros_io.checked_frame(
            self.checker,
            stamp,
            msg.name,
            msg.position,
            ros_io.MAX_ABS_HUMAN_CHANNEL,
            'value',
            'm/rad',
        )
        if isinstance(q, Dropped):
            self.drop(q.reason, f'frame {stamp} ns: {q.detail}')
            return
        self.catch_up()
        # the frame due at this arrival goes out first when it does not depend on this one
        # (almost always; computed already, after the last push): the robot gets it without
        # waiting for this frame's kinematics, which wait until the stages downstream have
        # had the cores
        released, self.ready = self.ready, []
        self._publish(released)
        if released and self.kinematics_delay_ns > 0:
            self.waiting = (stamp, q)
            self.kinematics_timer.reset()
            return
        self._kinematics(stamp, q)

    def _set_rate(self, rate_hz: float) -> None:
        """The frame rate [Hz], and with it the kinematics delay (the timer's period)."""
        self.rate_hz = rate_hz
        self.kinematics_delay_ns = self.params.kinematics_delay_ns(rate_hz)
        if self.kinematics_delay_ns > 0:
            self.kinematics_timer.timer_period_ns = self.kinematics_delay_ns

    def catch_up(self) -> None:
        """Take the waiting frame, if any, through the kinematics now."""
        self.kinematics_timer.cancel()
        if self.waiting is not None:
            stamp, q = self.waiting
            self.waiting = None
            self._kinematics(stamp, q)

    def _kinematics(self, stamp: int, q: np.ndarray) -> None:
        assert self.human is not None and self.stream is not None
        configuration = np.empty(self.human.model.nq)
        configuration[self.q_order] = q
        try:
            poses = self.human.poses(configuration, self.segments)
            frames = self.stream.push(poses, tag=stamp)
        except RetargetError as exc:
            self.drop('bad_pose', f'frame {stamp} ns: {exc}')
            return
        self._publish(frames)
        self.frame_used(stamp)
        self.ready = self.stream.release()

    def _publish(self, frames: list[RetargetFrame]) -> None:
        assert self.stream is not None
        for frame in frames:
            assert isinstance(frame.tag, int)
            self.publish_frame(frame.tag, self.stream.names, frame.q)

    def flush(self) -> None:
        if self.stream is not None:
            released, self.ready = self.ready, []  # the oldest frame, out of the stream already
            self._publish(released + self.stream.flush())

    # --- trials ---------------------------------------------------------------------------
    def on_trial_start(self, event: TrialEvent, early: int) -> None:
        self.wanted_digest = event.description
        if early:  # the new trial's first frames are already in the stream
            self._release_held()
            return
        if self.checker is not None:
            self.checker.reset()
        if event.rate_hz != self.rate_hz and self.retargeter is not None:
            self._set_rate(event.rate_hz)
            self.stream = StreamingRetargeter(
                self.retargeter, self.params.lookahead_frames(self.rate_hz)
            )
        self._release_held()


def main(args: list[str] | None = None) -> int:
    return ros_io.run(IkMapperNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
