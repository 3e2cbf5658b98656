"""The DB URDF against SPEC §4: joints, chain, limits, axis signs, geometry and masses."""

from __future__ import annotations

import importlib.util
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from humanoid_description.limits import load_limits
from humanoid_description.models import pinocchio_joint_addresses, pinocchio_model
from humanoid_description.robot_yaml import RobotConfig
from humanoid_description.urdf import JointLimits, load_dynamics

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
SOURCE_URDF = PACKAGE_ROOT / 'urdf' / 'db.urdf'

#: SPEC §4, as written there: joint → (lower [deg], upper [deg], velocity [deg/s]).
SPEC_TABLE: dict[str, tuple[float, float, float]] = {
    'B_TR': (-30, 30, 60),
    'B_TAA': (-15, 15, 60),
    'B_TFE': (-15, 30, 60),
    'B_HN': (-30, 30, 120),
    'B_HT': (-20, 20, 120),
    'B_HR': (-45, 45, 120),
    **{
        f'{side}_{joint}': row
        for side in 'LR'
        for joint, row in (
            ('SFE', (-45, 100, 100)),
            ('SAA', (-10, 100, 100)),
            ('HR', (-60, 60, 150)),
            ('EB', (0, 120, 150)),
            ('WR', (-60, 60, 150)),
            ('WFE', (-45, 45, 150)),
            ('WAA', (-20, 20, 150)),
        )
    },
}
#: The chain order of SPEC §4: each joint's parent joint (None: the fixed pelvis).
PARENT_JOINT = {
    'B_TR': None,
    'B_TAA': 'B_TR',
    'B_TFE': 'B_TAA',
    'B_HN': 'B_TFE',
    'B_HT': 'B_HN',
    'B_HR': 'B_HT',
    **{
        f'{s}_{j}': (f'{s}_{p}' if p else 'B_TFE')
        for s in 'LR'
        for j, p in (
            ('SFE', None),
            ('SAA', 'SFE'),
            ('HR', 'SAA'),
            ('EB', 'HR'),
            ('WR', 'EB'),
            ('WFE', 'WR'),
            ('WAA', 'WFE'),
        )
    },
}
#: The effort limits chosen for the URDF [N·m]: trunk 300, neck 30, shoulder 150, elbow 100,
#: wrist 30.
ARM_EFFORT = {
    'SFE': 150.0,
    'SAA': 150.0,
    'HR': 150.0,
    'EB': 100.0,
    'WR': 30.0,
    'WFE': 30.0,
    'WAA': 30.0,
}


def expected_effort(name: str) -> float:
    if name.startswith('B_T'):
        return 300.0
    if name.startswith('B_H'):
        return 30.0
    return ARM_EFFORT[name[2:]]


UPPER_ARM, FOREARM = 0.258, 0.241


@pytest.fixture(scope='module')
def model() -> pin.Model:
    return pinocchio_model(SOURCE_URDF)


def poses(model: pin.Model, angles: dict[str, float]) -> dict[str, pin.SE3]:
    """World pose of every link frame at the given angles [rad] (others 0)."""
    data = model.createData()
    q = np.zeros(model.nq)
    index, _ = pinocchio_joint_addresses(model, list(angles))
    q[index] = list(angles.values())
    pin.framesForwardKinematics(model, data, q)
    return {
        f.name: data.oMf[i].copy()
        for i, f in enumerate(model.frames)
        if f.type == pin.FrameType.BODY
    }


def world_axes(model: pin.Model, angles: dict[str, float]) -> dict[str, np.ndarray]:
    """Each joint's axis in the world frame at the given angles (the Jacobian's ω columns)."""
    data = model.createData()
    q = np.zeros(model.nq)
    index, _ = pinocchio_joint_addresses(model, list(angles))
    q[index] = list(angles.values())
    pin.computeJointJacobians(model, data, q)
    return {
        model.names[j]: np.array(data.J[3:, model.joints[j].idx_v])
        for j in range(1, model.njoints)
    }


def test_joints_and_chain_order(model: pin.Model) -> None:
    limits = load_limits(SOURCE_URDF)
    assert list(limits) == list(SPEC_TABLE)  # the URDF lists them in SPEC order
    assert model.nq == model.nv == 20
    assert model.frames[model.getFrameId('pelvis')].parentJoint == 0  # root, fixed
    root = ET.parse(SOURCE_URDF).getroot()
    children = {j.find('child').get('link') for j in root.findall('joint')}  # type: ignore[union-attr]
    assert [
        link.get('name') for link in root.findall('link') if link.get('name') not in children
    ] == ['pelvis']
    for name, parent in PARENT_JOINT.items():
        got = model.names[model.parents[model.getJointId(name)]]
        assert got == (parent or 'universe'), name


def test_limits_equal_spec_table(limits: dict[str, JointLimits]) -> None:
    for name, (lower, upper, velocity) in SPEC_TABLE.items():
        limit = limits[name]
        assert limit.has_position_limits and limit.has_velocity_limits and limit.has_effort_limits
        assert limit.min_position == math.radians(lower), name
        assert limit.max_position == math.radians(upper), name
        assert limit.max_velocity == math.radians(velocity), name
        assert limit.max_effort == expected_effort(name), name


