"""The part the two limit-filter nodes share: frames in by name, a streaming filter, frames out.

Input frames are checked by :class:`puppet_graph.joint_stream.JointFrameChecker` (NaN,
missing, unknown or duplicate joints, duplicate or out-of-order stamps) and against the sanity
range |q| <= :data:`~limit_filters.limits.MAX_ABS_ANGLE` [rad]: counted, logged, dropped.
Accepted frames go through the streaming filter; each frame it releases is published
with the stamp of the input frame it came from. The lookahead buffer is flushed as
:class:`puppet_graph.ros_io.StageNode` says (trial end, idle). A trial's start event resets
the filter, at the trial's frame rate; the velocity limiter then starts from the last frame
it sent.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

from humanoid_description.limits import LimitArrays
from puppet_graph.joint_stream import Dropped, JointFrameChecker
from puppet_graph.ros_io import StageNode, checked_frame
from puppet_graph.trial import TrialEvent

from .limits import MAX_ABS_ANGLE
from .streaming import StreamFrame


class StreamFilter(Protocol):
    def push(self, stamp: int, q: Any) -> list[StreamFrame]: ...
    def flush(self) -> list[StreamFrame]: ...


class LimitFilterNode(StageNode):
    """A limit filter on a JointState stream; subclasses call :meth:`start_filter`."""

    def start_filter(
        self,
        limits: LimitArrays,
        make_filter: Callable[[float], StreamFilter],
        rate_hz: float,
        idle_timeout_s: float,
        with_velocity: bool,
    ) -> None:
        """Args:
        limits: the limits in force, in the filter's joint order.
        make_filter: builds the streaming filter for a frame rate [Hz].
        rate_hz: frame rate until a trial's start event says otherwise [Hz].
        idle_timeout_s: flush after this long without input [s].
        with_velocity: publish the filter's velocities too.
        """
        self.limits = limits
        self.make_filter = make_filter
        self.rate_hz = rate_hz
        self.idle_timeout_s = idle_timeout_s
        self.with_velocity = with_velocity
        self.continue_across_trials = with_velocity
        self.checker = JointFrameChecker(limits.names, allow_extra=True)
        self.filter = make_filter(rate_hz)

    def on_frame(self, stamp: int, msg: Any) -> None:
        q = checked_frame(self.checker, stamp, msg.name, msg.position, MAX_ABS_ANGLE)
        if isinstance(q, Dropped):
            self.drop(q.reason, f'frame {stamp} ns: {q.detail}')
            return
        self._publish(self.filter.push(stamp, q))
        self.frame_used(stamp)

    def _publish(self, frames: list[StreamFrame]) -> None:
        for frame in frames:
            velocity = frame.qd if self.with_velocity else None
            self.publish_frame(frame.stamp, self.limits.names, frame.q, velocity)

    def flush(self) -> None:
        frames = self.filter.flush()
        self._publish(frames)
        if frames:
            self.get_logger().debug(f'flushed {len(frames)} frames')

    def on_trial_start(self, event: TrialEvent, early: int) -> None:
        if early:
            return  # the new trial's first frames are already in this filter
        self.checker.reset()
        if event.rate_hz != self.rate_hz:
            self.get_logger().info(f'trial {event.trial}: {event.rate_hz:g} Hz')
            self.rate_hz = event.rate_hz
        previous, self.filter = self.filter, self.make_filter(self.rate_hz)
        if self.continue_across_trials:
            # the robot is where the last trial left it: the new trial's first frames are
            # rate-limited from there, so no step between trials exceeds the speed limit
            last = getattr(previous, 'last_output', None)
            if last is not None:
                self.filter.continue_from(last)  # type: ignore[attr-defined]
