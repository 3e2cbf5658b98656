"""Feedforward learning from one trial to the next (SPEC §2.4; no ROS here).

Trial ``k`` is executed with feedforward ``τ_ff,k(t)``; the robot's applied torque ``a_k(t)``
and joint angles ``q_k(t)`` are recorded, keyed by trial time (frame ``i`` at the trial's
rate), with the tracking error ``e_k = q_des − q_k``. The next trial's feedforward is

    u_k         = a_k + T·ȧ_k                                  (the servo's command)
    c_k         = u_k − τ_ff,k + β·(1 + T·d/dt)(M(q_k)·ë_k + D·ė_k)
    τ_ff,k+1    = F(τ_ff,k + γ·c_k)

- ``T`` (``actuator_lag_s``): the actuator's first-order lag; ``u_k`` is then the torque
  the servo commanded, recovered from the torque applied (0: use the applied torque).
- ``β`` (``model_gain``): the torque the robot's own dynamics (mass matrix ``M``, joint
  damping ``D``) would have needed for the acceleration it missed — the inverse of the
  plant on the error, the usual model-based learning operator of iterative learning control.
- ``γ`` (``gain``) and ``F`` (``lowpass_hz``, a zero-phase 2nd-order Butterworth; 0 = none):
  the learning gain and the "Q filter" of iterative learning control. Filtering the whole
  next feedforward, not only the update, keeps what the servo cannot follow (above the
  cutoff) from building up over iterations: the error then converges instead of growing.

**The lag, identified from each trial** (``identify_lag``, issue 18). A real robot's lag is not
the one its documents state. The servo's torque command ``u = k_p·e + k_v·ė + τ_ff`` is known to
the learner (the servo's gains, the tracking error, the feedforward it sent); the actuators lag
behind it, ``a + T·ȧ = u``; so each trial gives ``T`` by least squares (:func:`identify_lag`),
and the learning step uses that instead of ``actuator_lag_s``. Measured on the 40 HDM05 demo
trials (``bench/bench_mismatch.py``): with the stated 20 ms against a plant of 30 ms, masses
±20 %, friction ×2 (``realistic``) the RMS after two iterations was 0.206 of the first trial's
(median; worst 0.270), identified 0.155 (0.227); against a 60 ms plant 0.513 and 0.365
(before the self-collision repair; with it 0.205 (0.270) and 0.153 (0.290)).

With the defaults — ``γ = 1``, no filter, ``T = 0``, ``β = 0`` — this is the paper's rule,
``τ_ff,k+1(t) = τ_k(t)``: the torque recorded on trial ``k`` (feedback-error learning).
Measured on the HDM05 trials (docs/assessment.md): the paper's rule alone does not
converge on our simulated DB (the fast, velocity-limited arm motions put most of the lag
error near the servo's crossover, where feedback-error learning amplifies it); the shipped
``config/learner.yaml`` turns on the lag and model terms and the filter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.signal import butter, sosfiltfilt

from puppet_graph.param_spec import check_ranges, ranged

from .errors import LearningError

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class LearningOptions:
    """Parameters of the learning rule (defaults: the paper's rule).

    Attributes:
        gain: learning gain γ, in (0, 2) (1 = take the recorded torque as it is).
        lowpass_hz: cutoff of the zero-phase low-pass filter F [Hz] (0 = no filter).
        actuator_lag_s: the actuator's lag T [s] (0 = learn from the applied torque).
        model_gain: weight β of the model term (0 = none).
        identify_lag: identify T from each trial (:func:`identify_lag`) instead of taking
            ``actuator_lag_s``.
    """

    gain: float = ranged(1.0, 0.0, 2.0, low_open=True, high_open=True, live=True)
    lowpass_hz: float = ranged(0.0, 0.0, live=True)
    actuator_lag_s: float = ranged(0.0, 0.0, live=True)
    model_gain: float = ranged(0.0, 0.0)  # not live: a model term needs the robot's dynamics
    identify_lag: bool = False  # not live: it needs the servo's gains

    @property
    def uses_model(self) -> bool:
        """The rule needs the robot: its dynamics (the model term) or its servo gains."""
        return self.model_gain != 0.0 or self.identify_lag

    def __post_init__(self) -> None:
        check_ranges(self, LearningError)


def _rate(x: FloatArray, rate_hz: float) -> FloatArray:
    """Time derivative per frame (central differences; one-sided at the ends)."""
    if len(x) < 2:
        return np.zeros_like(x)
    result: FloatArray = np.gradient(x, 1.0 / rate_hz, axis=0)
    return result


def _with_lag(x: FloatArray, lag_s: float, rate_hz: float) -> FloatArray:
    """``(1 + T d/dt) x``: what goes into a first-order lag of time constant T to give ``x``."""
    return x + lag_s * _rate(x, rate_hz) if lag_s > 0 else x


def next_feedforward(
    feedforward: npt.ArrayLike,
    recorded: npt.ArrayLike,
    rate_hz: float,
    options: LearningOptions | None = None,
    error: npt.ArrayLike | None = None,
    mass: npt.ArrayLike | None = None,
    damping: npt.ArrayLike | None = None,
) -> FloatArray:
    """The feedforward of the next trial (the rule in the module docstring).

    Args:
        feedforward: ``(N, J)`` feedforward of this trial [N·m] per frame.
        recorded: ``(N, J)`` torque applied during this trial [N·m] per frame.
        rate_hz: the trial's frame rate [Hz].
        options: the rule's parameters (default: the paper's rule).
        error: ``(N, J)`` tracking error desired − executed [rad] (for the model term).
        mass: ``(N, J, J)`` the robot's mass matrix at the executed poses [kg·m²] (model term).
        damping: ``(J,)`` joint damping [N·m·s/rad] (model term; default none).

    Returns:
        ``(N, J)`` feedforward of the next trial [N·m].

    Raises:
        LearningError: shapes differ, a value is not finite, the model term lacks its inputs,
            or the cutoff is not below the Nyquist frequency.
    """
    opts = options or LearningOptions()
    ff = np.asarray(feedforward, dtype=np.float64)
    tau = np.asarray(recorded, dtype=np.float64)
    if ff.ndim != 2 or ff.shape != tau.shape:
        raise LearningError(
            f'feedforward {ff.shape} and recorded torque {tau.shape}: expected equal (N, J)'
        )
    _check_finite('feedforward', ff)
    _check_finite('recorded torque', tau)
    correction = _with_lag(tau, opts.actuator_lag_s, rate_hz) - ff
    if opts.uses_model:
        if error is None or mass is None:
            raise LearningError('model_gain > 0: the tracking error and mass matrices are needed')
        e = np.asarray(error, dtype=np.float64)
        m = np.asarray(mass, dtype=np.float64)
        if e.shape != ff.shape or m.shape != (*ff.shape, ff.shape[1]):
            raise LearningError(
                f'error {e.shape} and mass {m.shape}: expected {ff.shape} and '
                f'{(*ff.shape, ff.shape[1])}'
            )
        _check_finite('tracking error', e)
        _check_finite('mass matrix', m)
        e_rate = _rate(e, rate_hz)
        missing = np.einsum('nij,nj->ni', m, _rate(e_rate, rate_hz))
        if damping is not None:
            missing = missing + np.asarray(damping, dtype=np.float64) * e_rate
        correction = correction + opts.model_gain * _with_lag(
            missing, opts.actuator_lag_s, rate_hz
        )
    if opts.lowpass_hz > 0:
        if opts.lowpass_hz >= rate_hz / 2:
            raise LearningError(
                f'lowpass_hz: {opts.lowpass_hz} Hz is not below the Nyquist frequency '
                f'{rate_hz / 2:g} Hz'
            )
    result: FloatArray = ff + opts.gain * correction
    if opts.lowpass_hz > 0 and len(ff) > 1:
        sos = butter(2, opts.lowpass_hz, fs=rate_hz, output='sos')
        result = sosfiltfilt(sos, result, axis=0, padlen=min(9, len(ff) - 1))
    return result


def _check_finite(key: str, value: FloatArray) -> None:
    if not np.isfinite(value).all():
        frame = int(np.argwhere(~np.isfinite(value))[0][0])
        raise LearningError(f'{key}: not finite at frame {frame}')


def identify_lag(
    error: npt.ArrayLike,
    feedforward: npt.ArrayLike,
    applied: npt.ArrayLike,
    kp: npt.ArrayLike,
    kv: npt.ArrayLike,
    rate_hz: float,
) -> float:
    """The actuators' first-order lag T [s], from one trial.

    The servo commanded ``u = k_p·e + k_v·ė + τ_ff`` (``ė`` by central differences of the
    error); the actuators applied ``a``, with ``a + T·ȧ = u``. Per joint the least-squares
    ``T = Σ ȧ·(u − a) / Σ ȧ²``; the result is the median over the joints whose applied torque
    changed (0 if none did; never below 0). Measured on the DB (HDM05 trials): 18 ms for its
    20 ms, 28 for 30, 59 for 60 (the frames sample the lag's transients at 120 Hz only).

    Args:
        error: ``(N, J)`` desired − executed [rad] at each frame.
        feedforward: ``(N, J)`` the feedforward the trial ran with [N·m].
        applied: ``(N, J)`` the torque the actuators applied [N·m].
        kp, kv: ``(J,)`` the servo's gains [N·m/rad], [N·m·s/rad].
        rate_hz: the frame rate [Hz].
    """
    e = np.asarray(error, dtype=np.float64)
    a = np.asarray(applied, dtype=np.float64)
    if len(a) < 3:
        return 0.0
    commanded = np.asarray(kp) * e + np.asarray(kv) * _rate(e, rate_hz) + np.asarray(feedforward)
    a_rate = _rate(a, rate_hz)
    power = np.sum(a_rate * a_rate, axis=0)
    moved = power > 1e-9 * max(float(power.max()), 1e-300)
    if not moved.any():
        return 0.0
    lags = np.sum(a_rate * (commanded - a), axis=0)[moved] / power[moved]
    return max(0.0, float(np.median(lags)))