def test_pinocchio_reads_the_same_limits(model: pin.Model, limits: dict[str, JointLimits]) -> None:
    q_index, v_index = pinocchio_joint_addresses(model, list(limits))
    lower = np.array([limit.min_position for limit in limits.values()])
    upper = np.array([limit.max_position for limit in limits.values()])
    np.testing.assert_array_equal(model.lowerPositionLimit[q_index], lower)
    np.testing.assert_array_equal(model.upperPositionLimit[q_index], upper)
    speed = np.array([limit.max_velocity for limit in limits.values()])
    np.testing.assert_array_equal(model.velocityLimit[v_index], speed)


def test_zero_pose_standing_arms_down_head_level(model: pin.Model) -> None:
    frames = poses(model, {})
    for link, pose in frames.items():
        np.testing.assert_allclose(pose.rotation, np.eye(3), atol=1e-15, err_msg=link)
    for side, y in (('L', 0.2), ('R', -0.2)):
        shoulder = frames[f'{side}_upper_arm'].translation
        np.testing.assert_allclose(shoulder, [0.0, y, 0.55], atol=1e-12)
        elbow = frames[f'{side}_forearm'].translation
        wrist = frames[f'{side}_hand'].translation
        np.testing.assert_allclose(elbow - shoulder, [0, 0, -UPPER_ARM], atol=1e-12)
        np.testing.assert_allclose(wrist - elbow, [0, 0, -FOREARM], atol=1e-12)
    head = frames['head'].translation
    assert head[0] == head[1] == 0 and 0.05 < head[2] - 0.55 < 0.15  # neck joints above shoulders


def test_palms_face_the_body_thumbs_forward() -> None:
    """The hand box is thin along y (the palm normal) and wide along x (thumb forward)."""
    root = ET.parse(SOURCE_URDF).getroot()
    for side in 'LR':
        link = root.find(f"link[@name='{side}_hand']")
        assert link is not None
        size = [float(v) for v in link.find('collision/geometry/box').get('size').split()]  # type: ignore[union-attr]
        assert size[1] < size[0] and size[1] < size[2]


@pytest.mark.parametrize('side,outward', [('L', 1.0), ('R', -1.0)])
def test_arm_signs(model: pin.Model, side: str, outward: float) -> None:
    zero = poses(model, {})
    rest = zero[f'{side}_hand'].translation

    def hand(**angles: float) -> np.ndarray:
        return poses(model, {f'{side}_{k}': v for k, v in angles.items()})[
            f'{side}_hand'
        ].translation

    flexed = hand(SFE=0.5)
    assert flexed[0] > 0.2 and abs(flexed[1] - rest[1]) < 1e-12  # forward, in the sagittal plane
    abducted = hand(SAA=0.5)
    assert outward * (abducted[1] - rest[1]) > 0.2 and abs(abducted[0]) < 1e-12  # sideways out
    bent = hand(EB=0.5)
    assert bent[0] > 0.1 and bent[2] > rest[2]  # forearm forward and up
    np.testing.assert_allclose(hand(SFE=math.pi / 2)[2], zero[f'{side}_upper_arm'].translation[2])
    # humeral rotation, elbow at 90°: positive is internal, the hand swings towards the body
    internal = hand(EB=math.pi / 2, HR=0.5)
    assert outward * (internal[1] - rest[1]) < -0.1
    # wrist: flexion moves the hand to the palm side, abduction (radial) to the thumb (+x)
    tip = np.array([0.0, 0.0, -0.08])

    def hand_tip(**angles: float) -> np.ndarray:
        pose = poses(model, {f'{side}_{k}': v for k, v in angles.items()})[f'{side}_hand']
        return np.asarray(pose.act(tip))

    palm_normal = np.array([0.0, -outward, 0.0])  # the left palm faces -y, the right +y
    assert hand_tip(WFE=0.5) @ palm_normal > rest @ palm_normal + 0.02
    assert hand_tip(WAA=0.3)[0] > 0.015
    # wrist rotation: positive is pronation, the palm turns to face backwards (-x)
    pronated = poses(model, {f'{side}_WR': math.pi / 2})[f'{side}_hand'].rotation @ palm_normal
    np.testing.assert_allclose(pronated, [-1.0, 0.0, 0.0], atol=1e-12)


def test_trunk_and_neck_signs(model: pin.Model) -> None:
    def frame(link: str, **angles: float) -> pin.SE3:
        return poses(model, dict(angles))[link]

    assert frame('head', B_TFE=0.3).translation[0] > 0.1  # flexion leans forward
    assert frame('head', B_TAA=0.2).translation[1] < -0.05  # ab/adduction leans right
    assert frame('thorax', B_TR=0.3).rotation[1, 0] > 0.2  # rotation turns the chest left
    assert frame('head', B_HN=0.3).rotation[2, 0] < -0.2  # nod: the face (x) tips down
    assert frame('head', B_HT=0.3).rotation[1, 2] < -0.2  # tilt: the crown (z) to the right
    assert frame('head', B_HR=0.3).rotation[1, 0] > 0.2  # rotation: looks left


