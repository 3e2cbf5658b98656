"""The simulated DB (``db_sim_robot.simulation``): holding, sag, tracking, envelope, determinism
and the effort limit, on the shipped URDF and robot YAML."""

from __future__ import annotations

import numpy as np
import pytest
from db_sim_test_helpers import typical_pose

from db_sim_robot.simulation import DBSimulation
from humanoid_description.limits import load_limits
from humanoid_description.urdf import load_dynamics

#: How far the executed position may pass a position limit [rad]: MuJoCo's joint-limit
#: constraint is soft (time constant two physics steps, ``description.mujoco_model``), so a
#: joint pushed into its stop penetrates it by a few µrad (measured 6e-6 rad below).
LIMIT_PENETRATION_TOL = 1e-4


def record_steps(sim: DBSimulation, monkeypatch: pytest.MonkeyPatch) -> list[tuple]:
    """Every servo tick's ``(q_des, qd_des, q, applied)``, recorded after the physics step."""
    ticks: list[tuple] = []
    step = sim.step

    def recording_step(q_des: np.ndarray, qd_des: np.ndarray, tau_ff: np.ndarray) -> None:
        step(q_des, qd_des, tau_ff)
        ticks.append((np.array(q_des), np.array(qd_des), sim.q, sim.applied))

    monkeypatch.setattr(sim, 'step', recording_step)
    return ticks


def test_hold_with_gravity_feedforward_stays_put(sim: DBSimulation) -> None:
    q = typical_pose(sim)
    sim.reset(q)
    assert sim.time == 0.0
    assert sim.hold(q, 1.0) == 1000
    assert sim.time == pytest.approx(1.0)
    assert np.abs(sim.q - q).max() < 1e-3
    assert np.abs(sim.qd).max() < 1e-3


def test_pd_alone_sags_under_gravity(sim: DBSimulation) -> None:
    # The YAML: holding the typical pose with the servo alone, the elbows sag by ≈ 0.12 rad
    # (|g| / kp); measured here 0.122 rad at L_EB and 0.099 rad at L_SFE after 2 s.
    q = typical_pose(sim)
    sim.reset(q)
    zero = np.zeros(len(sim.names))
    for _ in range(2000):
        sim.step(q, zero, zero)
    sag = q - sim.q
    assert sag[sim.names.index('L_EB')] > 0.05
    assert sag[sim.names.index('R_EB')] > 0.05
    assert np.abs(sim.qd).max() < 1e-2  # settled: a sag, not a swing


def test_track_reaches_the_end_frame_of_a_slow_ramp(sim: DBSimulation) -> None:
    q0 = typical_pose(sim)
    q1 = q0.copy()
    for name, delta in (('L_EB', 0.2), ('R_SFE', 0.1), ('B_TR', 0.05), ('L_WFE', -0.1)):
        q1[sim.names.index(name)] += delta
    zero = np.zeros(len(sim.names))
    start = (q0, zero, sim.gravity_torque(q0))
    end = (q1, zero, sim.gravity_torque(q1))
    sim.reset(q0)
    assert sim.track(start, end, 2.0) == 2000
    assert sim.track(end, end, 0.5) == 500  # the end frame held: the robot comes to rest
    # Coulomb friction leaves a dead band of friction / kp (≤ 4.6e-3 rad) around the target
    friction = np.array([load_dynamics()[name].friction for name in sim.names])
    assert np.all(np.abs(sim.q - q1) <= friction / sim.kp + 5e-4)
    assert np.abs(sim.qd).max() < 1e-2


@pytest.mark.parametrize(
    ('duration', 'steps'), [(2.0, 2000), (1 / 120, 8), (0.0123, 12), (0.0004, 0), (0.0, 0)]
)
def test_track_returns_the_steps_taken(sim: DBSimulation, duration: float, steps: int) -> None:
    q = typical_pose(sim)
    zero = np.zeros(len(sim.names))
    frame = (q, zero, sim.gravity_torque(q))
    sim.reset(q)
    assert sim.track(frame, frame, duration) == steps == round(duration / sim.dt)
    assert sim.steps == steps


