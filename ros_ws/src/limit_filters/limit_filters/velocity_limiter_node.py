"""``velocity_limiter``: ``limits/position/joint_states`` → ``limits/velocity/joint_states``.

SPEC §2.3 forward/backward velocity limiting, streaming with a lookahead (its share of
``latency_budget_s``, or ``lookahead_s``)
(:class:`limit_filters.streaming.StreamingVelocityLimiter`): it adds exactly that latency.
Output frames carry position [rad] and velocity [rad/s]; every one is inside the position
limits, within the velocity limit of the frame before it and within the acceleration limit
(the robot YAML's ``joint_limits``) of the step before that.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from puppet_graph import latency_budget, ros_io, topics
from puppet_graph.param_spec import check_ranges, ranged

from .errors import LimitFiltersError
from .filter_node import LimitFilterNode
from .limits import MAX_K_S, VelocityOptions
from .ros_limits import declare_limits, declare_robot
from .streaming import StreamingVelocityLimiter

#: Sanity bounds of the parameters (a value beyond them is a typo, not a setting): a lookahead
#: longer than this [s] delays the robot by as much; more than this [Hz] is no mocap rate.
MAX_LOOKAHEAD_S = ros_io.MAX_LOOKAHEAD_S
MAX_RATE_HZ = ros_io.MAX_RATE_HZ


@dataclass(frozen=True)
class VelocityParams(latency_budget.BudgetedStage):
    """Parameters of the node beyond the limits (see :class:`VelocityOptions`).

    Attributes:
        default_k_s: stiffness of joints not in ``k_s`` [1/frame²]: 0 = the robot's proposal
            per joint, else 0 < k_s < ``MAX_K_S`` (≈ 0.686, the filter's stability bound).
        k_s: per-joint stiffness, entries ``JOINT:value``.
        latency_budget_s: the chain's lookahead budget [s] (performer frame → robot command,
            :mod:`puppet_graph.latency_budget`: 0.75 ``fidelity``, 0.15 ``live``); this stage
            takes its share by the module's rule.
        lookahead_s: -1 (the share), or this stage's own lookahead [s] = the latency it adds,
            at most :data:`MAX_LOOKAHEAD_S`.
        predict_s: the backward pass of a frame released by the lookahead starts this far
            beyond the newest frame, on its continued step [s] (at most the lookahead; 0 =
            at the newest frame, the paper's streaming form; ``VelocityOptions.predict_s``).
        rate_hz: frame rate until a trial start event gives it [Hz], at most
            :data:`MAX_RATE_HZ`.
        k_s_rate_hz: the rate every ``k_s`` is quoted at [Hz] (the paper's 120), at most
            :data:`MAX_RATE_HZ`.
        idle_timeout_s: flush the buffer after this long without input [s]; longer than the
            joint_limit_scaler's (0.75 s), so that its idle flush reaches this node first.
        continue_across_trials: rate-limit a trial's first frames from the last frame sent
            (no step between trials exceeds the speed limit); false: each trial starts at its
            own first frame (a repeatable command per iteration; the robot must approach it
            itself, as ``db_sim`` does in lockstep mode).
    """

    STAGE: ClassVar[str] = 'velocity_limiter'

    default_k_s: float = ranged(0.0, 0.0, MAX_K_S, high_open=True)  # 0: the robot's proposal
    k_s: tuple[str, ...] = ()
    k_s_rate_hz: float = ranged(120.0, 0.0, MAX_RATE_HZ, low_open=True)
    latency_budget_s: float = latency_budget.budget_field()
    lookahead_s: float = latency_budget.lookahead_field()
    predict_s: float = ranged(0.25, 0.0, MAX_LOOKAHEAD_S)
    rate_hz: float = ranged(120.0, 0.0, MAX_RATE_HZ, low_open=True)
    idle_timeout_s: float = ranged(1.0, 0.0, low_open=True)
    continue_across_trials: bool = True

    def __post_init__(self) -> None:
        seen: set[str] = set()
        for entry in self.k_s:
            name, sep, value = entry.partition(':')
            try:
                float(value)
            except ValueError:
                raise LimitFiltersError(f"k_s: expected 'JOINT:value', got {entry!r}") from None
            if not name or not sep:
                raise LimitFiltersError(f"k_s: expected 'JOINT:value', got {entry!r}")
            if name in seen:
                raise LimitFiltersError(f'k_s: joint {name!r} is given twice')
            seen.add(name)
        check_ranges(self, LimitFiltersError)
        VelocityOptions(  # their checks
            lookahead_s=self.lookahead_at(self.rate_hz),
            rate_hz=self.rate_hz,
            k_s_rate_hz=self.k_s_rate_hz,
        )


class VelocityLimiterNode(LimitFilterNode):
    def __init__(self) -> None:
        super().__init__('velocity_limiter', topics.POSITION_LIMITED, topics.ROBOT_COMMAND)
        params = ros_io.declare_options(self, VelocityParams)
        robot, names = declare_robot(self)
        limits = declare_limits(self, robot, names)
        k_s = {name: robot.k_s[name] for name in names if name in robot.k_s}
        if params.default_k_s != 0.0:  # one stiffness for all (validated: 0 < k_s < MAX_K_S)
            k_s = {}
        k_s.update({e.split(':')[0]: float(e.split(':')[1]) for e in params.k_s})

        def options(rate: float) -> VelocityOptions:
            kwargs = {'default_k_s': params.default_k_s} if params.default_k_s != 0.0 else {}
            return VelocityOptions(
                k_s=k_s,
                lookahead_s=params.lookahead_at(rate),
                predict_s=params.predict_s,
                rate_hz=rate,
                k_s_rate_hz=params.k_s_rate_hz,
                **kwargs,
            )

        options(params.rate_hz).k_s_vector(names)  # refuse unknown joints at start-up
        ros_io.freeze_parameters(self)
        self.start_filter(
            limits,
            lambda rate: StreamingVelocityLimiter(limits, options(rate)),
            params.rate_hz,
            params.idle_timeout_s,
            with_velocity=True,
        )
        self.continue_across_trials = params.continue_across_trials
        self.get_logger().info(
            f'{len(names)} joints, lookahead {params.lookahead_at(params.rate_hz):g} s at '
            f'{params.rate_hz:g} Hz (latency budget {params.latency_budget_s:g} s), k_s quoted at '
            f'{params.k_s_rate_hz:g} Hz, acceleration limits on '
            f'{int(sum(limits.acceleration < math.inf))} joints'
        )


def main(args: list[str] | None = None) -> int:
    return ros_io.run(VelocityLimiterNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
