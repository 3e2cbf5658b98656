"""``read_c3d``: a C3D file checked, loaded, its markers pooled and gap-filled, the segment
frames built and the skeleton fitted (the package docstring says how)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt

from mocap_bridge.errors import MarkerGapError
from mocap_bridge.motion import FloatArray, Gap, Motion

from .fit import _fit_skeleton
from .frames import _build_frames
from .gaps import _fill_gaps
from .layout import _check_layout, _load
from .markers import MARKER_SETS, segment_markers
from .pools import _check_needed, _choose_marker_set, _classify_points

BoolArray = npt.NDArray[np.bool_]


def read_c3d(path: str | Path, *, max_gap_s: float = 0.1, marker_set: str | None = None) -> Motion:
    """Read a C3D marker file.

    Args:
        path: the ``.c3d`` file.
        max_gap_s: longest marker gap filled by interpolation [s]; 0 fills nothing,
            ``math.inf`` every interior gap.
        marker_set: a key of :data:`MARKER_SETS`, or None to recognise it from the labels.

    Returns:
        The motion (format ``'c3d'``): segment poses built from the markers, a skeleton fitted
        to them, channel values, markers [m, z up] after gap filling, every gap, and ``info``
        (units, rate, header frame fields, marker set, subject prefix, analog channels, notes).

    Raises:
        MocapParseError: not a C3D file, truncated or corrupt, no frames, rate not positive,
            unknown units.
        MarkerGapError: a marker a segment needs is absent or missing on every frame, or a
            segment has no frame with all its markers.
        ValueError: ``max_gap_s`` negative or ``marker_set`` unknown.
    """
    if not max_gap_s >= 0.0:
        raise ValueError(f'max_gap_s must be >= 0 [s], got {max_gap_s}')
    if marker_set is not None and marker_set not in MARKER_SETS:
        raise ValueError(
            f'marker_set must be one of {sorted(MARKER_SETS)} or None, got {marker_set!r}'
        )
    source = str(path)
    layout = _check_layout(source)
    raw = _load(source, layout)
    notes = list(raw.notes)
    pool = _classify_points(raw.labels, raw.model_names)
    if not pool.markers:
        raise MarkerGapError(source, 'marker set', 'the file has no labelled markers')
    chosen = _choose_marker_set(source, pool, marker_set)
    needs = segment_markers(chosen)
    scale = raw.scale_to_m
    max_frames = round(min(max_gap_s * raw.rate_hz, float(raw.frames)))  # max_gap_s may be inf
    markers: dict[str, FloatArray] = {}
    gaps: list[Gap] = []
    for name, index in pool.markers.items():
        xyz = raw.points[:, index, :].T * scale
        missing = ~np.all(np.isfinite(xyz), axis=1) | np.all(xyz == 0.0, axis=1)
        missing |= raw.residuals[index] < 0.0
        filled, found = _fill_gaps(name, xyz, missing, max_frames)
        markers[name] = filled
        gaps.extend(found)
    _check_needed(source, needs, pool, markers)
    frames = _build_frames(markers, chosen)
    for seg, frame in frames.items():
        if not frame.valid.any():
            raise MarkerGapError(
                source,
                f'segment {seg}',
                f'no frame has all of {", ".join(needs[seg])} present (or they are degenerate)',
            )
    skeleton, values, positions, rotations = _fit_skeleton(frames)
    info: dict[str, object] = {
        'units': raw.units,
        'rate_hz': raw.rate_hz,
        'frames': raw.frames,
        'first_frame': layout.first_frame,
        'last_frame': layout.last_frame,
        'header_frames': layout.declared_frames,
    }
    if raw.actual_end_field is not None:
        info['actual_end_field'] = raw.actual_end_field
        if raw.actual_start_field is not None:
            span = raw.actual_end_field - raw.actual_start_field + 1
            if span != raw.frames:
                notes.append(
                    f'TRIAL:ACTUAL_START_FIELD..ACTUAL_END_FIELD = {raw.actual_start_field}..'
                    f'{raw.actual_end_field} ({span} frames) disagrees with the data, which '
                    f'hold {raw.frames} frames (header {layout.first_frame}..'
                    f'{layout.last_frame}); frames are counted from the data'
                )
    unfilled = [g for g in gaps if not g.filled]
    info.update(
        {
            'marker_set': chosen.name,
            'marker_set_title': chosen.title,
            'subject_prefix': pool.prefix,
            'markers': len(markers),
            'unlabelled_points': len(pool.unlabelled),
            'model_output_points': len(pool.model_outputs),
            'analog_channels': raw.analog_channels,
            'analog_rate_hz': raw.analog_rate_hz,
            'max_gap_frames': max_frames,
            'gaps_filled': len(gaps) - len(unfilled),
            'gaps_unfilled': len(unfilled),
            'joint_centres': 'estimated from surface markers: shoulder = xSHO, elbow = xELB, '
            'wrist = (xWRA + xWRB)/2',
        }
    )
    absent = [m for m in chosen.markers if m not in markers]
    if absent:
        info['absent_set_markers'] = absent
    if pool.other_subjects:
        info['other_subjects'] = list(pool.other_subjects)
    notes.extend(pool.notes)
    if notes:
        info['notes'] = notes
    return Motion(
        source=source,
        format='c3d',
        rate_hz=raw.rate_hz,
        skeleton=skeleton,
        values=values,
        positions=positions,
        rotations=rotations,
        markers=markers,
        gaps=tuple(sorted(gaps, key=lambda g: (g.marker, g.first))),
        info=info,
    )
