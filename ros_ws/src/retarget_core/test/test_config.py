"""The skeleton maps and the robot map: the shipped files load; bad content names its key."""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from retarget_paths import ROBOT_MAP, SKELETON_MAPS

from retarget_core.config import choose_skeleton_map, load_skeleton_map, skeleton_map_from_dict
from retarget_core.errors import RetargetConfigError
from retarget_core.options import RetargetOptions
from retarget_core.robot import RobotKinematics
from retarget_core.robot_map import load_robot_map, robot_map_from_dict

FAMILIES = ('asf_cmu_hdm05', 'bvh_bandai', 'bvh_cmu', 'c3d_segments')


def _load(path: Path) -> dict[str, Any]:
    data = yaml.safe_load(path.read_text())
    assert isinstance(data, dict)
    return data


def test_shipped_maps_load() -> None:
    names = sorted(p.stem for p in SKELETON_MAPS.glob('*.yaml'))
    assert names == sorted(FAMILIES)
    for family in FAMILIES:
        smap = load_skeleton_map(SKELETON_MAPS / f'{family}.yaml')
        assert smap.family == family
        assert smap.triangle.role == 'thorax'
    rmap = load_robot_map(ROBOT_MAP)
    assert rmap.name == 'sarcos_db'
    assert len(rmap.joints) == 20
    assert rmap.reference_poses['t_pose'] == {'L_SAA': math.pi / 2, 'R_SAA': math.pi / 2}


@pytest.mark.parametrize(
    ('fmt', 'segments', 'family'),
    [
        ('amc', ['root', 'lowerback', 'head', 'lhumerus', 'rhumerus', 'lradius', 'rradius',
                 'lwrist', 'rwrist', 'lhand', 'rhand'], 'asf_cmu_hdm05'),
        ('c3d', ['pelvis', 'thorax', 'head', 'l_upperarm', 'l_forearm', 'l_hand', 'r_upperarm',
                 'r_forearm', 'r_hand'], 'c3d_segments'),
        ('bvh', ['Hips', 'LowerBack', 'Head', 'LeftArm', 'LeftForeArm', 'LeftHand',
                 'LeftFingerBase', 'RightArm', 'RightForeArm', 'RightHand', 'RightFingerBase'],
         'bvh_cmu'),
        ('bvh', ['joint_Root', 'Hips', 'Spine', 'Chest', 'Neck', 'Head', 'Shoulder_L',
                 'UpperArm_L', 'LowerArm_L', 'Hand_L', 'Shoulder_R', 'UpperArm_R', 'LowerArm_R',
                 'Hand_R'], 'bvh_bandai'),
    ],
)  # fmt: skip
def test_map_chosen_by_format_and_segments(fmt: str, segments: list[str], family: str) -> None:
    assert choose_skeleton_map(fmt, segments).family == family


def test_no_map_fits() -> None:
    with pytest.raises(RetargetConfigError, match='no skeleton map fits a bvh skeleton'):
        choose_skeleton_map('bvh', ['Hips', 'Spine'])


DELETE = object()


def _edited(path: Path, key: str, value: object) -> dict[str, Any]:
    """The YAML document at ``path`` with the dotted ``key`` set to ``value`` (or deleted)."""
    data = copy.deepcopy(_load(path))
    *parents, last = key.split('.')
    node = data
    for part in parents:
        node = node[part]
    if value is DELETE:
        del node[last]
    else:
        node[last] = value
    return data


@pytest.mark.parametrize(
    ('key', 'value', 'expected'),
    [
        ('colour', 'red', 'm.yaml: colour: unknown key'),
        ('triangle.hip', 'root', 'm.yaml: triangle.hip: unknown key'),
        ('pelvis', DELETE, 'm.yaml: pelvis: missing'),
        ('triangle.waist', DELETE, 'm.yaml: triangle.waist: missing'),
        ('reference.robot', DELETE, 'm.yaml: reference.robot: missing'),
        ('reference.human', 't_pose', 'm.yaml: reference.human: expected one of'),
        ('reference.axes', {'root': {'x': [1, 0, 0]}}, 'reference.axes: required when'),
        ('bones.left_upper_arm', ['lhumerus'], 'bones.left_upper_arm: expected 2 names'),
        ('links.head', 3, 'm.yaml: links.head: expected a non-empty name'),
        ('links.thorax', 'thorax', 'links.thorax: this role is already driven'),
        ('formats', ['fbx'], "formats: unknown format 'fbx'"),
        ('reference.robot', {'L_SAA': 'ninety'}, 'reference.robot.L_SAA: expected a number'),
    ],
)
def test_bad_skeleton_map_names_the_key(key: str, value: object, expected: str) -> None:
    data = _edited(SKELETON_MAPS / 'asf_cmu_hdm05.yaml', key, value)
    with pytest.raises(RetargetConfigError) as err:
        skeleton_map_from_dict(data, 'm.yaml')
    assert expected in str(err.value)


