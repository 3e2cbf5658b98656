"""The command guard (``db_sim_robot.safety``) and the drivers that put it in front of the
simulated DB (``db_sim_robot.driver``): what is clamped, what is counted, and how a stamp gap,
a silence, a far first command and a burst are executed."""

from __future__ import annotations

import math

import numpy as np
import pytest
from db_sim_test_helpers import typical_pose
from hypothesis import given, settings
from hypothesis import strategies as st

from db_sim_robot.driver import LiveDriver, LockstepDriver
from db_sim_robot.safety import TOLERANCE, CommandGuard
from db_sim_robot.simulation import DBSimulation
from humanoid_description.limits import LimitArrays, limit_arrays, load_limits

PROPERTY = settings(max_examples=60, derandomize=True, deadline=None, database=None)
RATE_HZ = 120.0
DT = 1.0 / RATE_HZ


@pytest.fixture(scope='module')
def envelope() -> LimitArrays:
    """The DB's limits, all 20 joints in URDF order."""
    limits = load_limits()
    return limit_arrays(limits, list(limits))


def mid(envelope: LimitArrays) -> np.ndarray:
    return 0.5 * (envelope.min_position + envelope.max_position)


def index(envelope: LimitArrays, name: str) -> int:
    return envelope.names.index(name)


# --- CommandGuard ---------------------------------------------------------------------------
def test_envelope_from_limits_keeps_the_requested_order(envelope: LimitArrays) -> None:
    limits = load_limits()
    picked = limit_arrays(limits, ['R_EB', 'B_TR'])
    assert picked.names == ('R_EB', 'B_TR')
    assert picked.max_position.tolist() == [
        limits['R_EB'].max_position,
        limits['B_TR'].max_position,
    ]
    assert picked.max_velocity.tolist() == [
        limits['R_EB'].max_velocity,
        limits['B_TR'].max_velocity,
    ]
    assert len(envelope.names) == 20


def test_out_of_range_positions_are_clamped_and_counted(envelope: LimitArrays) -> None:
    start = mid(envelope)
    guard = CommandGuard(envelope, start)
    q = start.copy()
    eb, tr = index(envelope, 'L_EB'), index(envelope, 'B_TR')
    q[eb] = envelope.max_position[eb] + 0.5
    q[tr] = envelope.min_position[tr] - 0.5
    # a long dt: the step limit does not bind, only the range does
    q_safe, qd_safe = guard.apply(q, np.zeros_like(q), 10.0)
    assert q_safe[eb] == envelope.max_position[eb]
    assert q_safe[tr] == envelope.min_position[tr]
    others = np.ones(len(q), dtype=bool)
    others[[eb, tr]] = False
    assert np.array_equal(q_safe[others], q[others])
    assert guard.clamped == {'position': 1}
    assert guard.clamped_joints == {'position:L_EB': 1, 'position:B_TR': 1}
    assert np.array_equal(guard.last, q_safe)
    guard.apply(q, np.zeros_like(q), 10.0)
    assert guard.clamped['position'] == 2
    assert guard.clamped_joints['position:L_EB'] == 2


def test_a_velocity_spike_is_clamped(envelope: LimitArrays) -> None:
    start = mid(envelope)
    guard = CommandGuard(envelope, start)
    qd = np.zeros_like(start)
    j = index(envelope, 'R_SFE')
    qd[j] = -50.0
    q_safe, qd_safe = guard.apply(start, qd, DT)
    assert qd_safe[j] == -envelope.max_velocity[j]
    assert np.count_nonzero(qd_safe) == 1
    assert np.array_equal(q_safe, start)
    assert guard.clamped == {'velocity': 1}
    assert guard.clamped_joints == {'velocity:R_SFE': 1}


def test_a_jump_is_limited_to_the_speed_limit_and_then_approached(envelope: LimitArrays) -> None:
    start = mid(envelope)
    guard = CommandGuard(envelope, start)
    j = index(envelope, 'L_EB')
    target = start.copy()
    target[j] = envelope.max_position[j] - 0.01  # 1.04 rad away: 47.5 frames at the speed limit
    reach = envelope.max_velocity[j] * DT
    q_safe, _ = guard.apply(target, np.zeros_like(target), DT)
    assert q_safe[j] == pytest.approx(start[j] + reach, abs=1e-15)
    assert guard.clamped == {'step': 1}
    assert guard.clamped_joints == {'step:L_EB': 1}
    # the same command again and again: the output walks to it at the speed limit
    outputs = [q_safe[j]]
    for _ in range(100):
        outputs.append(guard.apply(target, np.zeros_like(target), DT)[0][j])
    steps = np.diff([start[j], *outputs])
    frames = math.ceil((target[j] - start[j]) / reach)  # 48
    assert np.allclose(steps[: frames - 1], reach, rtol=0, atol=1e-12)
    assert outputs[frames - 1] == target[j]
    assert np.all(np.array(outputs[frames - 1 :]) == target[j])
    assert guard.clamped['step'] == frames - 1  # the last, shorter step is not a clamp
    assert set(guard.clamped_joints) == {'step:L_EB'}


