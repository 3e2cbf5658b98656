"""The robot's last line of safety: no command outside its position or speed limits is executed.

Whatever the graph upstream did, :class:`CommandGuard` makes each command frame lie inside
the joint's position range, limits its velocity to the speed limit, and limits the step from
the previous executed command to what the speed limit allows in the time between them (so a
jump, a burst or the first command of a stream far from the robot's pose is approached at
the speed limit, never taken at once). Every correction is counted per reason and joint. The
tolerance only keeps rounding noise of an already limited stream from being counted.

With a :class:`humanoid_description.collision.SelfCollision`, a command that would sink one
link into another by more than its margin is refused: the guard holds the last safe command (zero
velocity), counts it (``self_collision``, and per link pair) and remembers the deepest
refused penetration (:attr:`CommandGuard.refused_depth`) — the last line of safety against
self-collision; the repair belongs upstream.

Acceleration limits (``max_acceleration``, SPEC §2.6) are *checked*, not enforced: the
acceleration of a command is the change of its step velocity, ``(Δq_k/dt_k − Δq_{k−1}/dt_{k−1})
/ dt_k`` over executed commands, and each one beyond the limit is counted per joint
(:attr:`CommandGuard.exceeded`). The velocity limiter upstream enforces them. A guard that
clipped each step into an acceleration window without planning ahead would not stop where
a command stops (it overshoots and rings about the target, and cannot both keep the
position range and the bound after a jump), so it keeps the position and speed guarantees
and reports the acceleration ones. After :meth:`CommandGuard.restart` the first command's
own velocity ``qd`` is the reference (a stream's first frame carries the velocity it arrives
with); a command whose step the guard clamped restarts the reference the same way.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from humanoid_description.collision import SelfCollision
from humanoid_description.limits import LimitArrays

FloatArray = npt.NDArray[np.float64]

#: Relative slack of the checks: a limited stream's rounding is not a violation.
TOLERANCE = 1e-9
#: Relative slack of the step check: stamps are whole nanoseconds, so the time between two
#: frames — and the step it allows — is off by up to 1 ns in 8.3 ms at 120 Hz (1.2e-7).
STEP_TOLERANCE = 1e-6

CLAMP_REASONS = ('position', 'velocity', 'step', 'self_collision')
#: What the guard checks and counts without changing the command.
CHECK_REASONS = ('acceleration',)


class CommandGuard:
    """Clamps command frames into the robot's limits and counts what it clamped.

    Args:
        envelope: The robot's limits.
        start: Where the robot is [rad]: the first command's step is limited from here.
        collision: Refuse commands that interpenetrate (None: no self-collision check).
    """

    def __init__(
        self,
        envelope: LimitArrays,
        start: Sequence[float] | FloatArray,
        collision: SelfCollision | None = None,
    ) -> None:
        self.envelope = envelope
        self.collision = collision
        #: the deepest penetration of a refused command [m]
        self.refused_depth = 0.0
        self.clamped: Counter[str] = Counter()  # frames clamped, per reason
        self.clamped_joints: Counter[str] = Counter()  # 'reason:joint' → frames
        #: commands beyond a checked limit (``acceleration:joint`` → frames), not changed
        self.exceeded: Counter[str] = Counter()
        #: the largest |acceleration| / limit seen per joint (0 where no limit)
        self.acceleration_ratio = np.zeros(len(envelope.names))
        self.last = envelope.clip(np.asarray(start, dtype=np.float64))
        self._velocity: FloatArray | None = None  # step velocity of the last command [rad/s]

    def restart(self, q: Sequence[float] | FloatArray) -> None:
        """The next command's step is limited from ``q`` [rad] (the robot after a hold)."""
        self.last = self.envelope.clip(np.asarray(q, dtype=np.float64))
        self._velocity = None

    def apply(self, q: FloatArray, qd: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
        """The safe form of command ``(q, qd)`` arriving ``dt`` [s] after the last one.

        Returns:
            ``(q_safe, qd_safe)``: inside the position range, within the speed limit, and
            at most ``max_velocity · dt`` from the last safe command.
        """
        env = self.envelope
        slack = TOLERANCE * (1.0 + np.abs(q))
        q_safe = env.clip(q)
        at_range = np.abs(q_safe - q) > slack
        self._count('position', at_range)
        reach = env.max_velocity * max(dt, 0.0)
        step = q_safe - self.last
        limited = np.clip(step, -reach, reach)
        at_step = np.abs(limited - step) > slack + STEP_TOLERANCE * reach
        self._count('step', at_step)
        q_safe = self.last + limited
        qd_safe = env.clip_velocity(qd)
        if self.collision is not None:
            contact = self.collision.deepest(q_safe)
            if contact.depth > self.collision.margin:
                self.clamped['self_collision'] += 1
                self.clamped_joints[f'self_collision:{contact.a}-{contact.b}'] += 1
                self.refused_depth = max(self.refused_depth, contact.depth)
                self._velocity = None
                return self.last.copy(), np.zeros_like(qd_safe)
        self._count('velocity', np.abs(qd_safe - qd) > TOLERANCE * (1.0 + env.max_velocity))
        self._check_acceleration(limited, qd_safe, dt, at_range | at_step)
        self.last = q_safe
        return q_safe, qd_safe

    def _check_acceleration(
        self, step: FloatArray, qd: FloatArray, dt: float, clamped: npt.NDArray[np.bool_]
    ) -> None:
        """Count the joints whose step velocity changed by more than ``max_acceleration · dt``
        from the last command's (the reference restarts at a clamped or first command)."""
        if dt <= 0.0 or self._velocity is None:  # a stream's first command: its own velocity
            self._velocity = qd.copy()
            return
        velocity = step / dt
        amax = self.envelope.acceleration
        change = np.abs(velocity - self._velocity)
        allowed = amax * dt
        with np.errstate(invalid='ignore', divide='ignore'):
            ratio = np.where(np.isfinite(amax) & ~clamped, change / allowed, 0.0)
        self.acceleration_ratio = np.maximum(self.acceleration_ratio, ratio)
        slack = STEP_TOLERANCE * (allowed + np.abs(velocity)) + TOLERANCE
        beyond = (change > allowed + slack) & ~clamped
        for j in np.flatnonzero(beyond):
            self.exceeded[f'acceleration:{self.envelope.names[j]}'] += 1
        # a clamped joint's executed step is not the stream's: its own velocity is the reference
        self._velocity = np.where(clamped, qd, velocity)

    def _count(self, reason: str, mask: npt.NDArray[np.bool_]) -> None:
        if mask.any():
            self.clamped[reason] += 1
            for j in np.flatnonzero(mask):
                self.clamped_joints[f'{reason}:{self.envelope.names[j]}'] += 1