def test_interpolated_desired_stays_inside_the_envelope(
    sim: DBSimulation, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Both frames at L_EB's upper limit, moving toward it at the speed limit: the Hermite
    # curve between them, upper + h·v·s(2s − 1)(s − 1), overshoots the limit in its first half.
    j = sim.names.index('L_EB')
    upper, vmax = sim.envelope.max_position[j], sim.envelope.max_velocity[j]
    q = typical_pose(sim)
    q[j] = upper
    qd = np.zeros(len(sim.names))
    qd[j] = vmax
    duration = 0.1
    s = np.linspace(0.0, 1.0, 101)
    hermite = upper + duration * vmax * s * (2 * s - 1) * (s - 1)
    assert hermite.max() > upper + 0.02  # the case is real: unclipped, 0.025 rad past the stop
    frame = (q, qd, sim.gravity_torque(q))
    sim.reset(q)
    ticks = record_steps(sim, monkeypatch)
    for _ in range(10):
        sim.track(frame, frame, duration)
    q_des = np.array([t[0] for t in ticks])
    qd_des = np.array([t[1] for t in ticks])
    executed = np.array([t[2] for t in ticks])
    assert len(ticks) == 1000
    assert np.all(q_des >= sim.envelope.min_position) and np.all(
        q_des <= sim.envelope.max_position
    )
    assert np.all(np.abs(qd_des) <= sim.envelope.max_velocity)
    assert q_des[:, j].max() == upper  # clipped at the limit, not short of it
    assert executed[:, j].max() <= upper + LIMIT_PENETRATION_TOL


def frames_of_a_motion(sim: DBSimulation) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Half a second of 120 Hz frames: every joint on a sinusoid about the typical pose."""
    q0 = typical_pose(sim)
    amplitude = 0.1 * (sim.envelope.max_position - sim.envelope.min_position)
    phase = np.arange(len(sim.names))
    frames = []
    for i in range(61):
        t = i / 120
        q = sim.envelope.clip(q0 + amplitude * np.sin(2 * np.pi * t + phase))
        qd = amplitude * 2 * np.pi * np.cos(2 * np.pi * t + phase)
        frames.append((q, qd, sim.gravity_torque(q)))
    return frames


def test_same_frames_give_bitwise_identical_motion(sim: DBSimulation) -> None:
    frames = frames_of_a_motion(sim)
    runs = []
    for _ in range(2):
        fresh = DBSimulation()
        fresh.reset(frames[0][0])
        path = []
        for a, b in zip(frames, frames[1:], strict=False):
            fresh.track(a, b, 1 / 120)
            path.append(fresh.q)
        runs.append(np.array(path))
    assert np.array_equal(runs[0], runs[1])
    assert np.ptp(runs[0], axis=0).max() > 0.1  # it moved
    # a reset puts the same simulation back to the same start: the run repeats bitwise
    sim.reset(frames[0][0])
    for k, (a, b) in enumerate(zip(frames, frames[1:], strict=False)):
        sim.track(a, b, 1 / 120)
        assert np.array_equal(sim.q, runs[0][k])


def test_applied_torque_never_exceeds_the_effort_limit(
    sim: DBSimulation, monkeypatch: pytest.MonkeyPatch
) -> None:
    limits = load_limits()
    effort = np.array([limits[name].max_effort for name in sim.names])
    q = typical_pose(sim)
    sim.reset(q)
    ticks = record_steps(sim, monkeypatch)
    sign = np.where(np.arange(len(sim.names)) % 2 == 0, 1.0, -1.0)
    target = q + 100.0 * sign  # 100 rad away: kp · 100 is far above every effort limit
    zero = np.zeros(len(sim.names))
    commanded = []
    for _ in range(300):
        sim.step(target, zero, zero)
        commanded.append(sim.commanded)
    applied = np.array([t[3] for t in ticks])
    assert np.all(np.abs(np.array(commanded)).max(axis=0) > 5 * effort)  # a huge command
    assert np.all(np.abs(applied) <= effort * (1 + 1e-12))
    assert np.all(np.abs(applied).max(axis=0) >= 0.99 * effort)  # it saturates at the limit
