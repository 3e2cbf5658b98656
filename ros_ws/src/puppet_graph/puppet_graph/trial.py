"""Trial start/end events (SPEC §3): what every node of the graph sees of a trial's bounds.

An event travels as JSON in a ``std_msgs/String`` on ``trial/events``; any ROS tool can show it
(``ros2 topic echo trial/events``) and a user's own software can send one. A trial starts with
a ``start`` event stamped with the trial's first frame and ends with an ``end`` event stamped
with its last, carrying how many frames were sent so that buffering nodes know when to flush.

DDS orders messages per topic only, so a trial's events and frames can overtake the
performer's URDF on ``human/robot_description``. An event therefore names the description its
trial needs by digest (:func:`description_digest`); a node holding another performer's
description knows it must wait for the right one.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import asdict, dataclass
from typing import Any

from .errors import GraphError

EVENT_KINDS = ('start', 'end')


class TrialEventError(GraphError):
    """A trial event message could not be understood."""


@dataclass(frozen=True)
class TrialEvent:
    """A trial's start or end.

    Attributes:
        kind: ``'start'`` or ``'end'``.
        trial: the trial's label (by default the motion file's stem).
        iteration: repetition index of this trial (0 for the first time it is played).
        stamp_ns: stamp of the trial's first (start) or last (end) frame [ns].
        frames: frames in the trial (start: frames to come; end: frames actually sent).
        rate_hz: the trial's frame rate [Hz].
        source: file or bag the trial comes from ('' for a live source).
        description: :func:`description_digest` of the performer's URDF ('' = not known).
    """

    kind: str
    trial: str
    iteration: int
    stamp_ns: int
    frames: int
    rate_hz: float
    source: str = ''
    description: str = ''

    def __post_init__(self) -> None:
        if self.kind not in EVENT_KINDS:
            raise TrialEventError(f'event kind must be one of {EVENT_KINDS}, got {self.kind!r}')
        if self.iteration < 0 or self.frames < 0 or not self.rate_hz > 0:
            raise TrialEventError(
                f'iteration and frames must be >= 0 and rate_hz > 0, got {asdict(self)}'
            )

    @property
    def bag_name(self) -> str:
        """A folder name for this trial's bag: ``<trial>_iter<k>`` in safe characters."""
        safe = re.sub(r'[^A-Za-z0-9_.-]+', '_', self.trial) or 'trial'
        return f'{safe}_iter{self.iteration}'

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> TrialEvent:
        """Parse an event; raises :class:`TrialEventError` saying what is wrong."""
        data = _json_object(text, 'trial event')
        fields = {'kind': str, 'trial': str, 'iteration': int, 'stamp_ns': int, 'frames': int}
        for key, kind in fields.items():
            if not isinstance(data.get(key), kind) or isinstance(data.get(key), bool):
                raise TrialEventError(f'trial event field {key!r} must be {kind.__name__}')
        rate = data.get('rate_hz')
        if not isinstance(rate, int | float) or isinstance(rate, bool):
            raise TrialEventError("trial event field 'rate_hz' must be a number")
        return cls(
            kind=data['kind'],
            trial=data['trial'],
            iteration=data['iteration'],
            stamp_ns=data['stamp_ns'],
            frames=data['frames'],
            rate_hz=float(rate),
            source=str(data.get('source', '')),
            description=str(data.get('description', '')),
        )


@dataclass(frozen=True)
class TrialRequest:
    """A request to a serving ``replay`` to play one iteration of a motion file (JSON in a
    ``std_msgs/String`` on ``trial/requests``), and, with ``ok``/``error`` set, the replay's
    answer on ``trial/request_status`` once the iteration is sent (or could not be).

    Attributes:
        file: the motion file; asf: its skeleton ('' = found by name).
        iteration: the iteration index its events carry.
        trial: the trial label ('' = the file's stem).
        ok: (status) whether it was played; error: why not.
    """

    file: str
    iteration: int = 0
    asf: str = ''
    trial: str = ''
    ok: bool = True
    error: str = ''

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    def answer(self, error: str = '') -> TrialRequest:
        """The status message for this request."""
        return TrialRequest(self.file, self.iteration, self.asf, self.trial, not error, error)

    @classmethod
    def from_json(cls, text: str) -> TrialRequest:
        """Parse a request; raises :class:`TrialEventError` saying what is wrong."""
        data = _json_object(text, 'trial request')
        if not data.get('file'):
            raise TrialEventError("trial request field 'file' is required")
        kinds = {'file': str, 'iteration': int, 'asf': str, 'trial': str, 'ok': bool, 'error': str}
        for key, kind in kinds.items():
            value = data.get(key, cls.__dataclass_fields__[key].default)
            if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
                raise TrialEventError(f'trial request field {key!r} must be {kind.__name__}')
        if data.get('iteration', 0) < 0:
            raise TrialEventError("trial request field 'iteration' must be >= 0")
        return cls(**{key: data[key] for key in kinds if key in data})


def _json_object(text: str, what: str) -> dict[str, Any]:
    """``text`` parsed as a JSON object; :class:`TrialEventError` naming ``what`` if not."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise TrialEventError(f'{what} is not JSON ({exc}): {text[:80]!r}') from None
    if not isinstance(data, dict):
        raise TrialEventError(f'{what} must be a JSON object, got {text[:80]!r}')
    return data


def description_digest(urdf: str) -> str:
    """A short digest (16 hex digits of SHA-256) naming a description text."""
    return hashlib.sha256(urdf.encode()).hexdigest()[:16]


def frame_stamp_ns(t0_ns: int, index: int, rate_hz: float) -> int:
    """Stamp of frame ``index`` of a trial that started at ``t0_ns`` [ns]."""
    return t0_ns + round(index * 1e9 / rate_hz)
