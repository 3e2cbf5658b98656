"""``joint_limit_scaler``: ``retarget/joint_states`` → ``limits/position/joint_states``.

SPEC §2.2 local scaling (or global / clamp / coupled per joint), streaming
(:class:`limit_filters.streaming.StreamingJointLimitScaler`) with a lookahead — its share of
``latency_budget_s``, or ``lookahead_s`` — that is exactly the latency it adds. Limits from
the robot description, tightened by ``joint_limits.*``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar

from puppet_graph import latency_budget, ros_io, topics
from puppet_graph.param_spec import check_ranges, ranged

from .errors import LimitFiltersError
from .filter_node import LimitFilterNode
from .limits import ScalerOptions
from .ros_limits import ROBOT_PARAMETERS, declare_limits, declare_robot, robot_paths
from .streaming import StreamFrame, StreamingJointLimitScaler

#: Sanity bounds of the parameters (a value beyond them is a typo, not a setting). A margin
#: above 1 would widen each side of an excursion by more than the excursion's own length (the
#: blend would rescale frames far from any limit violation); SPEC §2.2's value is 0.2.
MAX_MARGIN = 1.0
#: A lookahead longer than this [s] delays the robot by as much.
MAX_LOOKAHEAD_S = ros_io.MAX_LOOKAHEAD_S
#: More than this [Hz] is no motion-capture rate.
MAX_RATE_HZ = ros_io.MAX_RATE_HZ


@dataclass(frozen=True)
class ScalerParams(latency_budget.BudgetedStage):
    """Parameters of the node beyond the limits (see :class:`ScalerOptions`).

    Attributes:
        margin: expansion margin of an excursion on each side [fraction of an excursion]
            (of its length), at most :data:`MAX_MARGIN` (SPEC §2.2 uses 0.2).
        default_mode: ``local``, ``global``, ``clamp`` or ``coupled``.
        modes: per-joint modes, entries ``JOINT:mode``.
        coupled_groups: joints scaled together, entries ``A,B,C``.
        latency_budget_s: the chain's lookahead budget [s] (performer frame → robot command,
            :mod:`puppet_graph.latency_budget`: 0.75 ``fidelity``, 0.15 ``live``); this stage
            takes its share by the module's rule.
        lookahead_s: -1 (the share), or this stage's own lookahead [s] = the latency it adds,
            at most :data:`MAX_LOOKAHEAD_S`.
        rate_hz: frame rate until a trial start event gives it [Hz], at most
            :data:`MAX_RATE_HZ`.
        recovery_s: streaming fallback: the least time its factor takes to rise from 0 to 1
            once the input is back inside the limits [s].
        idle_timeout_s: flush the buffer after this long without input [s]; longer than the
            ik_mapper's (0.5 s), so that its idle flush reaches this node first.
        repair_self_collision: move each output frame that sinks one link into another out
            along the robot's Jacobian (:mod:`humanoid_description.collision`; the offline
            chain does the same, ``trial_pipeline``), counted and logged.
    """

    STAGE: ClassVar[str] = 'joint_limit_scaler'

    margin: float = ranged(0.2, 0.0, MAX_MARGIN, live=True)
    default_mode: str = 'local'
    modes: tuple[str, ...] = ()
    coupled_groups: tuple[str, ...] = ()
    latency_budget_s: float = latency_budget.budget_field()
    lookahead_s: float = latency_budget.lookahead_field()
    rate_hz: float = ranged(120.0, 0.0, MAX_RATE_HZ, low_open=True)
    recovery_s: float = ranged(0.25, 0.0, low_open=True)
    idle_timeout_s: float = ranged(0.75, 0.0, low_open=True)
    repair_self_collision: bool = True

    def __post_init__(self) -> None:
        seen: set[str] = set()
        for entry in self.modes:
            if entry.count(':') != 1 or not entry.partition(':')[0]:
                raise LimitFiltersError(f"modes: expected 'JOINT:mode', got {entry!r}")
            name = entry.partition(':')[0]
            if name in seen:
                raise LimitFiltersError(f'modes: joint {name!r} is given twice')
            seen.add(name)
        check_ranges(self, LimitFiltersError)
        self.options(self.rate_hz)  # margin, default_mode, lookahead_s, rate_hz, recovery_s

    def options(self, rate_hz: float) -> ScalerOptions:
        return ScalerOptions(
            margin=self.margin,
            default_mode=self.default_mode,  # type: ignore[arg-type]
            modes=dict(entry.split(':') for entry in self.modes),  # type: ignore[misc]
            coupled_groups=tuple(tuple(g.split(',')) for g in self.coupled_groups),
            lookahead_s=self.lookahead_at(rate_hz),
            rate_hz=rate_hz,
            recovery_s=self.recovery_s,
        )


class JointLimitScalerNode(LimitFilterNode):
    def __init__(self) -> None:
        super().__init__('joint_limit_scaler', topics.RETARGETED, topics.POSITION_LIMITED)
        params = ros_io.declare_options(self, ScalerParams)
        robot, names = declare_robot(self)
        limits = declare_limits(self, robot, names)
        params.options(params.rate_hz).resolve(names)  # refuse unknown joints at start-up
        self.params = params
        # margin may change live: the filter made at the next trial's start takes it
        ros_io.freeze_parameters(self, params, self._set_live)
        self.start_filter(
            limits,
            lambda rate: StreamingJointLimitScaler(limits, self.params.options(rate)),
            params.rate_hz,
            params.idle_timeout_s,
            with_velocity=False,
        )
        self.collision: Any = None
        self.repairs: Any = None
        if params.repair_self_collision:  # (MuJoCo only then: the node loads light without)
            from humanoid_description.collision import RepairReport, SelfCollision
            from humanoid_description.robot_yaml import load_robot_config

            urdf, config_path = robot_paths(
                *(self.get_parameter(key).value for key in ROBOT_PARAMETERS)
            )
            self.collision = SelfCollision(names, urdf, load_robot_config(config_path, urdf))
            self.repairs = RepairReport()
        self.get_logger().info(
            f'{len(names)} joints, mode {params.default_mode}, margin {params.margin:g}, '
            f'lookahead {params.lookahead_at(params.rate_hz):g} s at {params.rate_hz:g} Hz '
            f'(latency budget {params.latency_budget_s:g} s), self-collision repair '
            f'{"on" if self.collision is not None else "off"}'
        )

    def _publish(self, frames: list[StreamFrame]) -> None:
        if self.collision is not None:
            low, high = self.limits.min_position, self.limits.max_position
            frames = [
                dataclasses.replace(f, q=self.collision.repaired(f.q, low, high, self.repairs))
                for f in frames
            ]
        super()._publish(frames)

    def close(self) -> None:
        if self.repairs is not None:
            self.get_logger().info(self.repairs.text())
        super().close()

    def _set_live(self, params: ScalerParams) -> None:
        self.params = params


def main(args: list[str] | None = None) -> int:
    return ros_io.run(JointLimitScalerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