def test_a_limited_stream_is_not_counted(envelope: LimitArrays) -> None:
    # Every joint on a sinusoid spanning its whole range whose peak speed is its speed limit
    # (amplitude · ω = max_velocity): touching every limit, violating none but by rounding.
    amplitude = 0.5 * (envelope.max_position - envelope.min_position)
    omega = envelope.max_velocity / amplitude
    centre = mid(envelope)
    guard = CommandGuard(envelope, centre)
    for i in range(1, 600):
        phase = omega * i * DT
        q = centre + amplitude * np.sin(phase)
        qd = amplitude * omega * np.cos(phase)
        q_safe, qd_safe = guard.apply(q, qd, DT)
        assert np.allclose(q_safe, q, rtol=0, atol=1e-12)
        assert np.allclose(qd_safe, qd, rtol=0, atol=1e-12)
    assert sum(guard.clamped.values()) == 0, guard.clamped
    # a ramp at exactly the speed limit, up to the upper limit and held there
    guard = CommandGuard(envelope, envelope.min_position)
    reach = envelope.max_velocity * DT
    for i in range(1, 2000):
        q = np.minimum(envelope.min_position + i * reach, envelope.max_position)
        qd = np.where(q < envelope.max_position, envelope.max_velocity, 0.0)
        guard.apply(q, qd, DT)
    assert sum(guard.clamped.values()) == 0, guard.clamped
    assert np.array_equal(guard.last, envelope.max_position)


def test_tolerance_is_slack_for_rounding_only(envelope: LimitArrays) -> None:
    start = mid(envelope)
    j = index(envelope, 'L_SAA')
    q = start.copy()
    q[j] = envelope.max_position[j] * (1 + 10 * TOLERANCE)  # well past rounding: counted
    guard = CommandGuard(envelope, envelope.max_position)
    guard.apply(q, np.zeros_like(q), 10.0)
    assert guard.clamped == {'position': 1}
    q[j] = envelope.max_position[j] * (1 + 0.1 * TOLERANCE)  # rounding: clamped but not counted
    guard = CommandGuard(envelope, envelope.max_position)
    q_safe, _ = guard.apply(q, np.zeros_like(q), 10.0)
    assert q_safe[j] == envelope.max_position[j]
    assert sum(guard.clamped.values()) == 0


def test_restart_limits_the_next_step_from_the_given_pose(envelope: LimitArrays) -> None:
    start = mid(envelope)
    guard = CommandGuard(envelope, start)
    far = envelope.min_position.copy()
    guard.restart(far)
    assert np.array_equal(guard.last, far)
    q_safe, _ = guard.apply(far, np.zeros_like(far), DT)
    assert np.array_equal(q_safe, far)
    assert sum(guard.clamped.values()) == 0
    guard.restart(envelope.max_position + 1.0)  # outside the range: the start is clipped into it
    assert np.array_equal(guard.last, envelope.max_position)
    q_safe, _ = guard.apply(envelope.min_position, np.zeros_like(far), DT)
    reach = envelope.max_velocity * DT
    assert np.allclose(q_safe, envelope.max_position - reach, rtol=0, atol=1e-12)
    # the start of a guard is clipped as well
    assert np.array_equal(
        CommandGuard(envelope, envelope.min_position - 3.0).last, envelope.min_position
    )


SMALL = LimitArrays(
    ('a', 'b', 'c'),
    np.array([-1.0, 0.0, -0.2]),
    np.array([1.0, 2.5, 0.3]),
    np.array([2.0, 0.5, 10.0]),
)
finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@given(
    start=st.lists(finite, min_size=3, max_size=3),
    commands=st.lists(
        st.tuples(
            st.lists(finite, min_size=3, max_size=3),
            st.lists(finite, min_size=3, max_size=3),
            st.one_of(st.just(0.0), st.floats(1e-6, 2.0), st.floats(-1.0, 0.0)),
        ),
        min_size=1,
        max_size=40,
    ),
)
@PROPERTY
def test_outputs_stay_inside_the_envelope(
    start: list[float], commands: list[tuple[list[float], list[float], float]]
) -> None:
    guard = CommandGuard(SMALL, start)
    last = guard.last.copy()
    assert np.all((last >= SMALL.min_position) & (last <= SMALL.max_position))
    for q, qd, dt in commands:
        q_safe, qd_safe = guard.apply(np.array(q), np.array(qd), dt)
        assert np.all((q_safe >= SMALL.min_position) & (q_safe <= SMALL.max_position)), (
            q_safe,
            last,
        )
        assert np.all(np.abs(qd_safe) <= SMALL.max_velocity)
        assert np.all(np.abs(q_safe - last) <= SMALL.max_velocity * max(dt, 0.0) + 1e-12)
        last = q_safe


