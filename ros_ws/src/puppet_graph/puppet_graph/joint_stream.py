"""Checking joint-state frames on a stream before a stage uses them (no ROS here).

Every stage of the graph takes ``sensor_msgs/JointState`` frames from software it does not
control. A frame is used only if it carries every expected joint exactly once with a finite
position and a stamp later than the last one used; joints are matched by name, so any order
is fine. Anything else is dropped and counted by reason — never a crash, never a guess.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

DROP_REASONS = (
    'non_finite',
    'missing_joints',
    'unknown_joints',
    'duplicate_joints',
    'length_mismatch',
    'duplicate_stamp',
    'stamp_out_of_order',
)


#: Sanity ranges of what a stage takes from a joint-state stream; a frame beyond one is a
#: counted, logged drop (``out_of_range``), never used: one absurd frame would otherwise move
#: a whole lookahead window (the limit filters), a simulated robot or a learned feedforward.
#: A human's channel values [m or rad]: root translation within a 1 km room, joint angles
#: unwrapped (the takes the project carries stay within 40).
MAX_ABS_HUMAN_CHANNEL = 1000.0
#: A robot joint angle [rad], retargeted (not wrapped; the carried takes stay within 14.4 rad)
#: or commanded: |q| <= 8π, four turns either way (the limit filters' ``MAX_ABS_ANGLE`` too).
MAX_ABS_JOINT_ANGLE = 8 * math.pi
#: A joint velocity [rad/s]: 400 times the DB's fastest limit (2.6 rad/s).
MAX_ABS_JOINT_VELOCITY = 1000.0
#: A joint torque [N·m]: over thirty times the DB's largest effort limit (300 N·m).
MAX_ABS_JOINT_EFFORT = 1e4


@dataclass(frozen=True)
class Dropped:
    """Why a frame was not used, in words for the log."""

    reason: str
    detail: str


def out_of_range(
    values: FloatArray, names: Sequence[str], bound: float, what: str, unit: str
) -> Dropped | None:
    """Why a frame's ``values`` (in ``names`` order) are unusable: the first joint whose
    magnitude exceeds ``bound`` [``unit``]; None if all are within it."""
    big = np.abs(values) > bound
    if not big.any():
        return None
    j = int(np.flatnonzero(big)[0])
    return Dropped(
        'out_of_range',
        f'{what} of {names[j]}: {float(values[j]):.6g} {unit} is outside |{what}| <= '
        f'{bound:g} {unit}',
    )


class JointFrameChecker:
    """Reorders frames by joint name and drops the ones a stage must not use.

    Args:
        names: the joints the stage needs, in the order it wants them.
        allow_extra: accept (and ignore) joints beyond ``names`` instead of dropping the frame.
    """

    def __init__(self, names: Sequence[str], *, allow_extra: bool = False) -> None:
        if len(set(names)) != len(names):
            raise ValueError('joint names must be unique')
        self.names = list(names)
        self.allow_extra = allow_extra
        self.last_stamp_ns: int | None = None
        self.drops: Counter[str] = Counter()
        self.accepted = 0
        self._order_cache: tuple[tuple[str, ...], np.ndarray] | None = None

    def _order(self, names: Sequence[str]) -> np.ndarray | Dropped:
        key = tuple(names)
        if self._order_cache is not None and self._order_cache[0] == key:
            return self._order_cache[1]
        index = {name: i for i, name in enumerate(key)}
        if len(index) != len(key):
            return Dropped('duplicate_joints', 'a joint name appears twice')
        missing = [n for n in self.names if n not in index]
        if missing:
            return Dropped('missing_joints', f'missing {missing[:5]}')
        if not self.allow_extra and len(key) != len(self.names):
            extra = [n for n in key if n not in set(self.names)]
            return Dropped('unknown_joints', f'unknown {extra[:5]}')
        order = np.array([index[n] for n in self.names])
        self._order_cache = (key, order)
        return order

    def check(
        self, stamp_ns: int, names: Sequence[str], positions: Sequence[float]
    ) -> FloatArray | Dropped:
        """The frame's positions in ``self.names`` order [rad or m], or why it is dropped."""
        result = self._check(stamp_ns, names, positions)
        if isinstance(result, Dropped):
            self.drops[result.reason] += 1
        else:
            self.accepted += 1
            self.last_stamp_ns = stamp_ns
        return result

    def _check(
        self, stamp_ns: int, names: Sequence[str], positions: Sequence[float]
    ) -> FloatArray | Dropped:
        q = self.field(names, positions, 'positions')
        if isinstance(q, Dropped):
            return q
        if self.last_stamp_ns is not None:
            if stamp_ns == self.last_stamp_ns:
                return Dropped('duplicate_stamp', f'stamp {stamp_ns} ns seen already')
            if stamp_ns < self.last_stamp_ns:
                return Dropped(
                    'stamp_out_of_order',
                    f'stamp {stamp_ns} ns before the last used {self.last_stamp_ns} ns',
                )
        return q

    def field(
        self, names: Sequence[str], values: Sequence[float], what: str
    ) -> FloatArray | Dropped:
        """A field of a frame (positions, velocity, effort) in ``self.names`` order, by the
        cached name order; why not, if it has the wrong length or a non-finite value. Not
        counted: :meth:`check` does that for the positions, the caller decides for others."""
        if len(values) != len(names):
            return Dropped('length_mismatch', f'{len(names)} names but {len(values)} {what}')
        order = self._order(names)
        if isinstance(order, Dropped):
            return order
        v: FloatArray = np.asarray(values, dtype=np.float64)[order]
        if not np.isfinite(v).all():
            bad = [self.names[i] for i in np.flatnonzero(~np.isfinite(v))[:5]]
            return Dropped('non_finite', f'non-finite {what} of {bad}')
        return v

    def reset(self) -> None:
        """Forget the last stamp (a new trial starts; its stamps may restart)."""
        self.last_stamp_ns = None
