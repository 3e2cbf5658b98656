"""One latency budget for the live chain (SPEC §2.6): how the buffering stages share it.

A performer's frame reaches the robot command after waiting in three lookahead buffers, one
after the other: ``ik_mapper`` (singular-region interpolation and source-glitch repair, SPEC
§2.1), ``joint_limit_scaler`` (local scaling needs the end of an excursion, §2.2) and
``velocity_limiter`` (the backward pass, §2.3). ``latency_budget_s`` is their sum, in whole
frames: at frame rate ``f`` the stages get ``n = floor(budget · f)`` frames between them, never
more, so the lookahead part of the latency is at most the budget (the processing, about a
millisecond per hop, comes on top: ``bench/bench_graph.py``).

**The rule** (:func:`split_budget`), from the measurement ``python bench/bench_live.py
--splits`` (RMS of the chained streaming stages against the offline chain over the 41 HDM05
trials; docs/live_path.md quotes the table):

1. ``ik_mapper`` gets ``floor(n / 6)`` frames, at most :data:`IK_MAX_S`. Lookahead here buys
   little RMS (it cost 0.004 rad at 150 ms), but when the rule was set a source glitch — a
   segment that flips by about 180° for a frame or two and back — was only repaired when its
   return was inside the window. The stream now holds a suspected glitch until its return
   (:mod:`retarget_core.streaming`), and re-measured with that, 0 IK frames is better: 0.0935
   against 0.0984 rad at 150 ms (0 + 0 + 18 against 3 + 0 + 15), 0.0554 against 0.0559 at
   750 ms. What the IK share still buys is the singular-region interpolation, which the
   HDM05 trials hardly need: to be measured on the Bandai takes before the share goes.
2. ``velocity_limiter`` gets the rest, up to :data:`VELOCITY_MAX_S`: the backward pass is
   where a short budget pays most (at 150 ms every frame moved from it to the scaler or to
   the IK costs about 0.0013 rad of RMS).
3. ``joint_limit_scaler`` gets what remains beyond that: at long budgets seeing an
   excursion's end pays more than a still longer backward pass.

The shipped profiles (:data:`PROFILES`): ``live`` (0.15 s: 3 + 0 + 15 frames at 120 Hz) and
``fidelity`` (0.75 s, the old three 0.25 s windows' total: 3 + 27 + 60).
A stage's own ``lookahead_s`` (>= 0) overrides its share.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

from .param_spec import ranged

#: The buffering stages, source to robot.
STAGES = ('ik_mapper', 'joint_limit_scaler', 'velocity_limiter')
#: Shipped budgets [s].
PROFILES = {'live': 0.15, 'fidelity': 0.75}
#: The IK stage's share is at most this [s] (3 frames at 120 Hz: a glitch of up to 2 frames).
IK_MAX_S = 0.025
#: The velocity limiter's share is at most this [s]; the scaler gets the rest.
VELOCITY_MAX_S = 0.5


def budget_frames(budget_s: float, rate_hz: float) -> int:
    """Whole frames of lookahead the budget holds at ``rate_hz`` (never over the budget)."""
    if not (math.isfinite(budget_s) and budget_s >= 0.0 and rate_hz > 0.0):
        raise ValueError(f'latency budget {budget_s} s at {rate_hz} Hz: expected >= 0 and > 0')
    return math.floor(budget_s * rate_hz + 1e-9)


def split_budget(budget_s: float, rate_hz: float) -> dict[str, int]:
    """Each stage's lookahead [frames] out of ``budget_s`` at ``rate_hz`` (the module's rule).

    Raises:
        ValueError: A budget that is not a finite number >= 0, or a rate that is not > 0.
    """
    n = budget_frames(budget_s, rate_hz)
    ik = min(n // 6, budget_frames(IK_MAX_S, rate_hz))
    velocity = min(n - ik, budget_frames(VELOCITY_MAX_S, rate_hz))
    return {
        'ik_mapper': ik,
        'joint_limit_scaler': n - ik - velocity,
        'velocity_limiter': velocity,
    }


#: ``lookahead_s`` of a stage that takes its share of the budget.
SHARE = -1.0
#: Sanity bound of a budget or a stage's lookahead [s]: a lookahead delays the robot by as much.
MAX_S = 10.0


def budget_field() -> Any:
    """A stage parameter class's ``latency_budget_s`` field: the ``fidelity`` profile's budget
    by default, in ``[0, MAX_S]`` [s]."""
    return ranged(PROFILES['fidelity'], 0.0, MAX_S)


def lookahead_field() -> Any:
    """A stage parameter class's ``lookahead_s`` field: :data:`SHARE` (this stage's share of
    ``latency_budget_s``) by default, else in ``[0, MAX_S]`` [s]."""
    return ranged(
        SHARE, 0.0, MAX_S, special=(SHARE, "takes this stage's share of latency_budget_s")
    )


def stage_lookahead_s(stage: str, budget_s: float, lookahead_s: float, rate_hz: float) -> float:
    """The lookahead [s] a stage runs at ``rate_hz``: its own ``lookahead_s`` if >= 0, else
    (:data:`SHARE`) its share of the budget (a whole number of frames, as seconds)."""
    if lookahead_s != SHARE:
        return lookahead_s
    return split_budget(budget_s, rate_hz)[stage] / rate_hz


def profile_budget(profile: str) -> float:
    """The budget [s] of a shipped profile.

    Raises:
        ValueError: An unknown profile (names the known ones).
    """
    if profile not in PROFILES:
        raise ValueError(f'profile: expected one of {", ".join(PROFILES)}, got {profile!r}')
    return PROFILES[profile]


class BudgetedStage:
    """The budget parameters of a buffering stage's parameter dataclass (a mixin: no fields).

    The dataclass declares ``latency_budget_s`` (:func:`budget_field`) and ``lookahead_s``
    (:func:`lookahead_field`), whose ranges its ``check_ranges`` checks, and sets
    :attr:`STAGE`; :meth:`lookahead_at` is what the node runs.
    """

    STAGE: ClassVar[str]
    latency_budget_s: float
    lookahead_s: float

    def lookahead_at(self, rate_hz: float) -> float:
        """The lookahead [s] at ``rate_hz``: ``lookahead_s``, or this stage's budget share."""
        return stage_lookahead_s(self.STAGE, self.latency_budget_s, self.lookahead_s, rate_hz)
