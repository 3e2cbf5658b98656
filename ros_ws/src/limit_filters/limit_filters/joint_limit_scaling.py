"""Joint angle limits (SPEC §2.2): local non-uniform scaling, and the global, clamp and coupled
modes, over a whole trial.

A joint trajectory ``θ`` (frames ``i = 0..N-1``) with limits ``θ_L <= θ_U``:

1. **Excursions.** Each maximal run ``[i0, i1]`` of frames with ``θ > θ_U`` is an upper
   excursion, each run with ``θ < θ_L`` a lower one.
2. **Expansion.** A run is expanded by ``i_mar = max(1, ceil(m·(i1 − i0) − 1e-9))`` frames on
   each side (``m`` = ``margin``, 0.2): rounded *up*, and at least one frame, so that a run of
   one frame (``i1 = i0``) still has anchors outside itself (the SPEC formula would give 0/0
   there). The 1e-9 keeps ``0.2 · 15`` at 3, not 4. Past the trial ends the expansion stops
   at frame 0 or N−1.
3. **Merging.** Expanded segments that share more than one frame are merged into one segment
   ``[a, b]`` (the union). Segments that only touch at a shared anchor frame are not merged:
   both leave that frame unchanged, so they agree there. A merged segment may hold upper and
   lower excursions together; it has one pair of anchors ``a``, ``b`` and uses the peak
   ``θ_SU = max θ[a..b]`` and the trough ``θ_SL = min θ[a..b]`` over the whole segment.
4. **Scale at an anchor.** With the pivot ``c`` = the anchor's value clipped into the limits,
   the largest factor that keeps the segment's extremes inside when scaling about ``c`` is::

       S(c) = min( (θ_U − c) / (θ_SU − c)  if θ_SU > θ_U else 1,
                   (c − θ_L) / (c − θ_SL)  if θ_SL < θ_L else 1 )

   which is SPEC's ``|(θ_U − θ[i0']) / (θ_SU − θ[i0'])|`` for a single upper excursion.
5. **Blend.** Over ``[a, b]``, ``w = (i − a) / (b − a)`` from 0 to 1 (0 if ``a = b``)::

       S_i = (1 − w) S(c0) + w S(c1),   Δθ_i = (1 − w) c0 + w c1,   θ'_i = S_i (θ_i − Δθ_i) + Δθ_i

6. **Final clamp.** ``np.clip`` to the limits; the frames it changes are counted per joint
   (``ScalingReport.clamped``) with the largest change (``ScalingReport.clamp_excess``).

   *Can the blend still cross a limit?* Not beyond rounding, with these pivots. Take the upper
   limit, a frame at the peak ``P`` (other frames are lower, and ``S >= 0``): with
   ``S_U(c) = (θ_U − c) / (P − c)`` at both anchors, ``f(w) = S(w)(P − Δθ(w)) + Δθ(w)`` is
   ``θ_U`` at ``w = 0`` and ``w = 1`` and quadratic in ``w`` with ``w²`` coefficient
   ``−(S1 − S0)(c1 − c0) >= 0`` (``S_U`` falls as ``c`` rises), so ``f <= θ_U`` between; a
   factor below ``S_U`` (the other side binding, or a coupled group's minimum) only lowers
   ``f``. The same holds for the lower limit. So the clamp corrects rounding (ulps; tested to
   1e-12) — it would act for real with pivots outside the limits, which the next point
   excludes.

Open cases, decided:

* **Overlapping expanded segments** merge (3.); a merged segment with an upper and a lower
  excursion uses both extremes in one factor (4.), so neither side is crossed at the anchors.
* **Anchors outside the limits.** Inside the trial this cannot happen: a frame outside the
  limits lies in an excursion whose expanded segment reaches at least one frame beyond it on
  both sides, so that segment overlaps any segment ending or starting at that frame and is
  merged into it. At a trial end it happens when the trial starts or ends outside the limits:
  the pivot is then the anchor value *clipped* into the limits (``c = θ_U`` or ``θ_L``), so
  ``S = 0`` at that end — the trajectory is pinned to the limit it starts (ends) beyond and
  blends into the scaled motion from there. Counted in ``ScalingReport.pivots_clipped``.
* **A blend that still crosses the limit**: proved impossible beyond rounding (6.); the final
  clamp stays as the guarantee, and its activations and largest correction are reported.
* **Frames outside every expanded segment** are returned bit-for-bit unchanged (the anchor
  frames too: ``w`` is exactly 0 or 1 there and the anchor is inside the limits).

Modes, per joint:

* ``local`` — the above.
* ``global`` — Riley et al.: one affine map per joint for the whole trial. With the trial's
  range ``[θ_min, θ_max]``: ``s = min(1, (θ_U − θ_L) / (θ_max − θ_min))``, then the scaled
  range is centred as close to the original centre as the limits allow. A trajectory already
  inside its limits is unchanged.
* ``clamp`` — ``np.clip`` (truncation, for percussive motion).
* ``coupled`` — all DOFs of one joint (e.g. a shoulder's SFE, SAA, HR) scaled together so
  their relative motion is kept. The group's segments are the merged union of all members'
  expanded segments (so every member shares the same ``[a, b]``); each member ``j`` has its
  own pivots ``c0_j, c1_j``, anchor blend ``Δθ_j`` and factor blend ``S_j,i`` (from its own
  extremes, 1 for a member that stays inside); the *common* factor is the minimum
  ``S_i = min_j S_j,i`` per frame, applied to every member about its own anchor blend:
  ``θ'_j,i = S_i (θ_j,i − Δθ_j,i) + Δθ_j,i``. **Invariant:** before the final clamp, every
  member's deviation from its anchor line is scaled by the same factor at every frame, so
  the ratios ``(θ'_j − Δθ_j) : (θ'_k − Δθ_k)`` equal ``(θ_j − Δθ_j) : (θ_k − Δθ_k)``.
  A group of one is ``local``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from humanoid_description.limits import LimitArrays

from .errors import LimitFiltersError
from .limits import MODES, Mode, ScalerOptions

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

#: Slack under which ``m·(i1 − i0)`` is taken as a whole number of frames.
MARGIN_SLACK = 1e-9


# --- the building blocks (shared with the streaming form) --------------------------------------
def excursions(
    theta: FloatArray, lo: FloatArray, hi: FloatArray
) -> tuple[IntArray, IntArray, IntArray]:
    """Maximal runs of frames outside the limits, every column at once (step 1).

    Args:
        theta: ``(N, M)`` trajectories [rad].
        lo: ``(M,)`` lower limits θ_L [rad] (−inf: none).
        hi: ``(M,)`` upper limits θ_U [rad] (+inf: none).

    Returns:
        ``(column, i0, i1)``, ``(R,)`` each: the column, first and last frame (inclusive) of
        each run above or below, sorted by column then first frame. An upper and a lower run
        never share a frame.
    """
    frames, members = theta.shape
    width = frames + 2
    found: list[tuple[IntArray, IntArray, IntArray]] = []
    for mask in (theta > hi, theta < lo):
        if not mask.any():
            continue
        padded = np.zeros((members, width), dtype=np.int8)
        padded[:, 1:-1] = mask.T
        edges = np.diff(padded.ravel())
        first = np.flatnonzero(edges == 1) + 1  # flat index of a run's first frame
        last = np.flatnonzero(edges == -1)  # flat index of its last frame
        found.append((first // width, first % width - 1, last % width - 1))
    if not found:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty
    column = np.concatenate([f[0] for f in found]).astype(np.int64)
    start = np.concatenate([f[1] for f in found]).astype(np.int64)
    end = np.concatenate([f[2] for f in found]).astype(np.int64)
    order = np.lexsort((start, column))
    return column[order], start[order], end[order]


def margin_frames(span: IntArray | int, margin: float) -> IntArray:
    """Expansion of a run ``[i0, i1]`` on each side: ``max(1, ceil(m·(i1 − i0) − 1e-9))``
    (step 2).

    Args:
        span: ``i1 − i0`` [frames], scalar or array.
        margin: m >= 0.

    Returns:
        Frames, same shape as ``span``.
    """
    raw = np.ceil(margin * np.asarray(span, dtype=np.float64) - MARGIN_SLACK)
    return np.maximum(1, raw).astype(np.int64)


def merge_segments(
    domain: IntArray, starts: IntArray, ends: IntArray, frames: int
) -> tuple[IntArray, IntArray, IntArray, IntArray]:
    """Merge the expanded segments of each domain that share more than one frame (step 3).

    Args:
        domain: ``(R,)`` domain of each segment (segments of different domains never merge).
        starts: ``(R,)`` first frames.
        ends: ``(R,)`` last frames (inclusive), ``starts <= ends < frames``.
        frames: N.

    Returns:
        ``(domain, a, b, runs)`` of the merged segments, sorted by domain then ``a``, and how
        many input segments each holds.
    """
    if starts.size == 0:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty, empty
    order = np.lexsort((starts, domain))
    d, a, b = domain[order], starts[order], ends[order]
    reach = np.maximum.accumulate(d * frames + b)  # keys of different domains never overlap
    new = np.ones(a.size, dtype=bool)
    new[1:] = d[1:] * frames + a[1:] >= reach[:-1]
    first = np.flatnonzero(new)
    runs = np.diff(np.append(first, a.size)).astype(np.int64)
    return d[first], a[first], np.maximum.reduceat(b, first), runs


def pivot_scale(
    pivot: FloatArray, peak: FloatArray, trough: FloatArray, lo: FloatArray, hi: FloatArray
) -> FloatArray:
    """The largest factor that keeps ``[trough, peak]`` inside ``[lo, hi]`` when scaling
    about ``pivot`` (step 4).

    Args:
        pivot: ``(M,)`` pivots c, inside ``[lo, hi]`` [rad].
        peak: ``(M,)`` segment maxima θ_SU [rad].
        trough: ``(M,)`` segment minima θ_SL [rad].
        lo: ``(M,)`` lower limits [rad].
        hi: ``(M,)`` upper limits [rad].

    Returns:
        ``(M,)`` factors in [0, 1] (1 where the segment stays inside).
    """
    above = peak > hi
    below = trough < lo
    up = np.ones_like(pivot)
    down = np.ones_like(pivot)
    np.divide(hi - pivot, peak - pivot, out=up, where=above)
    np.divide(pivot - lo, pivot - trough, out=down, where=below)
    return np.clip(np.minimum(up, down), 0.0, 1.0)


def segment_plan(
    theta: FloatArray, lo: FloatArray, hi: FloatArray, pivots: tuple[FloatArray, FloatArray]
) -> tuple[FloatArray, FloatArray]:
    """Factors at the two anchors of one segment from its extremes and pivots (step 4).

    Args:
        theta: ``(n, M)`` the whole segment ``[a, b]``, one column per member [rad].
        lo: ``(M,)`` lower limits [rad].
        hi: ``(M,)`` upper limits [rad].
        pivots: ``(c0, c1)``, ``(M,)`` each, inside the limits [rad].

    Returns:
        ``(S0, S1)``, ``(M,)`` each.
    """
    peak, trough = theta.max(axis=0), theta.min(axis=0)
    return (
        pivot_scale(pivots[0], peak, trough, lo, hi),
        pivot_scale(pivots[1], peak, trough, lo, hi),
    )


def blend_factor(w: FloatArray, s0: FloatArray, s1: FloatArray) -> FloatArray:
    """``S = (1 − w) S0 + w S1`` (step 5), elementwise."""
    result: FloatArray = (1.0 - w) * s0 + w * s1
    return result


def blend_apply(
    theta: FloatArray, w: FloatArray, c0: FloatArray, c1: FloatArray, scale: FloatArray
) -> FloatArray:
    """``θ' = S (θ − Δθ) + Δθ`` with ``Δθ = (1 − w) c0 + w c1`` (step 5), elementwise.

    Args:
        theta: Frames [rad].
        w: Their blend weights ``(i − a) / (b − a)``.
        c0: Pivots at ``a`` [rad].
        c1: Pivots at ``b`` [rad].
        scale: Factors S (for a coupled group: the members' minimum).

    Returns:
        Scaled frames [rad] (before the final clamp), the broadcast shape.
    """
    offset = (1.0 - w) * c0 + w * c1
    result: FloatArray = scale * (theta - offset) + offset
    return result


def global_map(
    peak: FloatArray, trough: FloatArray, lo: FloatArray, hi: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The ``global`` mode's affine map ``θ' = s (θ − centre) + target`` per joint.

    Args:
        peak: ``(M,)`` maxima of the trajectories [rad].
        trough: ``(M,)`` minima [rad].
        lo: ``(M,)`` lower limits [rad].
        hi: ``(M,)`` upper limits [rad].

    Returns:
        ``(s, centre, target)``, ``(M,)`` each; ``s = 1, target = centre`` for a trajectory
        already inside its limits.
    """
    span = peak - trough
    room = hi - lo
    scale = np.ones_like(peak)
    np.divide(room, span, out=scale, where=span > room)
    scale = np.minimum(scale, 1.0)
    centre = 0.5 * (peak + trough)
    half = 0.5 * scale * span
    inside = (peak <= hi) & (trough >= lo)
    target = np.where(inside, centre, np.clip(centre, lo + half, hi - half))
    scale = np.where(inside, 1.0, scale)
    return scale, centre, target


# --- the offline scaler -------------------------------------------------------------------------
@dataclass(frozen=True)
class ScalingReport:
    """What the joint-limit scaler did, per joint (column order of the trajectory).

    Attributes:
        modes: ``(J,)`` mode of each joint.
        runs_above: ``(J,)`` excursions above the upper limit.
        runs_below: ``(J,)`` excursions below the lower limit.
        segments: ``(J,)`` expanded segments (after merging) that act on the joint (for a
            coupled joint: its group's segments).
        merged: ``(J,)`` of those segments, how many were merged from two or more runs.
        pivots_clipped: ``(J,)`` anchors outside the limits (only at the trial ends) whose
            pivot was clipped into the limits.
        clamped: ``(J,)`` frames the final clamp changed (in ``clamp`` mode: every frame
            outside the limits).
        clamp_excess: ``(J,)`` the largest change the final clamp made [rad] (rounding for
            ``local``, ``coupled`` and ``global``; the truncation for ``clamp``).
        bounds: Per joint, the segments ``(a, b)`` (inclusive frames) acting on it.
    """

    modes: tuple[Mode, ...]
    runs_above: IntArray
    runs_below: IntArray
    segments: IntArray
    merged: IntArray
    pivots_clipped: IntArray
    clamped: IntArray
    clamp_excess: FloatArray
    bounds: tuple[tuple[tuple[int, int], ...], ...]


def as_trajectory(q: npt.ArrayLike, joints: int | None = None, key: str = 'q') -> FloatArray:
    """``q`` as a finite ``(N, J)`` float64 array (J = ``joints`` if given).

    Raises:
        LimitFiltersError: ``<key>: expected shape (N, J), got ...`` or the first frame and
            joint index that is not finite.
    """
    array = np.asarray(q, dtype=np.float64)
    if array.ndim != 2 or (joints is not None and array.shape[1] != joints):
        expected = f'(N, {joints})' if joints is not None else '(N, J)'
        raise LimitFiltersError(f'{key}: expected shape {expected}, got {array.shape}')
    bad = ~np.isfinite(array)
    if bad.any():
        frame, joint = np.argwhere(bad)[0]
        raise LimitFiltersError(f'{key}: not finite at frame {frame}, joint index {joint}')
    return array


def domains(
    modes: Sequence[Mode], groups: Sequence[Sequence[int]]
) -> list[tuple[tuple[int, ...], bool]]:
    """The scaling domains of the ``local`` and ``coupled`` joints.

    Args:
        modes: ``(J,)`` per-joint modes.
        groups: Coupled groups as column indices.

    Returns:
        ``(columns, coupled)`` per domain: each coupled group, then every other local or
        coupled joint on its own (``coupled`` is False for a domain of one joint).

    Raises:
        LimitFiltersError: A bad mode, a group column out of range, in two groups, or not in
            mode ``coupled``.
    """
    out: list[tuple[tuple[int, ...], bool]] = []
    seen: set[int] = set()
    for j, mode in enumerate(modes):
        if mode not in MODES:
            raise LimitFiltersError(
                f'modes[{j}]: expected one of {", ".join(MODES)}, got {mode!r}'
            )
    for g, group in enumerate(groups):
        members = tuple(int(j) for j in group)
        for j in members:
            if not 0 <= j < len(modes):
                raise LimitFiltersError(f'groups[{g}]: joint index {j} out of range')
            if j in seen:
                raise LimitFiltersError(f'groups[{g}]: joint index {j} is in two groups')
            if modes[j] != 'coupled':
                raise LimitFiltersError(f'groups[{g}]: joint index {j} has mode {modes[j]!r}')
            seen.add(j)
        if members:
            out.append((members, len(members) > 1))
    for j, mode in enumerate(modes):
        if mode in ('local', 'coupled') and j not in seen:
            out.append(((j,), False))
    return out


def _check_limits(
    q_min: npt.ArrayLike, q_max: npt.ArrayLike, joints: int
) -> tuple[FloatArray, FloatArray]:
    lo = np.broadcast_to(np.asarray(q_min, dtype=np.float64), (joints,))
    hi = np.broadcast_to(np.asarray(q_max, dtype=np.float64), (joints,))
    if np.isnan(lo).any() or np.isnan(hi).any() or (lo > hi).any():
        raise LimitFiltersError('q_min, q_max: expected q_min <= q_max, no NaN')
    return lo, hi


def scale_joint_limits(
    q: npt.ArrayLike,
    q_min: npt.ArrayLike,
    q_max: npt.ArrayLike,
    *,
    margin: float = 0.2,
    modes: Sequence[Mode] | None = None,
    groups: Sequence[Sequence[int]] = (),
) -> tuple[FloatArray, ScalingReport]:
    """Bring a whole trial inside its joint angle limits (SPEC §2.2, module docstring).

    Vectorised over joints and frames: every run, segment and frame of every joint is
    handled in one set of array operations.

    Args:
        q: ``(N, J)`` joint trajectories [rad], finite.
        q_min: ``(J,)`` lower limits [rad] (−inf: none).
        q_max: ``(J,)`` upper limits [rad] (+inf: none).
        margin: Expansion margin m >= 0 (fraction of each excursion's length).
        modes: ``(J,)`` per-joint modes (default: all ``local``).
        groups: Coupled groups as column indices (their joints must be ``coupled``).

    Returns:
        ``(q_scaled, report)``: ``(N, J)`` trajectories inside the limits [rad], and what
        was done.

    Raises:
        LimitFiltersError: Bad shapes, non-finite values, inverted limits, bad modes/groups.
    """
    theta = as_trajectory(q)
    frames, joints = theta.shape
    lo, hi = _check_limits(q_min, q_max, joints)
    if not (isinstance(margin, int | float) and math.isfinite(margin) and margin >= 0):
        raise LimitFiltersError(f'margin: expected a finite number >= 0, got {margin!r}')
    mode_list: tuple[Mode, ...] = tuple(modes) if modes is not None else ('local',) * joints
    if len(mode_list) != joints:
        raise LimitFiltersError(f'modes: expected {joints} modes, got {len(mode_list)}')
    domain_list = domains(mode_list, groups)
    out = theta.copy()
    counts = _scale_local(theta, out, lo, hi, float(margin), domain_list)
    globals_ = np.array([j for j, mode in enumerate(mode_list) if mode == 'global'], dtype=np.intp)
    if globals_.size and frames:
        block = theta[:, globals_]
        peak, trough = block.max(axis=0), block.min(axis=0)
        moved = (peak > hi[globals_]) | (trough < lo[globals_])  # the others stay as they are
        g = globals_[moved]
        scale, centre, target = global_map(peak[moved], trough[moved], lo[g], hi[g])
        out[:, g] = scale * (theta[:, g] - centre) + target
    final = np.clip(out, lo, hi)
    change = np.abs(final - out)
    clamped = np.count_nonzero(change, axis=0).astype(np.int64)
    excess = change.max(axis=0) if frames else np.zeros(joints)
    return final, ScalingReport(mode_list, *counts[:5], clamped, excess, counts[5])


def _scale_local(
    theta: FloatArray,
    out: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    margin: float,
    domain_list: Sequence[tuple[tuple[int, ...], bool]],
) -> tuple[
    IntArray, IntArray, IntArray, IntArray, IntArray, tuple[tuple[tuple[int, int], ...], ...]
]:
    """Steps 1–5 for every ``local`` and ``coupled`` domain, into ``out``; the counts."""
    frames, joints = theta.shape
    zeros = np.zeros(joints, dtype=np.int64)
    empty_bounds: tuple[tuple[tuple[int, int], ...], ...] = ((),) * joints
    domain_of = np.full(joints, -1, dtype=np.int64)
    for d, (columns, _) in enumerate(domain_list):
        domain_of[list(columns)] = d
    scaled = np.flatnonzero(domain_of >= 0)
    if scaled.size == 0 or frames == 0:
        return zeros, zeros, zeros, zeros, zeros, empty_bounds
    # 1. excursions of every scaled joint; 2. expanded; 3. merged per domain.
    col, i0, i1 = excursions(theta[:, scaled], lo[scaled], hi[scaled])
    col = scaled[col]
    up = theta[i0, col] > hi[col]
    runs_above = np.bincount(col[up], minlength=joints).astype(np.int64)
    runs_below = np.bincount(col[~up], minlength=joints).astype(np.int64)
    if col.size == 0:
        return runs_above, runs_below, zeros, zeros, zeros, empty_bounds
    pad = margin_frames(i1 - i0, margin)
    seg_domain, a, b, runs = merge_segments(
        domain_of[col], np.maximum(i0 - pad, 0), np.minimum(i1 + pad, frames - 1), frames
    )
    # One (segment, member) pair per member joint of each segment's domain.
    members = [np.array(domain_list[d][0], dtype=np.int64) for d in range(len(domain_list))]
    sizes = np.array([m.size for m in members], dtype=np.int64)
    member_flat = np.concatenate(members)
    member_start = np.cumsum(sizes) - sizes
    count = sizes[seg_domain]
    pair_seg = np.repeat(np.arange(seg_domain.size), count)
    within = np.arange(pair_seg.size) - np.repeat(np.cumsum(count) - count, count)
    pair_col = member_flat[member_start[seg_domain][pair_seg] + within]
    pa, pb = a[pair_seg], b[pair_seg]
    p_lo, p_hi = lo[pair_col], hi[pair_col]
    # 4. extremes over [a, b] of each pair (one reduceat over the column-major trajectory).
    flat = np.append(theta.T.ravel(), 0.0)
    index = np.stack((pair_col * frames + pa, pair_col * frames + pb + 1), axis=1).ravel()
    peak = np.maximum.reduceat(flat, index)[::2]
    trough = np.minimum.reduceat(flat, index)[::2]
    raw0, raw1 = theta[pa, pair_col], theta[pb, pair_col]
    c0, c1 = np.clip(raw0, p_lo, p_hi), np.clip(raw1, p_lo, p_hi)
    s0 = pivot_scale(c0, peak, trough, p_lo, p_hi)
    s1 = pivot_scale(c1, peak, trough, p_lo, p_hi)
    # 5. every frame of every pair.
    length = pb - pa + 1
    rep = np.repeat(np.arange(pair_col.size), length)
    offset = np.arange(rep.size) - np.repeat(np.cumsum(length) - length, length)
    span = (pb - pa)[rep]
    w = np.zeros(rep.size)
    np.divide(offset, span, out=w, where=span > 0)
    factor = blend_factor(w, s0[rep], s1[rep])
    if any(coupled for _, coupled in domain_list):
        seg_length = b - a + 1
        seg_first = np.cumsum(seg_length) - seg_length
        slot = seg_first[pair_seg[rep]] + offset
        common = np.full(int(seg_length.sum()), np.inf)
        np.minimum.at(common, slot, factor)
        factor = common[slot]
    frame = pa[rep] + offset
    column = pair_col[rep]
    out[frame, column] = blend_apply(theta[frame, column], w, c0[rep], c1[rep], factor)
    multi = (runs > 1)[pair_seg]
    clipped = (c0 != raw0).astype(np.int64) + (c1 != raw1).astype(np.int64)
    bounds: list[list[tuple[int, int]]] = [[] for _ in range(joints)]
    for j, start, end in zip(pair_col.tolist(), pa.tolist(), pb.tolist(), strict=True):
        bounds[j].append((start, end))
    return (
        runs_above,
        runs_below,
        np.bincount(pair_col, minlength=joints).astype(np.int64),
        np.bincount(pair_col[multi], minlength=joints).astype(np.int64),
        np.bincount(pair_col, weights=clipped, minlength=joints).astype(np.int64),
        tuple(tuple(spans) for spans in bounds),
    )


def scale_trajectory(
    q: npt.ArrayLike, limits: LimitArrays, options: ScalerOptions | None = None
) -> tuple[FloatArray, ScalingReport]:
    """:func:`scale_joint_limits` for a trajectory whose columns are ``limits.names``.

    Args:
        q: ``(N, J)`` joint trajectories [rad], columns in the order ``limits.names``.
        limits: The joints' limits.
        options: Margin, modes and coupled groups (default :class:`ScalerOptions`).

    Returns:
        ``(q_scaled, report)`` as :func:`scale_joint_limits`.
    """
    options = options if options is not None else ScalerOptions()
    modes, groups = options.resolve(limits.names)
    theta = as_trajectory(q, limits.size)
    return scale_joint_limits(
        theta,
        limits.min_position,
        limits.max_position,
        margin=options.margin,
        modes=modes,
        groups=groups,
    )
