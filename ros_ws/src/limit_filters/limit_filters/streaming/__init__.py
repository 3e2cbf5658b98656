"""Streaming forms of both filters: push a frame, get the frames that are final.

Both classes keep a lookahead of ``L`` frames (``options.lookahead_frames``): frame ``i`` is
emitted when frame ``i + L`` is pushed, so each adds exactly ``L / f`` seconds of latency
(``L = 0``: a frame is emitted when it is pushed). :meth:`flush` at the end of a trial (or
after an idle timeout) emits every buffered frame and ends the trial; the next push starts a
new one. With ``L >= N`` nothing is emitted before the flush, and the flush computes the
offline result of the buffered trial (same arithmetic), so the streaming output *is* the
offline output (tested to 1e-12).

Frames are assumed evenly spaced at ``rate_hz``; stamps [ns] are carried through untouched and
must increase within a trial.

Modules: :mod:`.velocity` (:class:`StreamingVelocityLimiter`, SPEC §2.3), :mod:`.scaler`
(:class:`StreamingJointLimitScaler`, SPEC §2.2), :mod:`.base` (:class:`StreamFrame`, the
buffer and input checks both share, :func:`run_stream`).
"""

from .base import StreamFrame, run_stream
from .scaler import StreamingJointLimitScaler
from .velocity import StreamingVelocityLimiter

__all__ = [
    'StreamFrame',
    'StreamingJointLimitScaler',
    'StreamingVelocityLimiter',
    'run_stream',
]
