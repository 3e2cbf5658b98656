"""Tunable settings of the retargeter (:class:`RetargetOptions`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import RetargetConfigError

#: How a singular period's middle angle is set (:class:`RetargetOptions`).
SINGULAR_MIDDLE = ('measured', 'interpolated')


@dataclass(frozen=True)
class RetargetOptions:
    """Tunable settings of the retargeter.

    Attributes:
        singular_threshold: A 3-DOF group is *near its singularity* on frames where its middle
            angle is within this of a singular angle [rad]; those frames get the singular-region
            treatment. Default 10°. Must be in (0, π/4).
        singular_middle: The middle angle inside a singular period: ``measured`` (default: the
            rotation's distance from the singularity, on the side the interpolation says) or
            ``interpolated`` (the linear guess itself); see :mod:`retarget_core.singular`.
        track_window: A run's solution track is the one closest to mid-range over its first
            ``track_window`` frames [frames]; None (default): the whole run in the batch, the
            part in the lookahead buffer when streaming. Set it to the stream's lookahead to
            make the batch take the stream's decisions.
        glitch_angle: A group's input turning more than this in one frame and back within
            ``glitch_frames`` is a source glitch, repaired (:mod:`retarget_core.glitch`)
            [rad]. Default 90°. In (0, π).
        glitch_frames: The longest glitch repaired [frames]; 0 turns the repair off. Default
            36 (0.3 s at 120 Hz; the carried HDM05 takes have them up to 32 frames long). The
            stream repairs those whose return is in its lookahead.
        limit_steps: Hold every joint step within ``min(max_step, step_gain·Δθ +
            step_floor)``, Δθ the group input's rotation in the frame
            (:mod:`retarget_core.steps`). Default True.
        step_gain: The multiple of the segment's own rotation a joint may move in a frame
            [1]. Default 5 (the exact split never needs more farther than 14° from the
            singularity: ``1 + cot 14° = 5``).
        step_floor: Allowance on top [rad/frame]. Default 0.01.
        max_step: Absolute bound on a joint's step [rad/frame]. Default 0.45.
    """

    singular_threshold: float = math.radians(10.0)
    singular_middle: str = 'measured'
    track_window: int | None = None
    glitch_angle: float = math.pi / 2
    glitch_frames: int = 36
    limit_steps: bool = True
    step_gain: float = 5.0
    step_floor: float = 0.01
    max_step: float = 0.45

    def __post_init__(self) -> None:
        t = self.singular_threshold
        if isinstance(t, bool) or not isinstance(t, int | float) or not 0.0 < t < math.pi / 4:
            raise RetargetConfigError(
                f'options: singular_threshold: expected an angle in (0, pi/4) [rad], got {t!r}'
            )
        w = self.track_window
        if w is not None and (isinstance(w, bool) or not isinstance(w, int) or w < 1):
            raise RetargetConfigError(
                f'options: track_window: expected None or an integer >= 1 [frames], got {w!r}'
            )
        g = self.glitch_angle
        if isinstance(g, bool) or not isinstance(g, int | float) or not 0.0 < g < math.pi:
            raise RetargetConfigError(
                f'options: glitch_angle: expected an angle in (0, pi) [rad], got {g!r}'
            )
        n = self.glitch_frames
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise RetargetConfigError(
                f'options: glitch_frames: expected an integer >= 0 [frames], got {n!r}'
            )
        if not isinstance(self.limit_steps, bool):
            raise RetargetConfigError(
                f'options: limit_steps: expected true or false, got {self.limit_steps!r}'
            )
        for key, low in (('step_gain', 1.0), ('step_floor', 0.0), ('max_step', 0.0)):
            v = getattr(self, key)
            ok = not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v)
            if not ok or v < low or (key == 'max_step' and v == 0.0):
                unit = '' if key == 'step_gain' else ' [rad/frame]'
                raise RetargetConfigError(
                    f'options: {key}: expected a finite number '
                    f'{">" if key == "max_step" else ">="} {low:g}{unit}, got {v!r}'
                )
        if self.singular_middle not in SINGULAR_MIDDLE:
            raise RetargetConfigError(
                f'options: singular_middle: expected one of {SINGULAR_MIDDLE}, '
                f'got {self.singular_middle!r}'
            )
