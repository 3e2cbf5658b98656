"""What the learner node keeps per trial label, without ROS: the frames of the trial running
now, by trial time, and the feedforward learned for each label's next iteration.

Frame ``i`` of a trial is the one stamped exactly ``t0 + round(i · 1e9 / rate)`` (the
replay's stamps, ``puppet_graph.trial.frame_stamp_ns``, which every stage keeps); frames
with other stamps — outside the trial, or a robot driver's own, like ``db_sim``'s hold
frames stamped with its clock — are not used.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from puppet_graph.trial import frame_stamp_ns

from .errors import LearningError
from .learning import LearningOptions
from .robot_model import RobotDynamics, learned_feedforward

FloatArray = npt.NDArray[np.float64]

#: A trial with fewer of its frames recorded than this fraction is not learned from.
MIN_RECORDED = 0.9


@dataclass
class TrialRecording:
    """One trial in progress: its commands and the robot's response, by frame index."""

    label: str
    iteration: int
    t0_ns: int
    frames: int
    rate_hz: float
    feedforward: FloatArray
    joints: int
    desired: FloatArray = field(init=False)
    position: FloatArray = field(init=False)
    effort: FloatArray = field(init=False)

    def __post_init__(self) -> None:
        shape = (self.frames, self.joints)
        self.desired = np.full(shape, np.nan)
        self.position = np.full(shape, np.nan)
        self.effort = np.full(shape, np.nan)

    def index(self, stamp_ns: int) -> int | None:
        """The frame index of a trial frame's stamp, or None for any other stamp."""
        i = round((stamp_ns - self.t0_ns) * self.rate_hz / 1e9)
        if 0 <= i < self.frames and frame_stamp_ns(self.t0_ns, i, self.rate_hz) == stamp_ns:
            return i
        return None

    def stamps(self) -> list[int]:
        return [frame_stamp_ns(self.t0_ns, i, self.rate_hz) for i in range(self.frames)]

    @property
    def recorded(self) -> int:
        """Frames with both the command and the robot's state."""
        return int(np.sum(np.isfinite(self.position[:, 0]) & np.isfinite(self.desired[:, 0])))


def _fill(values: FloatArray) -> FloatArray:
    """Missing frames (NaN rows) linearly interpolated from the recorded ones."""
    good = np.isfinite(values[:, 0])
    if good.all():
        return values
    index = np.arange(len(values))
    return np.stack(
        [np.interp(index, index[good], values[good, j]) for j in range(values.shape[1])], axis=1
    )


class TrialMemory:
    """Learned feedforward per trial label, and the recording of the trial running now.

    Args:
        names: the robot joints, the order of every array.
        options: the learning rule.
        dynamics: the robot's mass matrix and damping (needed when the rule's model term is on).
        save_dir: if given, each learned feedforward is saved as ``<label>_<k>.npz`` there
            (``k``: the iteration it is for), and a trial whose label has nothing learned in
            this run takes its iteration's file from there if there is one: a learner that
            restarted mid-run goes on from what it had learned.
    """

    def __init__(
        self,
        names: tuple[str, ...],
        options: LearningOptions,
        dynamics: RobotDynamics | None = None,
        save_dir: Path | None = None,
    ) -> None:
        self.names = names
        self.options = options
        self.dynamics = dynamics
        self.save_dir = save_dir
        self.learned: dict[str, FloatArray] = {}
        self.current: TrialRecording | None = None
        self.lag_s = options.actuator_lag_s  # the lag the last learning step used [s]

    def start(
        self,
        label: str,
        iteration: int,
        t0_ns: int,
        frames: int,
        rate_hz: float,
        resume: bool = True,
    ) -> TrialRecording:
        """A trial starts: its feedforward is the one learned for ``label`` in this run, else
        (``resume``) the one saved for this iteration in ``save_dir``; zeros if none, or if
        the trial has a different length.

        Raises:
            LearningError: The saved file is unreadable or for other joints (names the
                file); nothing is started then.
        """
        ff = self.learned.get(label)
        if ff is None and resume and iteration > 0:
            ff = self.saved(label, iteration)
        if ff is None or len(ff) != frames:
            ff = np.zeros((frames, len(self.names)))
        self.current = TrialRecording(
            label, iteration, t0_ns, frames, rate_hz, ff, len(self.names)
        )
        return self.current

    def saved(self, label: str, iteration: int) -> FloatArray | None:
        """The feedforward saved for iteration ``iteration`` of ``label`` (learned from the
        one before), or None if ``save_dir`` has none.

        Raises:
            LearningError: The file is unreadable, or not ``(frames, J)`` finite values for
                this memory's joints.
        """
        if self.save_dir is None:
            return None
        path = self.save_dir / f'{label}_{iteration}.npz'
        if not path.is_file():
            return None
        try:
            with np.load(path) as data:
                names = tuple(str(n) for n in data['names'])
                ff = np.array(data['feedforward'], dtype=np.float64)
        except (OSError, KeyError, ValueError) as exc:
            raise LearningError(f'{path}: not a saved feedforward ({exc})') from None
        if names != self.names or ff.ndim != 2 or ff.shape[1] != len(names):
            raise LearningError(
                f'{path}: expected a feedforward for joints {list(self.names)}, got joints '
                f'{list(names)} and shape {ff.shape}'
            )
        if not np.isfinite(ff).all():
            raise LearningError(f'{path}: non-finite feedforward values')
        return ff

    def finish(self) -> tuple[TrialRecording, FloatArray | None] | None:
        """The running trial is over: learn from it; returns it and the learned feedforward
        (None: too few frames recorded to learn from). None if no trial was running."""
        trial, self.current = self.current, None
        if trial is None:
            return None
        if trial.recorded < MIN_RECORDED * trial.frames:
            return trial, None
        ff, self.lag_s = learned_feedforward(
            self.options, self.dynamics, trial.feedforward, _fill(trial.effort),
            _fill(trial.desired), _fill(trial.position), trial.rate_hz,
        )  # fmt: skip
        self.learned[trial.label] = ff
        if self.save_dir is not None:
            self.save_dir.mkdir(parents=True, exist_ok=True)
            np.savez_compressed(
                self.save_dir / f'{trial.label}_{trial.iteration + 1}.npz',
                names=np.array(self.names),
                t=np.arange(trial.frames) / trial.rate_hz,
                feedforward=ff,
            )
        return trial, ff
