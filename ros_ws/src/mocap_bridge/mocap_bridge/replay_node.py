"""``replay``: a motion file → ``human/robot_description`` + ``human/joint_states`` in real time.

Publishes the performer's URDF once (transient local), then for each iteration a ``start``
event, every frame at the file's rate (scaled by ``rate_scale``) stamped in trial time, and an
``end`` event (:mod:`mocap_bridge.replay`, :mod:`puppet_graph.trial`). Frames that hold NaN
(a marker gap too long to fill) are not sent; they are counted and logged.

With ``serve: true`` it plays requests instead (``trial/requests``: a file and an iteration
index), one after the other, each with its performer's URDF, and answers each on
``trial/request_status`` (ok, or the error that names the file).
"""

from __future__ import annotations

import queue
import threading
import time
from pathlib import Path

import numpy as np
from rclpy.duration import Duration
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from puppet_graph import ros_io, topics
from puppet_graph.errors import GraphError
from puppet_graph.trial import TrialEvent, TrialRequest, description_digest, frame_stamp_ns

from .errors import MocapBridgeError
from .readers import read_motion
from .replay import ReplayOptions, send_offset_s
from .urdf import skeleton_to_urdf

START_LEAD_S = 0.1


class ReplayNode(Node):
    """Plays one motion file as a trial (or several iterations of it)."""

    def __init__(self) -> None:
        super().__init__('replay')
        self.options = ros_io.declare_options(self, ReplayOptions)
        ros_io.freeze_parameters(self)
        opts = self.options
        self.joint_pub = self.create_publisher(
            JointState, topics.HUMAN_JOINT_STATES, ros_io.STREAM_QOS
        )
        self.event_pub = self.create_publisher(String, topics.TRIAL_EVENTS, ros_io.EVENT_QOS)
        self.description_pub = self.create_publisher(
            String, topics.HUMAN_DESCRIPTION, ros_io.LATCHED_QOS
        )
        self.sent = 0
        self.dropped = 0
        self.finished = False
        self._stop = threading.Event()
        self._requests: queue.Queue[TrialRequest] = queue.Queue()
        self._next_stamp_ns = 0  # the earliest stamp the next trial may start at
        self._robot_ns = 0  # the latest robot state's stamp (wait_for_robot)
        self._last_ns = 0  # the stamp of the latest frame sent
        self.description = ''  # the digest of the performer's URDF published last
        self._new_performer = False  # published, not yet led (ReplayOptions.performer_lead)
        if opts.wait_for_robot:
            self.create_subscription(
                JointState, topics.ROBOT_STATE, self._robot_state, ros_io.STREAM_QOS
            )
        self.sender = ros_io.SourcePublisher(self, self._stop)
        if opts.serve:
            self.status_pub = self.create_publisher(
                String, topics.TRIAL_REQUEST_STATUS, ros_io.EVENT_QOS
            )
            self.create_subscription(
                String, topics.TRIAL_REQUESTS, self._request_received, ros_io.EVENT_QOS
            )
            self.get_logger().info(f'serving {topics.TRIAL_REQUESTS}')
        else:
            self._load(opts.file, opts.asf, opts.trial)
        self._thread = threading.Thread(target=self._play, daemon=True)
        self._thread.start()

    def _load(self, file: str, asf: str, trial: str) -> None:
        """Read a motion file and publish its performer's URDF (raises on a bad file)."""
        opts = self.options
        self.motion = read_motion(
            file,
            asf=asf or None,
            length_unit=opts.length_unit or None,
            max_gap_s=opts.max_gap_s,
        )
        self.source = file
        self.trial = trial or Path(file).stem
        self.names = self.motion.skeleton.channel_names
        self.finite = np.isfinite(self.motion.values).all(axis=1)
        urdf = skeleton_to_urdf(self.motion.skeleton)
        digest = description_digest(urdf)
        self._new_performer = self._new_performer or digest != self.description
        self.description = digest
        self.description_pub.publish(String(data=urdf))
        self.get_logger().info(
            f'{file}: {self.motion.frames} frames at {self.motion.rate_hz:g} Hz, '
            f'{len(self.names)} joints; rate_scale {opts.rate_scale:g}'
        )

    def _robot_state(self, msg: JointState) -> None:
        self._robot_ns = max(self._robot_ns, ros_io.stamp_ns(msg.header.stamp))

    def _await_robot(self, last_ns: int) -> bool:
        """Until the robot's state reaches ``last_ns`` (at most ``wait_for_robot`` s); False if
        stopped meanwhile."""
        deadline = time.monotonic() + self.options.wait_for_robot
        while self._robot_ns < last_ns:
            if time.monotonic() > deadline:
                self.get_logger().warning(
                    f'the robot state did not reach the last frame of the trial within '
                    f'{self.options.wait_for_robot:g} s; starting the next one'
                )
                return True
            if self._stop.wait(0.01):
                return False
        return True

    def _request_received(self, msg: String) -> None:
        try:
            self._requests.put(TrialRequest.from_json(msg.data))
        except GraphError as exc:
            self.get_logger().error(f'{topics.TRIAL_REQUESTS}: ignored: {exc}')

    def _event(self, kind: str, iteration: int, stamp_ns: int, frames: int) -> None:
        event = TrialEvent(
            kind=kind,
            trial=self.trial,
            iteration=iteration,
            stamp_ns=stamp_ns,
            frames=frames,
            rate_hz=self.motion.rate_hz,
            source=self.source,
            description=self.description,
        )
        self.event_pub.publish(String(data=event.to_json()))

    def _play(self) -> None:
        opts = self.options
        events = opts.wait_for_event_subscribers
        if events < 0:
            events = opts.wait_for_subscribers
        waits = [
            (opts.wait_for_subscribers, [self.joint_pub, self.description_pub]),
            (events, [self.event_pub]),
        ]
        for count, publishers in waits:
            if count:
                ros_io.wait_for_subscribers(self, publishers, count, opts.wait_timeout, self._stop)
        if opts.serve:
            self._serve()
            return
        if not self._deliver_description() or self._stop.wait(opts.start_delay):
            return
        iteration = 0
        while not self._stop.is_set() and (opts.loop or iteration < opts.iterations):
            if iteration > 0 and opts.wait_for_robot and not self._await_robot(self._last_ns):
                break
            if iteration > 0 and self._stop.wait(opts.iteration_pause):
                break
            if not self._play_iteration(opts.first_iteration + iteration):
                return
            iteration += 1
        self.sender.deliver_all((self.joint_pub, self.event_pub))
        self.finished = opts.exit_when_done

    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                request = self._requests.get(timeout=0.1)
            except queue.Empty:
                continue
            error = ''
            try:
                self._load(request.file, request.asf, request.trial)
            except (MocapBridgeError, GraphError, OSError) as exc:
                error = str(exc)
                self.get_logger().error(f'request for {request.file} failed: {error}')
            else:
                if not self._deliver_description() or not self._play_iteration(request.iteration):
                    return
            # (no wait for acknowledgements: this process stays, DDS delivers the rest)
            self.status_pub.publish(String(data=request.answer(error).to_json()))

    def _deliver_description(self) -> bool:
        """Deliver the performer's URDF before the trial starts, so that no subscriber (a
        recorder's cache, the IK mapper) still holds another performer's at the start; then,
        for a new performer, wait ``performer_lead``. False if stopped meanwhile."""
        timeout = Duration(seconds=self.options.wait_timeout)
        self.description_pub.wait_for_all_acked(timeout=timeout)
        new, self._new_performer = self._new_performer, False
        return not (new and self._stop.wait(self.options.performer_lead))

    def _play_iteration(self, index: int) -> bool:
        """Send one iteration's events and frames; False if stopped meanwhile."""
        opts = self.options
        motion = self.motion
        # The first frame is due START_LEAD_S after the start event, which is sent first and
        # acknowledged: a subscriber that has acknowledged it has matched this process's
        # writers (publisher-side matching alone can precede that, and frames sent meanwhile
        # would arrive in a late burst).
        t0_ns = self.get_clock().now().nanoseconds + round(START_LEAD_S * 1e9)
        # stamps increase across trials too, however fast they follow one another (a trial
        # played faster than real time ends, in stamps, after the next one would start)
        t0_ns = max(t0_ns, self._next_stamp_ns)
        t0_mono = time.monotonic() + START_LEAD_S
        sent_before = self.sent
        self._event('start', index, t0_ns, int(self.finite.sum()))
        self.event_pub.wait_for_all_acked(timeout=Duration(seconds=START_LEAD_S))
        for i in range(motion.frames):
            delay = t0_mono + send_offset_s(i, motion.rate_hz, opts.rate_scale) - time.monotonic()
            if delay > 0 and self._stop.wait(delay):
                return False
            if not self.finite[i]:
                self.dropped += 1
                continue
            stamp_ns = frame_stamp_ns(t0_ns, i, motion.rate_hz)
            msg = JointState()
            msg.header.stamp = ros_io.stamp_msg(stamp_ns)
            msg.header.frame_id = opts.frame_id
            msg.name = self.names
            msg.position = motion.values[i].tolist()
            if not self.sender.publish(self.joint_pub, msg):
                return False
            self.sent += 1
            self._last_ns = stamp_ns
        last_ns = frame_stamp_ns(t0_ns, motion.frames - 1, motion.rate_hz)
        self._next_stamp_ns = frame_stamp_ns(t0_ns, motion.frames, motion.rate_hz)
        self._event('end', index, last_ns, self.sent - sent_before)
        self.get_logger().info(
            f'trial {self.trial} iteration {index}: sent {self.sent - sent_before} '
            f'frames, dropped {self.dropped} non-finite frames so far'
        )
        return True

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)


def main(args: list[str] | None = None) -> int:
    return ros_io.run(ReplayNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