# --- drivers --------------------------------------------------------------------------------
def stamp(i: int) -> int:
    return round(i * 1e9 / RATE_HZ)


def test_lockstep_holds_through_a_stamp_gap(
    sim: DBSimulation, monkeypatch: pytest.MonkeyPatch
) -> None:
    q0 = typical_pose(sim)
    sim.reset(q0)
    driver = LockstepDriver(sim, CommandGuard(sim.envelope, sim.q), DT, 0.1)
    j = sim.names.index('L_EB')
    held: list[tuple[np.ndarray, np.ndarray, float]] = []
    hold = sim.hold

    def recording_hold(q: np.ndarray, duration: float) -> int:
        before = sim.q
        n = hold(q, duration)
        held.append((before, sim.q, n * sim.dt))
        return n

    monkeypatch.setattr(sim, 'hold', recording_hold)

    def command(i: int) -> np.ndarray:
        t = i * DT
        q = q0.copy()
        q[j] += 0.2 * math.sin(2 * math.pi * 0.5 * t)
        qd = np.zeros_like(q)
        qd[j] = 0.2 * math.pi * math.cos(2 * math.pi * 0.5 * t)
        return driver.command(stamp(i), q, qd, sim.gravity_torque(q)).position

    for i in range(60):  # 0.5 s of motion
        command(i)
    assert driver.holds == 0
    gap = 120  # the next frame is stamped 1 s later
    after = command(59 + gap)
    assert driver.holds == 1
    assert len(held) == 1
    before, at_end, duration = held[0]
    assert abs(duration - (1.0 - DT)) <= sim.dt  # the gap less the frame it leads into
    assert np.abs(at_end - before).max() < 0.01  # the robot held during the gap
    # after the gap the next command is approached from the robot, within the speed limit
    assert np.all(np.abs(after - at_end) <= sim.envelope.max_velocity * DT * 1.5)
    for i in range(60 + gap, 120 + gap):  # the stream goes on: no more holds
        command(i)
    assert driver.holds == 1
    assert driver.last_stamp_ns == stamp(119 + gap)


def test_lockstep_approaches_a_far_first_command_at_the_speed_limit(sim: DBSimulation) -> None:
    q0 = typical_pose(sim)
    sim.reset(q0)
    guard = CommandGuard(sim.envelope, sim.q)
    driver = LockstepDriver(sim, guard, DT, 0.1)
    target = q0.copy()
    j = sim.names.index('L_EB')
    target[j] = sim.envelope.max_position[j] - 0.05  # 1 rad away
    zero = np.zeros_like(q0)
    ff = sim.gravity_torque(target)
    commanded = [guard.last.copy()]
    velocity = []
    for i in range(120):
        state = driver.command(stamp(i), target, zero, ff)
        commanded.append(guard.last.copy())
        velocity.append(state.velocity)
    steps = np.abs(np.diff(np.array(commanded), axis=0))
    # the stamps' gaps (8333333 or 8333334 ns) times the speed limit
    gaps = np.array([DT, *(np.diff([stamp(i) for i in range(120)]) * 1e-9)])
    reach = gaps[:, None] * sim.envelope.max_velocity
    assert np.all(steps <= reach + 1e-12)
    assert steps[:, j].max() == pytest.approx(reach[0, j])  # at the speed limit, not slower
    assert guard.clamped['step'] > 40  # 1 rad at 2.6 rad/s: ~46 frames limited
    # the robot follows the limited command: its speed stays near the limit (servo overshoot)
    assert np.abs(np.array(velocity)[:, j]).max() <= 1.2 * sim.envelope.max_velocity[j]
    assert abs(sim.q[j] - target[j]) < 0.02


