"""The points of a file sorted by kind by their labels, and the marker set chosen."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mocap_bridge.errors import MarkerGapError
from mocap_bridge.motion import FloatArray

from .markers import MARKER_SETS, MarkerSet

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class _Pool:
    """The points of a file sorted by kind; ``markers`` maps marker name to point index."""

    markers: dict[str, int]
    prefix: str
    unlabelled: tuple[int, ...]
    model_outputs: tuple[int, ...]
    other_subjects: tuple[str, ...]
    notes: tuple[str, ...]


def _classify_points(labels: Sequence[str], model_names: set[str]) -> _Pool:
    """Split point labels into markers (prefix stripped), unlabelled points and model outputs.

    Args:
        labels: the point labels, in point order.
        model_names: labels the file lists as model outputs (``POINT:ANGLES`` ...).
    """
    unlabelled: list[int] = []
    named: list[tuple[int, str, str]] = []  # (index, prefix, name)
    for index, label in enumerate(labels):
        prefix, _, name = label.rpartition(':')
        if not name or name.startswith('*'):
            unlabelled.append(index)
        else:
            named.append((index, prefix, name))
    names = {name for _, _, name in named}
    stems = {n[:3] for n in names if len(n) == 4 and n[3] in 'OALP'}
    axes = {s + k for s in stems if all(s + k in names for k in 'OALP') for k in 'OALP'}
    model: list[tuple[int, str, str]] = []
    kept: list[tuple[int, str, str]] = []
    for index, prefix, name in named:
        is_model = name in axes or name in model_names or labels[index] in model_names
        (model if is_model else kept).append((index, prefix, name))
    known = {m for ms in MARKER_SETS.values() for m in ms.markers}
    scores: dict[str, int] = {}
    for _, prefix, name in kept:
        scores[prefix] = scores.get(prefix, 0) + (2 if name in known else 1)
    main = max(scores, key=lambda p: scores[p]) if scores else ''
    markers: dict[str, int] = {}
    notes: list[str] = []
    ordered = [k for k in kept if k[1] == main] + [k for k in kept if k[1] != main]
    for index, prefix, name in ordered:
        key = name if prefix == main else (f'{prefix}:{name}' if prefix else name)
        if key in markers:
            notes.append(f'point {index} repeats the label {labels[index]!r}; ignored')
            continue
        markers[key] = index
    others = tuple(sorted({p for _, p, _ in kept if p != main}))
    return _Pool(
        markers, main, tuple(unlabelled), tuple(i for i, _, _ in model), others, tuple(notes)
    )


def _choose_marker_set(source: str, pool: _Pool, wanted: str | None) -> MarkerSet:
    """The marker set named ``wanted``, or the one whose segment markers the file has most of."""
    if wanted is not None:
        return MARKER_SETS[wanted]
    best = max(
        MARKER_SETS.values(),
        key=lambda ms: (
            sum(m in pool.markers for m in ms.pelvis),
            sum(m in pool.markers for m in ms.markers),
        ),
    )
    if not any(m in pool.markers for m in best.pelvis):
        options = '; '.join(f'{ms.title}: {" ".join(ms.pelvis)}' for ms in MARKER_SETS.values())
        raise MarkerGapError(
            source, 'marker set', f'no known pelvis markers ({options}) among the labels'
        )
    return best


def _check_needed(
    source: str,
    needs: Mapping[str, tuple[str, ...]],
    pool: _Pool,
    markers: Mapping[str, FloatArray],
) -> None:
    """Raise MarkerGapError for a needed marker that is absent or missing on every frame."""
    for seg, names in needs.items():
        for name in names:
            if name not in markers:
                where = f' (prefix {pool.prefix!r})' if pool.prefix else ''
                raise MarkerGapError(
                    source,
                    f'marker {name}',
                    f'segment {seg} needs it but the file has no such marker{where}',
                )
            if not np.isfinite(markers[name]).any():
                raise MarkerGapError(
                    source,
                    f'marker {name}',
                    f'segment {seg} needs it but it is missing on all {len(markers[name])} frames',
                )