def test_right_arm_mirrors_the_left(model: pin.Model) -> None:
    """Same angles on both arms → the right arm is the left one mirrored through x-z."""
    mirror = np.diag([1.0, -1.0, 1.0])
    rng = np.random.default_rng(3)
    limits = load_limits(SOURCE_URDF)
    arm = ['SFE', 'SAA', 'HR', 'EB', 'WR', 'WFE', 'WAA']
    for _ in range(20):
        angles = {
            j: rng.uniform(limits[f'L_{j}'].min_position, limits[f'L_{j}'].max_position)
            for j in arm
        }
        frames = poses(model, {f'{s}_{j}': v for s in 'LR' for j, v in angles.items()})
        for link in ('upper_arm', 'forearm', 'hand'):
            left, right = frames[f'L_{link}'], frames[f'R_{link}']
            np.testing.assert_allclose(right.translation, mirror @ left.translation, atol=1e-12)
            np.testing.assert_allclose(right.rotation, mirror @ left.rotation @ mirror, atol=1e-12)


def test_singular_sets_lose_a_dof_where_the_config_says(
    model: pin.Model, config: RobotConfig
) -> None:
    """Shoulders (SPEC §2.1): SFE and HR axes parallel at SAA = ±90°, not at 0; likewise the
    other 3-DOF joints of the YAML, at random values of the other angles."""
    assert config.singularities['shoulders'].singular_joints() == {
        'left': 'L_SAA',
        'right': 'R_SAA',
    }
    rng = np.random.default_rng(4)
    for group in config.singularities.values():
        for chain in group.chains.values():
            outer = [name for i, name in enumerate(chain) if i != group.singular_index]
            for value in (*group.singular_at, 0.0):
                for _ in range(5):
                    angles = {name: rng.uniform(-0.5, 0.5) for name in chain}
                    angles[chain[group.singular_index]] = value
                    axes = world_axes(model, angles)
                    cross = np.linalg.norm(np.cross(axes[outer[0]], axes[outer[1]]))
                    if value == 0.0:
                        assert cross > 0.5, (chain, value)
                    else:
                        assert cross < 1e-12, (chain, value)


def test_gimbal_lock_is_inside_the_shoulder_range(
    limits: dict[str, JointLimits],
) -> None:
    for side in 'LR':
        assert limits[f'{side}_SAA'].contains(math.pi / 2)


def test_segment_lengths_between_joint_origins(model: pin.Model) -> None:
    data = model.createData()
    rng = np.random.default_rng(5)
    for _ in range(10):
        q = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit)
        pin.forwardKinematics(model, data, q)
        for side in 'LR':
            origin = {
                j: data.oMi[model.getJointId(f'{side}_{j}')].translation
                for j in ('SFE', 'SAA', 'HR', 'EB', 'WR')
            }
            np.testing.assert_allclose(
                np.linalg.norm(origin['EB'] - origin['HR']), UPPER_ARM, atol=1e-12
            )
            np.testing.assert_allclose(
                np.linalg.norm(origin['WR'] - origin['EB']), FOREARM, atol=1e-12
            )
            np.testing.assert_allclose(
                origin['SFE'], origin['HR'], atol=1e-12
            )  # one shoulder point


def test_masses(model: pin.Model) -> None:
    """≈ 80 kg in all; the fixed pelvis link stands for pelvis and legs."""
    root = ET.parse(SOURCE_URDF).getroot()
    masses = {
        link.get('name'): float(link.find('inertial/mass').get('value'))  # type: ignore[union-attr]
        for link in root.findall('link')
    }
    assert len(masses) == 21 and all(m > 0 for m in masses.values())
    assert abs(sum(masses.values()) - 80.0) <= 5.0
    moving = sum(model.inertias[j].mass for j in range(1, model.njoints))
    assert moving == pytest.approx(sum(masses.values()) - masses['pelvis'])
    assert 40.0 <= moving <= 50.0
    for j in range(1, model.njoints):  # physical inertias: positive, triangle inequality
        moments = np.linalg.eigvalsh(model.inertias[j].inertia)
        assert moments.min() > 0 and 2 * moments.max() <= moments.sum() + 1e-12


def test_joint_dynamics_are_plausible() -> None:
    dynamics = load_dynamics(SOURCE_URDF)
    assert list(dynamics) == list(SPEC_TABLE)
    for name, joint in dynamics.items():
        assert 0 < joint.damping <= 10 and 0 < joint.friction <= 5, name


def test_the_generator_reproduces_the_urdf() -> None:
    """The URDF is the source; the script that wrote it must not have drifted from it."""
    spec = importlib.util.spec_from_file_location(
        'make_db_urdf', PACKAGE_ROOT / 'scripts' / 'make_db_urdf.py'
    )
    assert spec is not None and spec.loader is not None
    generator = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = generator  # dataclasses look their module up
    try:
        spec.loader.exec_module(generator)
        assert generator.make_urdf() == SOURCE_URDF.read_text(), 'run scripts/make_db_urdf.py'
    finally:
        del sys.modules[spec.name]
