"""Groups of fewer than three joints: a 2-joint split, a hinge fitted to the rotation, and a
hinge whose bone the robot map gives (the Unitree H1's torso and elbows; a G1 whose wrist yaw
is held, so its wrist is a 2-joint group).

Round trip: motion the robot makes itself, seen as a performer whose segments carry the
robot's link poses through random frame turns and a moving world placement, comes back
exactly wherever the split is exact (away from singular frames and limited steps).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from humanoid_description.files import description_path
from retarget_core.config import robot_map_path, skeleton_map_from_dict
from retarget_core.elbow import twist_angles
from retarget_core.errors import RetargetConfigError
from retarget_core.euler import wrap
from retarget_core.poses import HumanBody, SegmentPoses
from retarget_core.retarget import Retargeter
from retarget_core.robot import RobotKinematics
from retarget_core.robot_map import robot_map_from_dict
from retarget_core.streaming import StreamingRetargeter

FRAMES = 600
#: performer segments carrying a robot role's link pose (roles the robot lacks are left out)
ROLES = ('left_upper_arm', 'left_forearm', 'left_hand', 'right_upper_arm', 'right_forearm',
         'right_hand')  # fmt: skip
#: the torso triangle's points, fixed in the thorax link's frame [m]
TRIANGLE = {'h_waist': (0.0, 0.0, -0.2), 'h_lshoulder': (0.0, 0.2, 0.3),
            'h_rshoulder': (0.0, -0.2, 0.3)}  # fmt: skip


def _map_data(name: str) -> dict:
    return yaml.safe_load(robot_map_path(name).read_text())


def _g1_with_a_two_joint_wrist() -> RobotKinematics:
    data = copy.deepcopy(_map_data('g1'))
    for side in ('left', 'right'):
        data['groups'][f'{side}_wrist']['joints'] = [
            f'{side}_wrist_roll_joint',
            f'{side}_wrist_pitch_joint',
        ]
        data['links'][f'{side}_hand'] = f'{side}_wrist_pitch_link'
        data.setdefault('hold', {})[f'{side}_wrist_yaw_joint'] = 0.0
    for pose in data['reference_poses'].values():
        pose.pop('left_wrist_yaw_joint', None)
        pose.pop('right_wrist_yaw_joint', None)
    return RobotKinematics(
        robot_map_from_dict(data, 'g1_two_joint_wrist.yaml'), description_path('g1')
    )


def _h1() -> RobotKinematics:
    return RobotKinematics(robot_map_from_dict(_map_data('h1'), 'h1.yaml'), description_path('h1'))


def _smooth(rng: np.random.Generator, t: np.ndarray) -> np.ndarray:
    out = sum(
        rng.uniform(0.5, 1.0)
        * np.sin(2 * math.pi * rng.uniform(0.15, 0.6) * t + rng.uniform(0, 6.3))
        for _ in range(3)
    )
    return np.asarray(out / np.abs(out).max())


def _motion(robot: RobotKinematics, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(FRAMES) / 120.0
    lo, hi = robot.position_limits()
    q = (lo + hi) / 2 + 0.6 * (hi - lo) / 2 * np.stack([_smooth(rng, t) for _ in robot.names], 1)
    held = robot.q_index(list(robot.robot_map.hold))
    q[:, held] = robot.hold_q[held]
    return q


def _performer(
    robot: RobotKinematics, q: np.ndarray, seed: int
) -> tuple[Retargeter, SegmentPoses]:
    """The performer of ``q``: one segment per role (its link pose through a random frame turn),
    a tip point per arm bone, the triangle's points; its rest pose is the robot's ``zero``."""
    rng = np.random.default_rng(seed + 1)
    roles = ['pelvis', 'thorax', *(r for r in ROLES if r in robot.robot_map.links)]
    turns = {r: Rotation.random(random_state=rng).as_matrix() for r in roles}
    bones = {role: (tip, bone) for arm in robot.arm_bones().values() for role, tip, bone in arm}

    def poses(qs: np.ndarray, world: np.ndarray, shift: np.ndarray) -> SegmentPoses:
        rot, pos = robot.link_poses(
            qs, sorted({*roles, *(tip for tip, _ in bones.values() if tip)})
        )
        names, quats, points = [], [], []

        def add(name: str, r: np.ndarray, p: np.ndarray) -> None:
            names.append(name)
            quats.append(Rotation.from_matrix(world @ r).as_quat())
            points.append(np.einsum('nij,nj->ni', world, p) + shift)

        for role in roles:
            add(f'h_{role}', rot[role] @ turns[role], pos[role])
        for role, (tip, bone) in bones.items():
            end = pos[tip] if tip else pos[role] + 0.25 * rot[role] @ bone
            add(f'h_{role}_tip', rot[role], end)
        for name, point in TRIANGLE.items():
            add(name, rot['thorax'], pos['thorax'] + rot['thorax'] @ np.array(point))
        return SegmentPoses(tuple(names), np.stack(quats, 1), np.stack(points, 1))

    smap = skeleton_map_from_dict(
        {
            'formats': ['bvh'],
            'pelvis': 'h_pelvis',
            'triangle': {
                'role': 'thorax',
                'waist': 'h_waist',
                'left_shoulder': 'h_lshoulder',
                'right_shoulder': 'h_rshoulder',
            },  # fmt: skip
            'links': {r: f'h_{r}' for r in roles[2:]},
            'bones': {role: [f'h_{role}', f'h_{role}_tip'] for role in bones},
            'reference': {'human': 'rest', 'robot': 'zero'},
        },
        'performer.yaml',
    )
    q_ref = robot.q_from_angles(robot.robot_map.reference_angles('zero', 'test'))
    rest = poses(q_ref[None], np.eye(3)[None], rng.normal(size=3))
    parents = {name: (None if name == 'h_pelvis' else 'h_pelvis') for name in rest.names}
    t = np.arange(q.shape[0]) / 120.0
    world = Rotation.from_rotvec(
        np.stack([0.4 * _smooth(rng, t) for _ in range(3)], 1)
    ).as_matrix()
    trial = poses(q, world, rng.normal(size=3) + 0.2 * _smooth(rng, t)[:, None])
    return Retargeter(robot, smap, HumanBody(rest, parents)), trial


@pytest.mark.parametrize('seed', [0, 1])
@pytest.mark.parametrize('make', [_g1_with_a_two_joint_wrist, _h1], ids=['g1_2dof_wrist', 'h1'])
def test_motion_the_robot_makes_comes_back_exactly(make, seed: int, report: list[str]) -> None:
    robot = make()
    q = _motion(robot, seed)
    retargeter, trial = _performer(robot, q, seed)
    result = retargeter.retarget(trial)
    exact = np.ones(q.shape, dtype=bool)
    for g, grp in enumerate(robot.groups):
        exact[np.ix_(result.treated[:, g], grp.q_index)] = False
    err = np.abs(wrap(result.q - q))[exact]
    kinds = sorted({f'{len(g.spec.joints)}-joint {g.spec.fit if g.spec.is_hinge else "split"}'
                    for g in robot.groups})  # fmt: skip
    report.append(
        f'{robot.robot_map.name} seed {seed} ({", ".join(kinds)}): largest error {err.max():.1e} '
        f'rad on {exact.all(axis=1).mean():.0%} of frames'
    )
    assert exact.all(axis=1).mean() > 0.5
    assert err.max() < 1e-9
    # the stream gives the batch's angles on the groups of fewer than three joints (a 3-joint
    # group leaves a singular period differently when its end is past the lookahead)
    stream = StreamingRetargeter(retargeter, lookahead=5)
    frames = [f for i in range(FRAMES) for f in stream.push(trial.frames_slice(i, i + 1), tag=i)]
    frames += stream.flush()
    streamed = np.array([f.q for f in frames])
    reduced = np.concatenate([g.q_index for g in robot.groups if len(g.spec.joints) < 3])
    assert np.abs(wrap(streamed - result.q))[:, reduced][exact[:, reduced]].max() < 1e-9


def test_the_two_joint_wrist_points_the_axis_across_its_joints() -> None:
    """Where the target turns about the dropped virtual axis too, the two joints still point
    that axis exactly (the pitch link's x, the G1's forearm direction across roll and pitch)."""
    robot = _g1_with_a_two_joint_wrist()
    grp = next(g for g in robot.groups if g.spec.name == 'left_wrist')
    virtual = np.cross(*grp.axes)
    rng = np.random.default_rng(3)
    q = np.column_stack([rng.uniform(-1, 1, 50), rng.uniform(-1, 1, 50), rng.uniform(-1, 1, 50)])
    target = (
        Rotation.from_rotvec(q[:, :1] * grp.axes[0]).as_matrix()
        @ Rotation.from_rotvec(q[:, 1:2] * grp.axes[1]).as_matrix()
        @ Rotation.from_rotvec(q[:, 2:] * virtual).as_matrix()
    )
    from retarget_core.euler import split_xyz

    phi = split_xyz(grp.frame.T @ target @ grp.frame)
    reached = grp.relative_rotation(grp.to_q(phi)) @ grp.zero_rotation.T
    assert np.abs(reached @ virtual - target @ virtual).max() < 1e-12
    assert np.abs(grp.to_q(phi) - q[:, :2]).max() < 1e-12


def test_twist_angles_is_the_nearest_rotation_about_the_axis() -> None:
    rng = np.random.default_rng(4)
    axis = Rotation.random(random_state=rng).apply([0.0, 0.0, 1.0])
    targets = Rotation.random(20, random_state=rng).as_matrix()
    got = twist_angles(axis[None], targets[:, None])[:, 0]
    grid = np.linspace(-math.pi, math.pi, 20001)
    about = Rotation.from_rotvec(grid[:, None] * axis).as_matrix()
    best = grid[np.argmin(np.linalg.norm(about[None] - targets[:, None], axis=(2, 3)), axis=1)]
    assert np.abs(wrap(got - best)).max() < 1e-3
    exact = Rotation.from_rotvec(np.array([0.3, -2.0, 3.1])[:, None] * axis).as_matrix()
    assert np.allclose(twist_angles(axis[None], exact[:, None])[:, 0], [0.3, -2.0, 3.1])


def test_a_two_joint_group_with_oblique_axes_and_a_bone_where_the_arm_goes_on_are_refused(
    tmp_path,
) -> None:
    text = description_path('g1').read_text()
    roll = text.index('<joint name="left_shoulder_roll_joint"')
    axis = text.index('<axis xyz="1 0 0"/>', roll)
    urdf = tmp_path / 'g1_oblique.urdf'
    urdf.write_text(text[:axis] + '<axis xyz="0.6 0 0.8"/>' + text[axis + 19 :])
    data = _map_data('g1')
    data['groups']['left_shoulder']['joints'] = [
        'left_shoulder_pitch_joint',
        'left_shoulder_roll_joint',
    ]
    data['links']['left_upper_arm'] = 'left_shoulder_roll_link'
    data['hold'] = {'left_shoulder_yaw_joint': 0.0}
    for pose in data['reference_poses'].values():
        pose.pop('left_shoulder_yaw_joint', None)
    with pytest.raises(RetargetConfigError, match='the two joint axes are not perpendicular'):
        RobotKinematics(robot_map_from_dict(data, 'g1.yaml'), urdf)
    data = _map_data('g1')
    data['groups']['left_elbow']['bone'] = [1, 0, 0]
    with pytest.raises(
        RetargetConfigError, match="left_elbow.bone: the bone of 'left_forearm' runs"
    ):
        RobotKinematics(robot_map_from_dict(data, 'g1.yaml'), description_path('g1'))
    data = _map_data('h1')
    del data['groups']['left_elbow']['bone']
    with pytest.raises(RetargetConfigError, match='must give its bone'):
        RobotKinematics(robot_map_from_dict(data, 'h1.yaml'), description_path('h1'))
