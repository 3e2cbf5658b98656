"""The singular-region treatment of a 3-DOF group (SPEC §2.1, the paper's §4.1.1).

A *singular period* is a maximal stretch of frames where the group's middle angle is within
the threshold of the same singular value ``φ2 = ε·π/2``. There only ``σ = φ1 + ε·φ3`` is well
defined (:func:`retarget_core.euler.sum_or_difference`); φ1 and φ3 separately swing wildly.
Over the period, in the group's φ coordinates:

1. **Initial guess**: every angle interpolated linearly from the last frame before the
   period (``prev``) to the first frame after it (``next``, the next run's start on its
   chosen solution), i.e. ``g2`` and ``τ = φ1 − ε·φ3`` interpolated.
2. **Constraint**: σ is taken from the rotation on every frame, made continuous in time from
   ``prev`` (exact, so there is no step at the period's start).
3. **Equal adjustment**: φ1 and φ3 move equally from the guess to meet it,
   ``φ1 = g1 + Δ/2``, ``φ3 = g3 + ε·Δ/2`` with ``Δ = σ − (g1 + ε·g3)``, i.e.
   ``φ1 = (σ + τ)/2``, ``φ3 = ε·(σ − τ)/2``. The output meets ``φ1 + ε·φ3 = σ`` exactly on
   every frame of the period.
4. **Middle angle**: ``interpolated`` (the paper read literally) keeps ``φ2 = g2``.
   ``measured`` (default) keeps the rotation's own distance ``d`` of φ2 from the singular
   value ``v`` — well defined; only its side is ambiguous, the two solutions being mirror
   images about ``v`` — and takes the side from the guess, blended linearly where the guess
   crosses ``v``: ``φ2 = v + clip((g2 − v)/threshold, −1, 1)·d``. On both boundary frames
   ``|g2 − v| >= threshold`` so this is the exact value there; a stay near the singularity
   that does not cross it is reproduced exactly (the arm lifted to near horizontal and
   lowered again), which the interpolation flattens (on the Bandai files: median upper-arm
   direction error in singular frames 2.6° instead of 7.3°, p95 9.7° instead of 17°).
5. **Continuity at the end**: the next run's 2π offsets are chosen so that φ1 and φ2 are
   nearest ``prev`` and ``φ1 + ε·φ3`` equals the continued σ (:func:`next_start`); since both
   boundary frames are exact solutions, τ, φ2 and σ join the runs on both sides without a
   step. Each output step is at most ``(|Δσ| + |Δτ|)/2 ≤ |Δφ1| + |Δφ3|`` (φ1, φ3) and
   ``|Δd| + |Δg2| ≤ 2·|Δφ2|``-ish (φ2) of the true motion: never more than twice its
   largest per-joint step.

Periods with only one neighbour (at the start or end of the trial) hold the guess at that
neighbour's ``φ2`` and ``τ``. The streaming class's periods whose end is not yet in its
lookahead buffer, and a period with no neighbour at all, use the **causal rule**
(:func:`causal_frame`): σ from the rotation; φ2 the measured middle angle on the side of the
singular value where the last output was (the two solutions' φ2 are mirror images about
``ε·π/2``), so within the threshold of the truth; and τ — like σ the same for both
solutions, but ill-conditioned near the singularity — moves towards its measured value with
the gain ``(d / threshold)²`` (``d`` the distance from the singularity: held at the
singularity, tracking at the band's edge), so the output has caught up when the period ends
(on the round-trip motions, with lookaheads 0, 5 and 30 frames, no step is larger than 2.6
times the true motion's largest; holding τ instead gives 66 times at lookahead 0). A period
with no neighbour starts from the exact solution nearest mid-range (:func:`causal_start`).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .euler import choose_track, nearest, sum_or_difference, track_values, wrap

FloatArray = npt.NDArray[np.float64]


def next_start(
    prev: FloatArray, sigma_last: float, sig_last: float, nxt: FloatArray, eps: float
) -> FloatArray:
    """The first output of the run after a singular period.

    Args:
        prev: ``(3,)`` the output on the frame before the period [rad].
        sigma_last: The continued σ on the period's last frame [rad].
        sig_last: The raw σ (from the rotation) on the period's last frame [rad].
        nxt: ``(3,)`` the run's first frame on its chosen solution (raw) [rad].
        eps: ±1, which singularity the period is near.

    Returns:
        ``(3,)``: φ1, φ2 nearest ``prev``; φ3 such that φ1 + ε·φ3 continues σ.
    """
    sigma = sigma_last + float(wrap(np.asarray(sum_or_difference(nxt, eps) - sig_last)))
    out = np.empty(3)
    out[0] = nearest(nxt[0], prev[0])
    out[1] = nearest(nxt[1], prev[1])
    out[2] = eps * (sigma - out[0])
    return out


def fill_period(
    a: FloatArray,
    eps: float,
    prev: FloatArray | None,
    nxt: FloatArray | None,
    mid: FloatArray,
    half: FloatArray,
    threshold: float,
    middle: str = 'measured',
) -> tuple[FloatArray, FloatArray | None]:
    """The group's angles over one singular period.

    Args:
        a: ``(n, 3)`` solutions A of the period's frames [rad].
        eps: +1 (near φ2 = +π/2) or −1 (near −π/2).
        prev: ``(3,)`` output of the frame before the period, or None at the trial start.
        nxt: ``(3,)`` raw angles of the frame after it on the next run's chosen solution, or
            None at the trial end (or when another singular period follows directly).
        mid: ``(3,)`` middle of the joint ranges (φ coordinates) [rad].
        half: ``(3,)`` half of the joint ranges [rad].
        threshold: Half-width of the singular band [rad].
        middle: ``measured`` or ``interpolated`` (see the module docstring).

    Returns:
        ``(out, start)``: ``(n, 3)`` angles [rad] with ``out[:, 0] + eps·out[:, 2] = σ``;
        the next run's first output (None when ``nxt`` is None).
    """
    n = a.shape[0]
    sig = sum_or_difference(a, eps)
    steps = np.empty(n)
    steps[1:] = wrap(np.diff(sig))
    start: FloatArray | None = None
    if prev is not None:
        steps[0] = nearest(sig[0], prev[0] + eps * prev[2])
        sigma = np.cumsum(steps)
        tau_prev = prev[0] - eps * prev[2]
        if nxt is not None:
            start = next_start(prev, float(sigma[-1]), float(sig[-1]), nxt, eps)
            w = np.arange(1, n + 1, dtype=np.float64) / (n + 1)
            g2 = prev[1] + w * (start[1] - prev[1])
            tau = tau_prev + w * ((start[0] - eps * start[2]) - tau_prev)
        else:
            g2 = np.full(n, prev[1])
            tau = np.full(n, tau_prev)
    elif nxt is not None:
        start = nearest(nxt, mid)
        sig_next = float(sum_or_difference(nxt, eps))
        back = np.empty(n + 1)
        back[0] = start[0] + eps * start[2]  # σ on the frame after the period
        back[1] = -float(wrap(np.asarray(sig_next - sig[-1])))
        back[2:] = -wrap(np.diff(sig))[::-1]
        sigma = np.cumsum(back)[1:][::-1]
        g2 = np.full(n, start[1])
        tau = np.full(n, start[0] - eps * start[2])
    else:  # no neighbour: the causal rule from the exact solution nearest mid-range
        out = np.empty((n, 3))
        out[0] = causal_start(a[0], mid, half)
        for j in range(1, n):
            out[j] = causal_frame(a[j], eps, out[j - 1], threshold)
        return out, None
    if middle == 'measured':
        v = nearest(np.full(n, eps * math.pi / 2), g2)
        d = np.abs(wrap(a[:, 1] - eps * math.pi / 2))
        g2 = v + np.clip((g2 - v) / threshold, -1.0, 1.0) * d
    out = np.empty((n, 3))
    out[:, 0] = (sigma + tau) / 2.0
    out[:, 1] = g2
    out[:, 2] = eps * (sigma - tau) / 2.0
    return out, start


def causal_start(a: FloatArray, mid: FloatArray, half: FloatArray) -> FloatArray:
    """The exact solution (A or B) of one frame nearest mid-range, 2π offsets nearest mid.

    Args:
        a: ``(3,)`` solution A [rad].
        mid: ``(3,)`` middle of the joint ranges (φ coordinates) [rad].
        half: ``(3,)`` half of the joint ranges [rad].
    """
    track = choose_track(a[None], mid, half)
    return np.asarray(nearest(track_values(a, track), mid), dtype=np.float64)


def causal_frame(a: FloatArray, eps: float, last: FloatArray, threshold: float) -> FloatArray:
    """One frame of a singular period whose end is not known yet (the causal rule).

    Args:
        a: ``(3,)`` solution A of the frame [rad].
        eps: ±1.
        last: ``(3,)`` the previous output [rad].
        threshold: Half-width of the singular band [rad].

    Returns:
        ``(3,)`` angles [rad], with ``φ1 + eps·φ3`` = σ of the rotation.
    """
    sig = sum_or_difference(a, eps)
    sigma = float(nearest(sig, np.asarray(last[0] + eps * last[2])))
    tau_last = last[0] - eps * last[2]
    gain = min(1.0, (abs(float(wrap(np.asarray(a[1] - eps * math.pi / 2)))) / threshold) ** 2)
    tau = tau_last + gain * float(wrap(np.asarray(a[0] - eps * a[2] - tau_last)))
    cand_a = float(nearest(a[1], last[1]))
    cand_b = float(nearest(np.asarray(math.pi - a[1]), last[1]))
    g2 = cand_a if abs(cand_a - last[1]) <= abs(cand_b - last[1]) else cand_b
    return np.array([(sigma + tau) / 2.0, g2, eps * (sigma - tau) / 2.0])