def test_approach_moves_to_the_first_command_within_the_speed_limit(sim: DBSimulation) -> None:
    q0 = typical_pose(sim)
    sim.reset(q0)
    guard = CommandGuard(sim.envelope, sim.q)
    driver = LockstepDriver(sim, guard, DT, 0.1)
    target = q0.copy()
    j = sim.names.index('L_EB')
    target[j] = sim.envelope.max_position[j] + 1.0  # outside: approached to the limit, not beyond
    path = []
    step = sim.step

    def spy(q_des: np.ndarray, qd_des: np.ndarray, tau_ff: np.ndarray) -> None:
        path.append(q_des.copy())
        step(q_des, qd_des, tau_ff)

    sim.step = spy  # type: ignore[method-assign]
    steps = driver.approach(target, speed=0.5, settle_s=0.5)
    sim.step = step  # type: ignore[method-assign]
    desired = np.array(path)
    assert steps == len(desired)
    assert np.all(desired <= sim.envelope.max_position + 1e-12)
    speed = np.abs(np.diff(desired, axis=0)) / sim.dt
    assert np.all(speed <= 0.5 * sim.envelope.max_velocity + 1e-9)
    assert abs(sim.q[j] - sim.envelope.max_position[j]) < 5e-3  # at rest at the (clipped) target
    assert np.abs(sim.qd).max() < 0.05
    # the stream then starts from there: the first command is not a step
    state = driver.command(
        stamp(0), sim.envelope.clip(target), np.zeros_like(q0), np.zeros_like(q0)
    )
    assert guard.clamped['step'] == 0
    assert abs(state.position[j] - sim.envelope.max_position[j]) < 5e-3


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def tick(self, seconds: float) -> float:
        self.now += seconds
        return self.now


def test_live_driver_holds_when_the_commands_stop(sim: DBSimulation) -> None:
    q0 = typical_pose(sim)
    sim.reset(q0)
    driver = LiveDriver(sim, CommandGuard(sim.envelope, sim.q), stale_timeout_s=0.1)
    clock = FakeClock()
    assert driver.advance(clock.now) == 0  # the first call only starts the clock
    assert driver.holding
    target = q0.copy()
    target[sim.names.index('R_EB')] += 0.05
    driver.command(clock.tick(0.01), stamp(1), target, np.zeros_like(q0), sim.gravity_torque(q0))
    assert not driver.holding
    for _ in range(10):  # 0.1 s: not yet stale
        driver.advance(clock.tick(0.01))
    assert not driver.holding
    for _ in range(5):
        driver.advance(clock.tick(0.01))
    assert driver.holding
    assert driver.holds == 1
    positions = []
    for _ in range(100):  # a second of silence
        assert driver.advance(clock.tick(0.01)) in (9, 10, 11)  # whole steps, none lost
        positions.append(driver.state().position)
    assert driver.holding
    # it holds the last command (gravity fed forward): settled there, and still
    # (the first command, a step from rest checked over one physics step, was clamped)
    assert np.abs(positions[-1] - driver.guard.last).max() < 5e-3
    assert np.abs(positions[-1] - positions[50]).max() < 1e-3
    assert abs(driver.state().time - clock.now) <= sim.dt + 1e-9  # 1.16 s: the clock's
    assert driver.holds == 1


def test_live_driver_resumes_from_its_held_setpoint_without_a_clamp(sim: DBSimulation) -> None:
    # a 120 Hz stream at the elbow's speed limit stops (a trial's end), the robot holds, and
    # the next trial's stream continues from the last command (the velocity limiter's
    # continue_across_trials): its first frames are inside the limits of the held setpoint,
    # so none is clamped (it was: the hold took the lagging robot's position as the setpoint
    # and the first step was checked over one physics step, and ~50 frames of every live
    # trial were clamped)
    q0 = typical_pose(sim)
    sim.reset(q0)
    guard = CommandGuard(sim.envelope, sim.q)
    driver = LiveDriver(sim, guard, stale_timeout_s=0.1)
    clock = FakeClock()
    driver.advance(clock.now)
    elbow = sim.names.index('R_EB')
    step = 0.9 * sim.envelope.max_velocity[elbow] / 120
    zero = np.zeros_like(q0)
    ff = sim.gravity_torque(q0)
    target = q0.copy()
    for i in range(31):  # a quarter second from the pose at 90 % of the speed limit
        target[elbow] = q0[elbow] - i * step
        driver.command(clock.tick(1 / 120), stamp(i), target.copy(), zero, ff)
    assert abs(sim.q[elbow] - target[elbow]) > step  # the robot lags the command
    for _ in range(50):  # silence: the robot holds
        driver.advance(clock.tick(0.01))
    assert driver.holding
    assert abs(sim.q[elbow] - target[elbow]) < 0.01  # settled at the last command
    for i in range(31, 41):  # the next trial, 10 s later in stamps, on from the last command
        target[elbow] -= step
        driver.command(clock.tick(1 / 120), stamp(i + 1200), target.copy(), zero, ff)
    assert guard.clamped['step'] == 0
    assert np.array_equal(guard.last, target)  # the setpoint is the command, unchanged