def test_axes_must_be_two_orthogonal_axes() -> None:
    data = _load(SKELETON_MAPS / 'bvh_bandai.yaml')
    data['reference']['axes']['Hips'] = {'x': [0, 0, 1], 'y': [0, 0.5, 1]}
    with pytest.raises(
        RetargetConfigError, match='reference.axes.Hips: the two axes must be orth'
    ):
        skeleton_map_from_dict(data, 'b.yaml')
    data['reference']['axes']['Hips'] = {'x': [0, 0, 1]}
    with pytest.raises(RetargetConfigError, match=r'reference.axes.Hips: expected two of x, y, z'):
        skeleton_map_from_dict(data, 'b.yaml')


def test_missing_segment_names_the_key() -> None:
    smap = load_skeleton_map(SKELETON_MAPS / 'asf_cmu_hdm05.yaml')
    have = [s for s in smap.segments if s != 'lradius']
    with pytest.raises(RetargetConfigError, match=r"links.left_forearm: segment 'lradius' is not"):
        smap.check_segments(have)


def test_yaml_syntax_error_gives_the_line(tmp_path: Path) -> None:
    path = tmp_path / 'broken.yaml'
    path.write_text('pelvis: root\nlinks: [head\n')
    with pytest.raises(RetargetConfigError, match=r'broken.yaml:\d+: not valid YAML'):
        load_skeleton_map(path)
    with pytest.raises(RetargetConfigError, match='no such file'):
        load_skeleton_map(tmp_path / 'absent.yaml')


@pytest.mark.parametrize(
    ('key', 'value', 'expected'),
    [
        ('wheels', 2, 'r.yaml: wheels: unknown key'),
        ('links.pelvis', DELETE, 'r.yaml: links.pelvis: missing'),
        ('groups.neck.joints', ['B_HN', 'B_HT', 'B_HR', 'L_EB'], 'expected 1 or 2 or 3 names'),
        ('groups.neck.singular_joint', 'B_HN', 'singular_joint: expected the second joint B_HT'),
        ('groups.neck.fit', 'rotation', 'groups.neck.fit: only a hinge (one joint) has one'),
        (
            'groups.left_elbow.fit',
            'nearest',
            'left_elbow.fit: expected one of bone_direction, rot',
        ),
        ('groups.left_elbow.bone', [0, 0, 0], 'groups.left_elbow.bone: expected a non-zero'),
        ('groups.neck.child', 'tail', "groups.neck.child: role 'tail' is not in links"),
        ('groups.neck.parent', 'head', "groups.neck.parent: role 'head' is not the child"),
        ('groups.left_elbow.singular_joint', 'L_EB', 'groups.left_elbow: a hinge has no'),
        ('groups.left_elbow.joints', ['L_SFE'], 'groups.left_elbow.joints: L_SFE is already'),
        ('reference_poses.t_pose.L_KNEE', 10, 'reference_poses.t_pose.L_KNEE: not a joint'),
        ('arms.left', ['left_upper_arm'], 'arms.left: expected at least two roles'),
    ],
)
def test_bad_robot_map_names_the_key(key: str, value: object, expected: str) -> None:
    with pytest.raises(RetargetConfigError) as err:
        robot_map_from_dict(_edited(ROBOT_MAP, key, value), 'r.yaml')
    assert expected in str(err.value)


def test_robot_map_checked_against_the_urdf(robot: RobotKinematics) -> None:
    data = _load(ROBOT_MAP)
    data['groups']['neck'].update(joints=['B_HT', 'B_HN', 'B_HR'], singular_joint='B_HN')
    with pytest.raises(
        RetargetConfigError, match='groups.neck: the joints are not a serial chain'
    ):
        RobotKinematics(robot_map_from_dict(data, 'r.yaml'), robot.urdf_path)
    data = _load(ROBOT_MAP)
    data['links']['head'] = 'helmet'
    with pytest.raises(RetargetConfigError, match="links.head: the URDF has no link 'helmet'"):
        RobotKinematics(robot_map_from_dict(data, 'r.yaml'), robot.urdf_path)
    data = _load(ROBOT_MAP)
    del data['groups']['neck']
    data['links'].pop('head')
    with pytest.raises(RetargetConfigError, match='joint B_HN is in no group'):
        RobotKinematics(robot_map_from_dict(data, 'r.yaml'), robot.urdf_path)


def test_options_validated() -> None:
    with pytest.raises(RetargetConfigError, match='singular_threshold'):
        RetargetOptions(singular_threshold=1.0)
    with pytest.raises(RetargetConfigError, match='singular_middle'):
        RetargetOptions(singular_middle='guess')
