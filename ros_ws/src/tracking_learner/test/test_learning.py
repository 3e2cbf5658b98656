"""The learning rule (``learning``), the assessment (``assessment``) and what the learner keeps
per trial (``trial_memory``), on synthetic signals whose answer is known."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from puppet_graph.trial import frame_stamp_ns
from tracking_learner.assessment import lag_ms, rms_error
from tracking_learner.errors import LearningError
from tracking_learner.learning import LearningOptions, identify_lag, next_feedforward
from tracking_learner.learning_params import learning_options
from tracking_learner.robot_model import RobotDynamics
from tracking_learner.trial_memory import MIN_RECORDED, TrialMemory

RATE = 120.0
EPS = np.finfo(np.float64).eps


def sines(n: int, rate: float, *freqs: float, amplitude: float = 1.0) -> np.ndarray:
    """``(n, len(freqs))``: one sinusoid per column [rad or N·m]."""
    t = np.arange(n)[:, None] / rate
    return amplitude * np.sin(2 * np.pi * np.array(freqs) * t + np.arange(len(freqs)))


# --- next_feedforward -----------------------------------------------------------------------
def test_defaults_are_the_papers_rule() -> None:
    rng = np.random.default_rng(1)
    recorded = rng.normal(0, 20, (200, 4))
    # the first trial runs without feedforward: the next one is the recorded torque, bitwise
    assert np.array_equal(next_feedforward(np.zeros_like(recorded), recorded, RATE), recorded)
    # later trials: ff + (τ − ff), the recorded torque up to the rounding of that sum
    ff = rng.normal(0, 20, recorded.shape)
    got = next_feedforward(ff, recorded, RATE, LearningOptions())
    np.testing.assert_allclose(got, recorded, rtol=0, atol=2 * EPS * 80)
    assert LearningOptions() == LearningOptions(1.0, 0.0, 0.0, 0.0)
    assert not LearningOptions().uses_model


def test_gain_scales_the_step() -> None:
    rng = np.random.default_rng(2)
    ff, recorded = rng.normal(0, 5, (2, 100, 3))
    full = next_feedforward(ff, recorded, RATE) - ff
    half = next_feedforward(ff, recorded, RATE, LearningOptions(gain=0.5)) - ff
    np.testing.assert_allclose(half, 0.5 * full, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(full, recorded - ff, rtol=1e-12, atol=1e-12)


def test_lowpass_removes_50_hz_and_keeps_1_hz() -> None:
    n = 480  # 4 s
    slow = sines(n, RATE, 1.0, 1.0)
    fast = 0.5 * sines(n, RATE, 50.0, 50.0)
    got = next_feedforward(np.zeros((n, 2)), slow + fast, RATE, LearningOptions(lowpass_hz=5.0))
    inner = slice(60, n - 60)  # away from the ends (filtfilt's edge transients)
    # 2nd-order Butterworth at 5 Hz, twice (zero-phase): gain 0.998 at 1 Hz, 1e-4 at 50 Hz
    np.testing.assert_allclose(got[inner], slow[inner], atol=0.01)
    t = np.arange(n)[inner] / RATE
    for j in range(2):  # what is left at 50 Hz: < 1 % of the 0.5 put in
        c = np.exp(-2j * np.pi * 50.0 * t)
        assert abs(2 * np.mean(got[inner, j] * c)) < 0.005
        assert abs(2 * np.mean((slow + fast)[inner, j] * c)) == pytest.approx(0.5, abs=0.01)
    # zero phase: the kept component is not delayed
    assert lag_ms(slow, got, RATE)[0] == pytest.approx(0.0, abs=1.0)


def test_lowpass_filters_the_whole_next_feedforward() -> None:
    # what the servo cannot follow does not build up over iterations: 50 Hz content already
    # in the feedforward is filtered out too, not only the update's
    n = 480
    slow = sines(n, RATE, 1.0, 1.0)
    fast = 0.5 * sines(n, RATE, 50.0, 50.0)
    got = next_feedforward(slow + fast, slow + fast, RATE, LearningOptions(lowpass_hz=5.0))
    inner = slice(60, n - 60)
    np.testing.assert_allclose(got[inner], slow[inner], atol=0.01)


def test_lowpass_must_be_below_nyquist() -> None:
    with pytest.raises(LearningError, match='lowpass_hz.*Nyquist'):
        next_feedforward(np.zeros((10, 1)), np.ones((10, 1)), RATE, LearningOptions(lowpass_hz=60))
    # a single frame has nothing to filter
    got = next_feedforward(np.zeros((1, 2)), np.ones((1, 2)), RATE, LearningOptions(lowpass_hz=5))
    assert np.array_equal(got, np.ones((1, 2)))


def first_order_lag(u_fine: np.ndarray, lag_s: float, fine_rate: float) -> np.ndarray:
    """``a`` with T ȧ = u − a, u held over each fine step (exact discretisation), a(0) = u(0)."""
    decay = math.exp(-1.0 / (fine_rate * lag_s))
    a = np.empty_like(u_fine)
    a[0] = u_fine[0]
    for k in range(1, len(u_fine)):
        a[k] = decay * a[k - 1] + (1 - decay) * u_fine[k - 1]
    return a


@pytest.mark.parametrize('lag_s', [0.01, 0.02, 0.03, 0.06])
def test_the_lag_is_identified_from_the_servo_command_and_the_applied_torque(
    lag_s: float,
) -> None:
    """The servo's command u = k_p·e + k_v·ė + τ_ff from an error and a feedforward; the
    actuators apply u through a first-order lag (12 kHz); sampled at 120 Hz, the lag comes
    back within 10 %."""
    up, n = 100, 360
    fine = RATE * up
    error_fine = 0.05 * sines(n * up, fine, 0.7, 1.3, 2.1)
    ff_fine = 5.0 * sines(n * up, fine, 0.4, 0.9, 1.7)
    kp, kv = np.array([300.0, 200.0, 100.0]), np.array([6.0, 4.0, 2.0])
    e_rate = np.gradient(error_fine, 1 / fine, axis=0)
    u_fine = kp * error_fine + kv * e_rate + ff_fine
    a_fine = np.stack([first_order_lag(u_fine[:, j], lag_s, fine) for j in range(3)], axis=1)
    got = identify_lag(error_fine[::up], ff_fine[::up], a_fine[::up], kp, kv, RATE)
    assert abs(got - lag_s) < 0.1 * lag_s, got


def test_no_change_of_torque_identifies_no_lag() -> None:
    still = np.ones((50, 2))
    assert identify_lag(np.zeros((50, 2)), still, still, [1.0, 1.0], [0.1, 0.1], RATE) == 0.0
    assert identify_lag(np.zeros((2, 2)), still[:2], still[:2], [1.0, 1.0], [0, 0], RATE) == 0.0


def test_actuator_lag_recovers_the_commanded_torque() -> None:
    lag_s, up = 0.02, 100  # the actuator at 12 kHz, sampled at 120 Hz
    fine = RATE * up
    n = 360
    u_fine = 10 * sines(n * up, fine, 1.0, 2.0)
    a_fine = np.stack([first_order_lag(u_fine[:, j], lag_s, fine) for j in range(2)], axis=1)
    u, applied = u_fine[::up], a_fine[::up]
    zero = np.zeros_like(u)
    recovered = next_feedforward(zero, applied, RATE, LearningOptions(actuator_lag_s=lag_s))
    inner = slice(1, n - 1)  # the ends use one-sided differences
    # 10 N·m at 2 Hz lags by T·ω = 0.25 rad: the applied torque misses u by ~2.5 N·m...
    assert np.abs(applied - u)[inner].max() > 2.0
    # ... the recovered command by < 0.05 N·m (central differences of a 120 Hz sampling)
    assert np.abs(recovered - u)[inner].max() < 0.05
    assert np.abs(recovered - u).max() < 0.5


def test_model_term_adds_the_missed_acceleration_torque() -> None:
    n = 480
    error = sines(n, RATE, 1.0, 0.5, amplitude=0.01)
    mass = np.broadcast_to(np.diag([0.4, 2.0]), (n, 2, 2))
    damping = np.array([1.0, 8.0])
    zero = np.zeros_like(error)
    options = LearningOptions(model_gain=0.5)
    got = next_feedforward(zero, zero, RATE, options, error=error, mass=mass, damping=damping)
    t = np.arange(n)[:, None] / RATE
    w = 2 * np.pi * np.array([1.0, 0.5])
    e_rate = 0.01 * w * np.cos(w * t + np.arange(2))
    e_acc = -(w**2) * error
    expected = 0.5 * (np.diag(mass[0]) * e_acc + damping * e_rate)
    inner = slice(2, n - 2)
    np.testing.assert_allclose(got[inner], expected[inner], rtol=0, atol=2e-4)


def test_model_term_needs_the_error_and_the_mass() -> None:
    options = LearningOptions(model_gain=1.0)
    assert options.uses_model
    ff = np.zeros((20, 2))
    mass = np.broadcast_to(np.eye(2), (20, 2, 2))
    with pytest.raises(LearningError, match='tracking error and mass'):
        next_feedforward(ff, ff, RATE, options)
    with pytest.raises(LearningError, match='tracking error and mass'):
        next_feedforward(ff, ff, RATE, options, error=ff)
    with pytest.raises(LearningError, match='tracking error and mass'):
        next_feedforward(ff, ff, RATE, options, mass=mass)
    with pytest.raises(LearningError, match=r'mass \(20, 3, 3\)'):
        next_feedforward(ff, ff, RATE, options, error=ff, mass=np.zeros((20, 3, 3)))
    with pytest.raises(LearningError, match=r'error \(19, 2\)'):
        next_feedforward(ff, ff, RATE, options, error=ff[1:], mass=mass)
    # without the model term they are not needed, and not used
    assert np.array_equal(next_feedforward(ff, ff, RATE, LearningOptions(), error=ff[1:]), ff)


@pytest.mark.parametrize(
    ('feedforward', 'recorded'),
    [((10, 2), (10, 3)), ((10, 2), (9, 2)), ((10,), (10,)), ((10, 2, 1), (10, 2, 1))],
)
def test_bad_shapes_are_errors(feedforward: tuple, recorded: tuple) -> None:
    with pytest.raises(LearningError, match='feedforward .* and recorded torque .*expected equal'):
        next_feedforward(np.zeros(feedforward), np.zeros(recorded), RATE)


@pytest.mark.parametrize(
    ('where', 'key'),
    [
        ('feedforward', 'feedforward'),
        ('recorded', 'recorded torque'),
        ('error', 'tracking error'),
        ('mass', 'mass matrix'),
    ],
)
@pytest.mark.parametrize('bad', [math.nan, math.inf])
def test_values_that_are_not_finite_are_errors_naming_the_frame(
    where: str, key: str, bad: float
) -> None:
    arrays = {name: np.zeros((30, 2)) for name in ('feedforward', 'recorded', 'error')}
    arrays['mass'] = np.tile(np.eye(2), (30, 1, 1))
    arrays[where][17, 1] = bad
    mass = arrays['mass']
    with pytest.raises(LearningError, match=f'^{key}: not finite at frame 17$'):
        next_feedforward(
            arrays['feedforward'],
            arrays['recorded'],
            RATE,
            LearningOptions(model_gain=1.0),
            error=arrays['error'],
            mass=mass,
        )


@pytest.mark.parametrize(
    ('kwargs', 'key'),
    [
        ({'gain': 0.0}, 'gain'),
        ({'gain': 2.0}, 'gain'),
        ({'gain': -0.5}, 'gain'),
        ({'gain': math.nan}, 'gain'),
        ({'lowpass_hz': -1.0}, 'lowpass_hz'),
        ({'lowpass_hz': math.inf}, 'lowpass_hz'),
        ({'lowpass_hz': math.nan}, 'lowpass_hz'),
        ({'actuator_lag_s': -0.01}, 'actuator_lag_s'),
        ({'actuator_lag_s': math.inf}, 'actuator_lag_s'),
        ({'actuator_lag_s': math.nan}, 'actuator_lag_s'),
        ({'model_gain': -1.0}, 'model_gain'),
        ({'model_gain': math.nan}, 'model_gain'),
    ],
)
def test_options_are_validated(kwargs: dict, key: str) -> None:
    with pytest.raises(LearningError, match=f'^{key}: expected'):
        LearningOptions(**kwargs)


def test_valid_options() -> None:
    options = LearningOptions(gain=1.99, lowpass_hz=0.1, actuator_lag_s=0.0, model_gain=3.0)
    assert options.uses_model
    assert LearningOptions(gain=1e-6).gain == 1e-6


def test_shipped_options_are_the_yaml() -> None:
    # config/learner.yaml: gain 1, a 9 Hz Q filter, the lag term (identified from each trial;
    # 20 ms as stated) and the model term at 0.8
    assert learning_options() == LearningOptions(1.0, 9.0, 0.02, 0.8, identify_lag=True)


# --- assessment -----------------------------------------------------------------------------
@pytest.mark.parametrize('seconds', [1.0, 2.0, 4.0])
def test_lag_of_a_delayed_sinusoid(seconds: float) -> None:
    n = int(seconds * RATE)
    t = np.arange(n)[:, None] / RATE
    freqs = np.array([0.5, 1.0, 2.0])
    desired = np.sin(2 * np.pi * freqs * t)
    executed = 0.8 * np.sin(2 * np.pi * freqs * (t - 0.025)) + 0.1  # smaller, offset, late
    got = lag_ms(desired, executed, RATE)
    np.testing.assert_allclose(got, 25.0, atol=1.0)
    np.testing.assert_allclose(lag_ms(desired, desired, RATE), 0.0, atol=1e-9)


def test_lag_of_a_delayed_reach() -> None:
    # one minimum-jerk move of 1 s inside 1.5 s: a short, non-stationary trial like HDM05's
    t = np.arange(180) / RATE

    def reach(time: np.ndarray) -> np.ndarray:
        s = np.clip((time - 0.25) / 1.0, 0, 1)
        return 10 * s**3 - 15 * s**4 + 6 * s**5

    desired = reach(t)[:, None]
    executed = reach(t - 0.025)[:, None]
    assert lag_ms(desired, executed, RATE)[0] == pytest.approx(25.0, abs=1.0)


def test_lag_of_a_joint_that_does_not_move_is_nan() -> None:
    n = 240
    desired = np.zeros((n, 3))
    desired[:, 0] = np.sin(np.arange(n) / RATE * 2 * np.pi)
    desired[:, 1] = 0.3  # still
    desired[:, 2] = 0.3 + 0.001 * np.sin(np.arange(n) / RATE)  # below min_range_rad
    executed = desired + 0.01
    got = lag_ms(desired, executed, RATE)
    assert got[0] == pytest.approx(0.0, abs=1e-9)
    assert math.isnan(got[1]) and math.isnan(got[2])
    assert not math.isnan(lag_ms(desired, executed, RATE, min_range_rad=1e-4)[2])


def test_lag_input_errors() -> None:
    with pytest.raises(LearningError, match='expected equal'):
        lag_ms(np.zeros((100, 2)), np.zeros((100, 3)), RATE)
    with pytest.raises(LearningError, match='too short'):
        lag_ms(np.zeros((61, 2)), np.zeros((61, 2)), RATE)  # 0.25 s = 30 frames: needs 62
    assert lag_ms(np.zeros((62, 1)), np.zeros((62, 1)), RATE).shape == (1,)


def test_rms_error() -> None:
    desired = np.zeros((4, 3))
    executed = np.array([[1.0, 0.0, 2.0]] * 4)
    assert rms_error(desired, executed) == pytest.approx(math.sqrt(5 / 3))
    assert rms_error(desired, executed, [0]) == pytest.approx(1.0)
    assert rms_error(desired, executed, [1]) == 0.0
    assert rms_error(desired, executed, (0, 2)) == pytest.approx(math.sqrt(2.5))


# --- TrialMemory ----------------------------------------------------------------------------
NAMES = ('a', 'b')
T0 = 1_700_000_000_123_456_789


def record(memory: TrialMemory, frames: int, skip: set[int] | None = None) -> np.ndarray:
    """Fill the running trial by stamps, as the node does; returns the efforts recorded."""
    trial = memory.current
    assert trial is not None
    effort = sines(frames, trial.rate_hz, 1.0, 3.0, amplitude=5.0)
    for i, stamp in enumerate(trial.stamps()):
        if skip and i in skip:
            continue
        k = trial.index(stamp)
        assert k == i
        trial.desired[k] = [0.1 * i, 0.2]
        trial.position[k] = [0.1 * i - 0.01, 0.2]
        trial.effort[k] = effort[i]
    return effort


def test_trial_memory_learns_from_a_finished_trial(tmp_path: Path) -> None:
    memory = TrialMemory(NAMES, LearningOptions(), save_dir=tmp_path / 'ff')
    assert memory.finish() is None  # no trial running
    trial = memory.start('wave', 0, T0, 100, RATE)
    assert memory.current is trial
    assert np.array_equal(trial.feedforward, np.zeros((100, 2)))
    assert trial.recorded == 0
    effort = record(memory, 100)
    assert trial.recorded == 100
    done = memory.finish()
    assert done is not None
    got, ff = done
    assert got is trial and memory.current is None
    assert ff is not None and np.array_equal(ff, effort)  # the paper's rule, from zero
    assert np.array_equal(memory.learned['wave'], ff)
    saved = np.load(tmp_path / 'ff' / 'wave_1.npz')
    assert saved['names'].tolist() == list(NAMES)
    assert np.array_equal(saved['feedforward'], ff)
    np.testing.assert_allclose(saved['t'], np.arange(100) / RATE)


def test_a_restarted_memory_goes_on_from_the_saved_feedforward(tmp_path: Path) -> None:
    first = TrialMemory(NAMES, LearningOptions(), save_dir=tmp_path / 'ff')
    first.start('wave', 0, T0, 100, RATE)
    record(first, 100)
    done = first.finish()
    assert done is not None and done[1] is not None
    learned = done[1]
    again = TrialMemory(NAMES, LearningOptions(), save_dir=tmp_path / 'ff')  # a restart
    assert np.array_equal(again.start('wave', 1, T0, 100, RATE).feedforward, learned)
    assert not again.start('wave', 0, T0, 100, RATE).feedforward.any()  # iteration 0: zero
    assert not again.start('wave', 2, T0, 100, RATE).feedforward.any()  # nothing saved for 2
    assert not again.start('wave', 1, T0, 100, RATE, resume=False).feedforward.any()
    assert (
        not TrialMemory(NAMES, LearningOptions()).start('wave', 1, T0, 100, RATE).feedforward.any()
    )
    np.savez(tmp_path / 'ff' / 'wave_3.npz', names=np.array(['a', 'c']), feedforward=learned)
    with pytest.raises(LearningError, match=r'wave_3\.npz: expected a feedforward for joints'):
        again.start('wave', 3, T0, 100, RATE)
    (tmp_path / 'ff' / 'wave_4.npz').write_text('not a file numpy wrote')
    with pytest.raises(LearningError, match=r'wave_4\.npz: not a saved feedforward'):
        again.start('wave', 4, T0, 100, RATE)
    assert again.current is not None and again.current.iteration == 1  # the failed starts: none


def test_a_trial_with_too_few_frames_is_not_learned_from() -> None:
    memory = TrialMemory(NAMES, LearningOptions())
    memory.start('wave', 0, T0, 100, RATE)
    missing = set(range(0, 100, 8))  # 13 of 100 frames lost: 87 % < 90 %
    record(memory, 100, skip=missing)
    assert memory.current is not None and memory.current.recorded < MIN_RECORDED * 100
    done = memory.finish()
    assert done is not None
    trial, ff = done
    assert ff is None
    assert 'wave' not in memory.learned


def test_missing_frames_are_interpolated() -> None:
    memory = TrialMemory(NAMES, LearningOptions())
    memory.start('wave', 0, T0, 100, RATE)
    effort = record(memory, 100, skip={10, 50, 51})  # 97 % recorded
    done = memory.finish()
    assert done is not None and done[1] is not None
    ff = done[1]
    np.testing.assert_allclose(ff[10], 0.5 * (effort[9] + effort[11]))
    np.testing.assert_allclose(ff[50], (2 * effort[49] + effort[52]) / 3)
    keep = np.ones(100, dtype=bool)
    keep[[10, 50, 51]] = False
    assert np.array_equal(ff[keep], effort[keep])


def test_a_label_seen_again_gets_its_learned_feedforward() -> None:
    memory = TrialMemory(NAMES, LearningOptions(gain=0.5))
    memory.start('wave', 0, T0, 100, RATE)
    effort = record(memory, 100)
    done = memory.finish()
    assert done is not None and done[1] is not None
    learned = done[1]
    np.testing.assert_allclose(learned, 0.5 * effort)
    again = memory.start('wave', 1, T0 + 10**10, 100, RATE)
    assert np.array_equal(again.feedforward, learned)
    assert again.iteration == 1
    # another label, or the same label with another length, starts from zero
    assert not memory.start('reach', 0, T0, 100, RATE).feedforward.any()
    assert not memory.start('wave', 2, T0, 101, RATE).feedforward.any()


def test_stamps_are_the_replays() -> None:
    memory = TrialMemory(NAMES, LearningOptions())
    trial = memory.start('wave', 0, T0, 500, RATE)
    stamps = trial.stamps()
    assert stamps == [frame_stamp_ns(T0, i, RATE) for i in range(500)]
    assert [trial.index(s) for s in stamps] == list(range(500))
    # only a trial frame's own stamp: not one a little off (a robot driver's own frames,
    # e.g. db_sim's hold frames stamped with its clock), nor one outside the trial
    assert trial.index(stamps[7] + 3_000_000) is None
    assert trial.index(stamps[7] - 1) is None
    assert trial.index(T0 - 5_000_000) is None
    assert trial.index(frame_stamp_ns(T0, 500, RATE)) is None


def test_trial_memory_with_the_model_term() -> None:
    names = ('L_SFE', 'L_SAA', 'L_HR', 'L_EB')
    dynamics = RobotDynamics(names)
    memory = TrialMemory(names, learning_options(), dynamics)
    trial = memory.start('reach', 0, T0, 120, RATE)
    q = 0.5 + 0.3 * sines(120, RATE, 0.5, 0.5, 0.5, 0.5)
    for i, stamp in enumerate(trial.stamps()):
        k = trial.index(stamp)
        trial.desired[k] = q[i]
        trial.position[k] = q[max(i - 3, 0)]  # 25 ms late
        trial.effort[k] = 2.0
    done = memory.finish()
    assert done is not None and done[1] is not None
    ff = done[1]
    assert ff.shape == (120, 4) and np.isfinite(ff).all()
    # the model term is on: the result is not the (filtered, scaled) recorded torque alone
    alone = TrialMemory(names, LearningOptions(0.9, 5.0, 0.02, 0.0))
    trial = alone.start('reach', 0, T0, 120, RATE)
    trial.desired[:], trial.position[:], trial.effort[:] = q, q, 2.0
    done_alone = alone.finish()
    assert done_alone is not None and done_alone[1] is not None
    assert np.abs(ff - done_alone[1]).max() > 1e-3
    assert dynamics.mass(q[:2]).shape == (2, 4, 4)
