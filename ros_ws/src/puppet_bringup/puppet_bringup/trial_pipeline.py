"""A trial offline, as the graph computes it: motion file → robot joint angles → limits.

The same cores the nodes run (``retarget_core.retarget``, ``limit_filters``), on the whole
trial at once: with lookaheads at least as long as the trial the streaming nodes give the
same result (their graph test checks that).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from humanoid_description.collision import RepairReport, SelfCollision
from humanoid_description.files import DEFAULT_ROBOT, robot_files
from humanoid_description.robot_yaml import robot_config
from limit_filters.joint_limit_scaling import scale_trajectory
from limit_filters.limits import VelocityOptions, load_robot_limits
from limit_filters.velocity_limiting import frame_velocity, limit_trajectory_velocity
from mocap_bridge.readers import read_motion
from retarget_core.config import robot_map_path
from retarget_core.retarget import retarget_motion
from retarget_core.robot import RobotKinematics
from retarget_core.robot_map import load_robot_map

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class LimitedTrial:
    """One trial through retargeting and both limit filters.

    Attributes:
        source: the motion file.
        rate_hz: frame rate [Hz].
        names: robot joint names, the column order of every array.
        q_ik: ``(N, J)`` the human mapped to robot joints, limits not applied [rad].
        q_position: ``(N, J)`` after joint-angle scaling and the self-collision repair
            (:mod:`humanoid_description.collision`) [rad].
        q_desired: ``(N, J)`` after velocity limiting: what the robot is commanded [rad].
        qd_desired: ``(N, J)`` its velocity [rad/s].
        robot: the robot's name (``humanoid_description.files.robot_files``).
        collisions: what the self-collision repair did (None: not asked for).
    """

    source: Path
    rate_hz: float
    names: tuple[str, ...]
    q_ik: FloatArray
    q_position: FloatArray
    q_desired: FloatArray
    qd_desired: FloatArray
    robot: str = DEFAULT_ROBOT
    collisions: RepairReport | None = None


def limited_trial(
    path: str | Path,
    asf: str | Path | None = None,
    robot_name: str = DEFAULT_ROBOT,
    repair: bool = True,
) -> LimitedTrial:
    """Read, retarget and limit a motion file for the robot named ``robot_name``, with the
    shipped defaults of every stage (``repair``: frames that put one link into another are
    moved out after the joint-angle scaling, as the ``joint_limit_scaler`` node does)."""
    motion = read_motion(Path(path), asf=Path(asf) if asf else None)
    urdf, config = robot_files(robot_name)
    kinematics = RobotKinematics(load_robot_map(robot_map_path(robot_name)), urdf)
    result = retarget_motion(motion, robot=kinematics)
    robot = load_robot_limits(urdf, config)
    limits = robot.limits.select(result.names)
    q_position, _ = scale_trajectory(result.q, limits)
    report = None
    if repair:
        collision = SelfCollision(result.names, urdf, robot_config(robot_name))
        report = RepairReport()
        low, high = limits.min_position, limits.max_position
        q_position = np.array([collision.repaired(q, low, high, report) for q in q_position])
    options = VelocityOptions(k_s=dict(robot.k_s), rate_hz=motion.rate_hz)
    q_desired, _ = limit_trajectory_velocity(q_position, limits, options)
    return LimitedTrial(
        source=Path(path),
        rate_hz=float(motion.rate_hz),
        names=tuple(result.names),
        q_ik=result.q,
        q_position=q_position,
        q_desired=q_desired,
        qd_desired=frame_velocity(q_desired, motion.rate_hz),
        robot=robot_name,
        collisions=report,
    )
