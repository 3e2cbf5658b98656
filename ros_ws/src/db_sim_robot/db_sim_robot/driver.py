"""How command frames drive the simulated DB: lockstep (by stamps) or live (by a clock).

Both pass every command through a :class:`~db_sim_robot.safety.CommandGuard` first, and
both hold the robot where it is (servo at its position, zero velocity, gravity torque fed
forward) when the command stream goes quiet for longer than ``stale_timeout_s``.

- :class:`LockstepDriver` advances the physics per command frame, by the time between its
  stamp and the last one's, tracking the Hermite curve between the two frames: the result
  depends on the stamps only, never on when the frames arrive. A stamp gap longer than
  ``stale_timeout_s`` is a silence: the robot holds for it, then approaches the next command
  from where it is.
- :class:`LiveDriver` advances the physics to the wall clock it is given, in physics steps,
  with the latest command held; the desired position moves toward it at most at the speed
  limit per step (a burst of frames is not a jump). A command takes its first step at once
  (the physics is then at most one step ahead of the clock), so its state can be reported
  without waiting for the next clock tick.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .safety import CommandGuard
from .simulation import DBSimulation

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class RobotState:
    """What the robot reports after a command: ``position`` [rad], ``velocity`` [rad/s],
    ``effort`` = torque applied [N·m], at simulated time ``time`` [s]."""

    position: FloatArray
    velocity: FloatArray
    effort: FloatArray
    time: float


def robot_state(sim: DBSimulation) -> RobotState:
    """The simulation's joint state now."""
    return RobotState(sim.q, sim.qd, sim.applied, sim.time)


class LockstepDriver:
    """Physics advanced per command frame by its stamp (deterministic).

    Args:
        sim: The simulation (already :meth:`~DBSimulation.reset`).
        guard: Checks every command; its start is the robot's pose.
        period_s: Time given to the first frame of a stream [s] (nominal frame period).
        stale_timeout_s: A stamp gap longer than this is a silence the robot holds in [s].
    """

    def __init__(
        self, sim: DBSimulation, guard: CommandGuard, period_s: float, stale_timeout_s: float
    ) -> None:
        self.sim = sim
        self.guard = guard
        self.period_s = period_s
        self.stale_timeout_s = stale_timeout_s
        self.last_stamp_ns: int | None = None
        self.holds = 0  # silences held
        self._frame: tuple[FloatArray, FloatArray, FloatArray] | None = None
        # physics time the stamps are ahead of the simulation [s]: the physics runs in whole
        # steps, the remainder is carried to the next frame (no drift from the stamps)
        self._owed_s = 0.0

    def restart(self) -> None:
        """The next frame starts a new stream (e.g. a new trial): it is approached from the
        robot's current state, within the speed limit."""
        self.last_stamp_ns = None
        self._frame = None

    def approach(self, q: FloatArray, speed: float, settle_s: float) -> int:
        """Move the robot to ``q`` and let it settle there, before a stream starts.

        The desired position moves in a straight line, every joint at most ``speed`` times its
        speed limit (all arrive together), with gravity fed forward; then the robot holds at
        ``q`` for ``settle_s`` [s]. So every trial starts at rest at its first command. The
        time is simulated before the stream's first stamp. Returns the physics steps.
        """
        sim = self.sim
        env = self.guard.envelope
        target = env.clip(q)
        start = env.clip(sim.q)
        span = np.abs(target - start) / (speed * env.max_velocity)
        n = int(np.ceil(float(np.max(span, initial=0.0)) / sim.dt))
        zero = np.zeros(len(sim.names))
        for k in range(1, n + 1):
            q_des = start + (target - start) * (k / n)
            qd_des = (target - start) / (n * sim.dt)
            sim.step(q_des, qd_des, sim.gravity_torque(q_des))
        steps = n + sim.hold(target, settle_s)
        self.guard.restart(target)
        self._frame = (target, zero, zero)
        self.last_stamp_ns = None
        return steps

    def command(
        self, stamp_ns: int, q: FloatArray, qd: FloatArray, tau_ff: FloatArray
    ) -> RobotState:
        """Execute one command frame; the state reached at its stamp."""
        sim = self.sim
        dt = self.period_s
        if self.last_stamp_ns is not None:
            gap = (stamp_ns - self.last_stamp_ns) * 1e-9
            if gap <= self.stale_timeout_s:
                dt = gap
            else:
                self.holds += 1
                self._owed_s += gap - self.period_s
                self._owed_s -= sim.hold(sim.q, self._owed_s) * sim.dt
                self._frame = None
        if self._frame is None or self.last_stamp_ns is None:
            if self._frame is None:  # not after approach(): from where the robot is
                self.guard.restart(sim.q)
            self._frame = (self.guard.last, np.zeros_like(q), tau_ff)
        q_safe, qd_safe = self.guard.apply(q, qd, dt)
        frame = (q_safe, qd_safe, tau_ff)
        self._owed_s += dt
        self._owed_s -= sim.track(self._frame, frame, self._owed_s) * sim.dt
        self._frame = frame
        self.last_stamp_ns = stamp_ns
        return robot_state(sim)


