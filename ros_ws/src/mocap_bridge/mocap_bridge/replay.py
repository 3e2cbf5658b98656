"""Replay of a motion file at its real timing: options and schedule (no ROS here).

Frame ``i`` of iteration ``k`` is stamped ``t0_k + i / rate_hz`` (trial time,
:func:`puppet_graph.trial.frame_stamp_ns`: the same
whatever the replay speed, so stamp-driven nodes downstream give the same result at any
speed) and sent at wall time ``t0_k + (i / rate_hz) / rate_scale``. ``rate_scale = inf``
sends as fast as the transport takes it. ``t0_k`` is the wall clock at the start, but never
before the previous trial's last stamp (stamps increase across trials at any speed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from puppet_graph.param_spec import check_ranges, ranged

from .errors import MocapBridgeError


class ReplayOptionsError(MocapBridgeError):
    """A replay parameter is out of range (the message names it)."""


@dataclass(frozen=True)
class ReplayOptions:
    """Parameters of the ``replay`` node (units: seconds, Hz ratios).

    Attributes:
        file: the motion file (.bvh, .amc, .c3d); '' with ``serve``.
        serve: instead of ``file``, play each request that arrives on ``trial/requests``
            (one iteration of a file, :class:`puppet_graph.trial.TrialRequest`) and answer on
            ``trial/request_status``; run until stopped (an orchestrator keeps one replay for
            all its trials, so no new process has to be discovered per trial).
        asf: skeleton of an AMC file ('' = look it up by the file name).
        rate_scale: replay speed, 1.0 = the file's rate; ``.inf`` = as fast as possible.
        iterations: how many times to play the trial (each one a trial with its events).
        first_iteration: the iteration index of the first one (an orchestrator that plays
            each iteration with its own replay process counts on).
        loop: play forever (iterations ignored).
        start_delay: wait before the first frame [s].
        performer_lead: a performer new to the graph: its URDF goes out this long [s]
            before its first frame, for the stages to set the performer up meanwhile (the
            IK mapper builds its kinematics: 0.1-0.3 s on a loaded 2-core machine), as a
            capture system's skeleton calibration precedes the take; frames that arrived
            during the set-up would reach the robot late by as much.
        iteration_pause: pause between iterations [s].
        wait_for_robot: before the next iteration, wait up to this long [s] for the robot's
            state (``db/joint_states``) to reach the last frame of the one before (0 = do not
            wait): a lockstep graph is still executing a trial when its source has sent it, by
            the chain's lookahead and more, and a trial that starts meanwhile cuts it short
            for the learner. The launch file sets it in lockstep mode (``run_trials`` asks
            for each trial itself).
        trial: trial label ('' = the file's stem).
        frame_id: ``header.frame_id`` of the joint states (a TF frame: not empty).
        wait_for_subscribers: wait until this many subscriptions match the joint-state and
            the description publishers before starting (0 = do not wait).
        wait_for_event_subscribers: the same for the trial-event publisher (every buffering
            stage listens to events, not only the stages fed by this node; -1 = as
            ``wait_for_subscribers``).
        wait_timeout: give up waiting after this long [s] (then start anyway, with a warning).
        exit_when_done: end the process after the last iteration.
        length_unit: BVH metres per file unit (0 = infer from the skeleton).
        max_gap_s: C3D: longest marker gap filled by interpolation [s].
    """

    file: str = ''
    serve: bool = False
    asf: str = ''
    rate_scale: float = ranged(1.0, 0.0, math.inf, low_open=True, high_open=False)
    iterations: int = ranged(1, 1)
    first_iteration: int = ranged(0, 0)
    loop: bool = False
    start_delay: float = ranged(0.0, 0.0)
    performer_lead: float = ranged(0.5, 0.0)
    iteration_pause: float = ranged(0.5, 0.0)
    wait_for_robot: float = ranged(0.0, 0.0)
    trial: str = ''
    frame_id: str = 'world'
    wait_for_subscribers: int = ranged(0, 0)
    wait_for_event_subscribers: int = ranged(-1, -1)
    wait_timeout: float = ranged(10.0, 0.0)
    exit_when_done: bool = True
    length_unit: float = ranged(0.0, 0.0)
    max_gap_s: float = ranged(0.1, 0.0, math.inf, high_open=False)  # .inf = fill every gap

    def __post_init__(self) -> None:
        if not self.file and not self.serve:
            raise ReplayOptionsError("parameter 'file' is required: the motion file to replay")
        check_ranges(self, ReplayOptionsError)
        if not self.frame_id.strip():  # TF has no frame without a name
            raise ReplayOptionsError(
                f"parameter 'frame_id': expected a TF frame name (e.g. 'world'), "
                f'got {self.frame_id!r}'
            )


def send_offset_s(index: int, rate_hz: float, rate_scale: float) -> float:
    """Wall time from the trial's start at which frame ``index`` is sent [s]."""
    return 0.0 if math.isinf(rate_scale) else index / rate_hz / rate_scale