def test_live_driver_limits_a_burst_to_the_speed_limit(
    sim: DBSimulation, monkeypatch: pytest.MonkeyPatch
) -> None:
    q0 = typical_pose(sim)
    sim.reset(q0)
    driver = LiveDriver(sim, CommandGuard(sim.envelope, sim.q), stale_timeout_s=1.0)
    desired: list[np.ndarray] = []
    step = sim.step

    def recording_step(q_des: np.ndarray, qd_des: np.ndarray, tau_ff: np.ndarray) -> None:
        desired.append(np.array(q_des))
        step(q_des, qd_des, tau_ff)

    monkeypatch.setattr(sim, 'step', recording_step)
    clock = FakeClock()
    driver.advance(clock.now)
    far = sim.envelope.min_position.copy()  # every joint at its lower limit: far from the pose
    zero = np.zeros_like(q0)
    stepped = [driver.command(clock.now, stamp(i), far, zero, zero) for i in range(120)]
    # a second of frames, all at one instant: the first takes its step at once, the others
    # find the physics a step ahead of the clock already
    assert stepped == [True] + [False] * 119
    assert len(desired) == 1
    for _ in range(50):  # 0.5 s of clock
        driver.advance(clock.tick(0.01))
    path = np.array([q0, *desired])
    vmax = sim.envelope.max_velocity
    assert abs(len(desired) - 500) <= 1  # 0.5 s in whole steps
    assert np.all(np.abs(np.diff(path, axis=0)) <= vmax * sim.dt + 1e-12)
    moved = np.abs(path[-1] - q0)
    elapsed = len(desired) * sim.dt
    assert np.all(moved <= vmax * elapsed + 1e-9)
    # joints far enough away move at the speed limit the whole time
    far_joints = np.abs(far - q0) > vmax * elapsed
    assert far_joints.any()
    assert np.allclose(moved[far_joints], vmax[far_joints] * elapsed, rtol=1e-9)


def test_live_physics_does_not_depend_on_how_often_the_clock_ticks(sim: DBSimulation) -> None:
    # the node's tick (live_tick_s) only says when the physics catches up with the clock: a
    # 120 Hz stream advanced every physics step or every 5 ms gives the same robot
    q0 = typical_pose(sim)
    elbow = sim.names.index('R_EB')
    ff = sim.gravity_torque(q0)
    zero = np.zeros_like(q0)

    def run(tick_steps: int) -> tuple[np.ndarray, np.ndarray, int]:
        sim.reset(q0)
        driver = LiveDriver(sim, CommandGuard(sim.envelope, sim.q), stale_timeout_s=0.1)
        driver.advance(0.0)
        reported = []
        for k in range(1, 601):  # 0.6 s of physics steps
            now = k * sim.dt
            if k % 8 == 0 and k <= 480:  # a command every 8 ms, then silence: the hold
                target = q0.copy()
                target[elbow] += 0.3 * math.sin(k * 0.01)
                assert driver.command(now, stamp(k), target, zero, ff)
                reported.append(driver.state().position)
            if k % tick_steps == 0:
                driver.advance(now)
        return np.array(reported), driver.state().position, driver.holds

    every_step = run(1)
    every_5_ms = run(5)
    assert np.array_equal(every_step[0], every_5_ms[0])  # the state reported per command
    assert np.array_equal(every_step[1], every_5_ms[1])
    assert every_step[2] == every_5_ms[2] == 1


def test_lockstep_physics_time_follows_the_stamps(sim: DBSimulation) -> None:
    # 120 Hz frames are 8.33 ms apart, the physics runs in 1 ms steps: the remainder is
    # carried, so the simulation stays within half a step of the stamps (it ran 4 % slow, 8
    # steps per frame, when every frame was rounded on its own).
    q0 = typical_pose(sim)
    sim.reset(q0)
    driver = LockstepDriver(sim, CommandGuard(sim.envelope, sim.q), DT, 0.1)
    zero = np.zeros_like(q0)
    ff = sim.gravity_torque(q0)
    for i in range(360):
        state = driver.command(stamp(i), q0, zero, ff)
        # the first frame is given one period, so frame i is reached at its stamp + DT
        assert abs(state.time - (stamp(i) * 1e-9 + DT)) <= 0.5 * sim.dt + 1e-9
    assert sim.steps == 3000