class LiveDriver:
    """Physics on its own clock, at the physics rate; the latest command is held.

    Args:
        sim: The simulation (already :meth:`~DBSimulation.reset`).
        guard: Checks every command; its start is the robot's pose.
        stale_timeout_s: Without a command for this long the robot holds [s]: its last
            setpoint, where the last command took it, gravity fed forward.
        max_catch_up_s: At most this much physics per :meth:`advance` [s]; a clock that
            jumps further is not caught up (counted in ``skipped_s``).
    """

    def __init__(
        self,
        sim: DBSimulation,
        guard: CommandGuard,
        stale_timeout_s: float,
        max_catch_up_s: float = 0.1,
    ) -> None:
        self.sim = sim
        self.guard = guard
        self.stale_timeout_s = stale_timeout_s
        self.max_catch_up_s = max_catch_up_s
        self.skipped_s = 0.0
        self.holds = 0
        zero = np.zeros(len(sim.names))
        self._target = (sim.q, zero, sim.gravity_torque(sim.q))
        self._desired = sim.q
        #: the stream's last frame interval [s] (a physics step before there is one)
        self._interval_s = sim.dt
        self._clock_s: float | None = None
        self._last_command_s: float | None = None
        self._last_stamp_ns: int | None = None
        self.holding = True
        #: clock time [s] the robot began to hold (None: it holds since its start)
        self.hold_since_s: float | None = None

    def command(
        self, now_s: float, stamp_ns: int, q: FloatArray, qd: FloatArray, tau_ff: FloatArray
    ) -> bool:
        """A command frame arrived at clock time ``now_s`` [s]; it is held from now on.

        Returns whether a physics step toward it was taken: the first step is taken at once
        unless the physics is already a step ahead of the clock (a burst of frames at one
        instant); the clock's next :meth:`advance` takes it then.
        """
        self.advance(now_s)
        if self.holding or self._last_stamp_ns is None:
            # from the held setpoint, a step as long as the stream's last frame interval
            self.guard.restart(self._desired)
            dt = self._interval_s
        else:
            dt = max((stamp_ns - self._last_stamp_ns) * 1e-9, self.sim.dt)
            self._interval_s = dt
        q_safe, qd_safe = self.guard.apply(q, qd, dt)
        self._target = (q_safe, qd_safe, tau_ff)
        self._last_command_s = now_s
        self._last_stamp_ns = stamp_ns
        self.holding = False
        return self.advance(now_s + self.sim.dt) > 0

    def advance(self, now_s: float) -> int:
        """Step the physics up to clock time ``now_s`` [s]; returns the steps taken."""
        if self._clock_s is None:
            self._clock_s = now_s
            return 0
        sim = self.sim
        if (
            not self.holding
            and self._last_command_s is not None
            and now_s - self._last_command_s > self.stale_timeout_s
        ):
            self.holding = True
            self.hold_since_s = self._last_command_s + self.stale_timeout_s
            self.holds += 1
            # the last setpoint, where the stream's last command took it: the stream resumes
            # from there (the velocity limiter continues from its last output)
            zero = np.zeros(len(sim.names))
            self._target = (self._desired, zero, sim.gravity_torque(self._desired))
        behind = now_s - self._clock_s
        if behind > self.max_catch_up_s:
            self.skipped_s += behind - self.max_catch_up_s
            self._clock_s = now_s - self.max_catch_up_s
        n = max(0, int((now_s - self._clock_s) / sim.dt))  # 0 while a command's step is ahead
        q_t, qd_t, ff = self._target
        reach = self.guard.envelope.max_velocity * sim.dt
        for _ in range(n):
            step = np.clip(q_t - self._desired, -reach, reach)
            self._desired = self._desired + step
            qd_des = qd_t if np.array_equal(self._desired, q_t) else step / sim.dt
            sim.step(self._desired, self.guard.envelope.clip_velocity(qd_des), ff)
        self._clock_s += n * sim.dt
        return n

    def state(self) -> RobotState:
        return robot_state(self.sim)
