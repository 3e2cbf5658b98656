"""Loading and validating the URDF limits and the YAML configuration; file look-up."""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest
import yaml
from ament_index_python import packages as ament_packages

from humanoid_description.errors import DescriptionError
from humanoid_description.files import config_path, description_path
from humanoid_description.limits import load_limits
from humanoid_description.robot_yaml import JointGains, RobotConfig, load_robot_config
from humanoid_description.urdf import JointLimits

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
SOURCE_URDF = PACKAGE_ROOT / 'urdf' / 'db.urdf'
SOURCE_CONFIG = PACKAGE_ROOT / 'config' / 'db_robot.yaml'


def yaml_data() -> dict[str, Any]:
    data = yaml.safe_load(SOURCE_CONFIG.read_text())
    assert isinstance(data, dict)
    return data


def write(tmp_path: Path, data: object) -> Path:
    path = tmp_path / 'robot.yaml'
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_the_package_config_loads(config: RobotConfig) -> None:
    assert config.timestep == 0.001
    assert 0.02 <= config.actuator_lag <= 0.04
    assert config.assessment_joints == (
        'L_SFE', 'L_SAA', 'L_HR', 'L_EB', 'R_SFE', 'R_SAA', 'R_HR', 'R_EB',
    )  # fmt: skip
    assert list(config.joint_names) == list(load_limits(SOURCE_URDF))
    shoulders = config.singularities['shoulders']
    assert shoulders.chains['left'] == ('L_SFE', 'L_SAA', 'L_HR')
    assert shoulders.chains['right'] == ('R_SFE', 'R_SAA', 'R_HR')
    assert shoulders.singular_index == 1
    assert sorted(shoulders.singular_at) == [-math.pi / 2, math.pi / 2]
    assert config.k_s('L_EB') == 0.2 and config.group_of('R_WFE') == 'wrist'
    kp, kv = config.gain_vectors(['R_EB', 'B_TR'])
    assert list(kp) == [config.gains['R_EB'].kp, config.gains['B_TR'].kp]
    assert list(kv) == [config.gains['R_EB'].kv, config.gains['B_TR'].kv]
    with pytest.raises(TypeError):
        config.gains['L_EB'] = config.gains['R_EB']  # type: ignore[index]
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.timestep = 0.002  # type: ignore[misc]


@pytest.mark.parametrize(
    'edit, key',
    [
        (lambda d: d.update(timestep_s=0.001), 'timestep_s'),  # unknown top-level key
        (lambda d: d.pop('actuator_lag'), 'actuator_lag'),  # missing key
        (lambda d: d['gains'].pop('L_EB'), 'gains.L_EB'),  # a joint without gains
        (lambda d: d['gains']['L_EB'].update(kp=-1.0), 'gains.L_EB.kp'),  # negative kp
        (lambda d: d['gains']['L_EB'].update(kp='stiff'), 'gains.L_EB.kp'),  # wrong type
        (lambda d: d['gains']['L_EB'].update(kp=True), 'gains.L_EB.kp'),  # a bool is no number
        (lambda d: d['gains']['L_EB'].update(kd=1.0), 'gains.L_EB.kd'),  # unknown key
        (lambda d: d['gains']['L_EB'].pop('kv'), 'gains.L_EB.kv'),  # missing gain
        (lambda d: d['gains']['L_EB'].update(kv=float('nan')), 'gains.L_EB.kv'),
        (lambda d: d['gains'].update(L_ELBOW={'kp': 1.0, 'kv': 1.0}), 'gains.L_ELBOW'),
        (lambda d: d.update(gains=[1, 2]), 'gains'),
        (lambda d: d.update(timestep=0.0), 'timestep'),
        (lambda d: d.update(actuator_lag=-0.01), 'actuator_lag'),
        (lambda d: d.update(assessment_joints=['L_SFE', 'L_ELBOW']), 'assessment_joints'),
        (lambda d: d.update(assessment_joints='L_SFE'), 'assessment_joints'),
        (
            lambda d: d['singularities']['shoulders'].update(left=['L_SFE', 'L_SAA']),
            'singularities.shoulders.left',
        ),
        (
            lambda d: d['singularities']['shoulders'].update(singular_index=3),
            'singularities.shoulders.singular_index',
        ),
        (
            lambda d: d['singularities']['shoulders'].update(top=['L_SFE']),
            'singularities.shoulders.top',
        ),
        (
            lambda d: d['singularities']['shoulders'].pop('singular_at'),
            'singularities.shoulders.singular_at',
        ),
        (lambda d: d['joint_groups']['wrist'].remove('R_WAA'), 'joint_groups'),
        (lambda d: d['joint_groups']['elbow'].append('L_SFE'), 'joint_groups.elbow'),
        (lambda d: d['velocity_filter_k_s'].pop('elbow'), 'velocity_filter_k_s.elbow'),
        (lambda d: d['velocity_filter_k_s'].update(elbow=0.9), 'velocity_filter_k_s.elbow'),
        (lambda d: d['velocity_filter_k_s'].update(knee=0.2), 'velocity_filter_k_s.knee'),
    ],
)
def test_config_errors_name_the_key(tmp_path: Path, edit: Any, key: str) -> None:
    data = yaml_data()
    edit(data)
    path = write(tmp_path, data)
    with pytest.raises(DescriptionError) as caught:
        load_robot_config(path, SOURCE_URDF)
    message = str(caught.value)
    assert message.startswith(f'{path}: ') and key in message, message


def test_config_file_errors(tmp_path: Path) -> None:
    with pytest.raises(DescriptionError, match='no such file'):
        load_robot_config(tmp_path / 'absent.yaml', SOURCE_URDF)
    broken = tmp_path / 'broken.yaml'
    broken.write_text('timestep: 0.001\ngains: {L_EB: [\n')
    with pytest.raises(DescriptionError, match=r'broken\.yaml:\d+: not valid YAML'):
        load_robot_config(broken, SOURCE_URDF)
    listed = tmp_path / 'list.yaml'
    listed.write_text('- 1\n')
    with pytest.raises(DescriptionError, match='expected a mapping'):
        load_robot_config(listed, SOURCE_URDF)


def test_config_constructed_in_code_is_validated(config: RobotConfig) -> None:
    with pytest.raises(DescriptionError, match=r'gains\.X\.kp'):
        JointGains('X', 0.0, 1.0)
    with pytest.raises(DescriptionError, match='timestep'):
        dataclasses.replace(config, timestep=math.inf)
    with pytest.raises(DescriptionError, match='gains.L_EXTRA: missing'):
        config.check_joints([*config.joint_names, 'L_EXTRA'])
    with pytest.raises(DescriptionError, match='gains.L_EB: no such joint in the URDF'):
        config.check_joints([n for n in config.joint_names if n != 'L_EB'])


# --- URDF limits ----------------------------------------------------------------------------
def urdf_with_limit(tmp_path: Path, joint: str, **attributes: str) -> Path:
    root = ET.parse(SOURCE_URDF).getroot()
    limit = root.find(f"joint[@name='{joint}']/limit")
    assert limit is not None
    for key, value in attributes.items():
        limit.set(key, value)
    path = tmp_path / 'db.urdf'
    ET.ElementTree(root).write(path)
    return path


def urdf_with(tmp_path: Path, old: str, new: str) -> Path:
    text = SOURCE_URDF.read_text()
    assert old in text
    path = tmp_path / 'db.urdf'
    path.write_text(text.replace(old, new, 1))
    return path


def test_limits_in_urdf_order_and_by_name(limits: dict[str, JointLimits]) -> None:
    subset = load_limits(SOURCE_URDF, names=['R_EB', 'B_TR'])
    assert list(subset) == ['B_TR', 'R_EB']  # URDF order, whatever the order asked
    assert subset['R_EB'] == limits['R_EB']
    with pytest.raises(DescriptionError, match="'L_ELBOW'"):
        load_limits(SOURCE_URDF, names=['L_ELBOW'])


def test_inverted_limits_name_joint_and_field(tmp_path: Path) -> None:
    path = urdf_with_limit(tmp_path, 'L_EB', lower='2.5', upper='1.0')
    with pytest.raises(DescriptionError) as caught:
        load_limits(path)
    message = str(caught.value)
    assert "'L_EB'" in message and 'min_position' in message and str(path) in message


def test_nan_limit_names_joint_and_field(tmp_path: Path) -> None:
    path = urdf_with_limit(tmp_path, 'R_WFE', velocity='nan')
    with pytest.raises(DescriptionError, match=r"'R_WFE'.*max_velocity"):
        load_limits(path)


@pytest.mark.parametrize(
    'old, new, match',
    [
        ('effort="300"', 'effort="-5"', r"'B_TR'.*max_effort"),
        ('effort="300"', 'effort="strong"', r"'B_TR'.*effort"),
        ('effort="300"', '', r"'B_TR'.*'effort'"),
        ('type="revolute"', 'type="hinge"', r"'B_TR'.*type 'hinge'"),
        ('<robot name', '<robt name', r'not well-formed'),
    ],
)
def test_malformed_urdf(tmp_path: Path, old: str, new: str, match: str) -> None:
    path = urdf_with(tmp_path, old, new)
    with pytest.raises(DescriptionError, match=match):
        load_limits(path)


def test_joint_limits_validate_on_construction() -> None:
    good = dict(
        name='J',
        has_position_limits=True,
        min_position=-1.0,
        max_position=1.0,
        has_velocity_limits=True,
        max_velocity=2.0,
        has_effort_limits=True,
        max_effort=10.0,
    )
    assert JointLimits(**good).contains(0.5)  # type: ignore[arg-type]
    for field, value in [
        ('min_position', math.nan),
        ('max_position', -2.0),
        ('max_velocity', 0.0),
        ('max_velocity', math.inf),
        ('max_effort', -1.0),
        ('max_position', '1'),
    ]:
        with pytest.raises(DescriptionError) as caught:
            JointLimits(**{**good, field: value})  # type: ignore[arg-type]
        assert "joint 'J'" in str(caught.value) and field.split('_')[0] in str(caught.value)
    free = JointLimits('F', False, -math.inf, math.inf, False, math.inf, False, math.inf)
    assert free.contains(1e9)


def test_continuous_joint_has_no_position_limits(tmp_path: Path) -> None:
    path = urdf_with(
        tmp_path, '<joint name="B_HR" type="revolute">', '<joint name="B_HR" type="continuous">'
    )
    limit = load_limits(path, names=['B_HR'])['B_HR']
    assert not limit.has_position_limits and limit.min_position == -math.inf
    assert limit.has_velocity_limits and limit.max_velocity == math.radians(120)


# --- where the files are --------------------------------------------------------------------
def test_description_path_prefers_the_installed_share(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / 'urdf').mkdir()
    (tmp_path / 'urdf' / 'db.urdf').write_text('<robot name="x"/>')
    monkeypatch.setattr(ament_packages, 'get_package_share_directory', lambda _: str(tmp_path))
    assert description_path() == tmp_path / 'urdf' / 'db.urdf'
    assert config_path() == SOURCE_CONFIG  # not installed there: the source file


def test_description_path_falls_back_to_the_source_tree(monkeypatch: pytest.MonkeyPatch) -> None:
    def not_installed(package: str) -> str:
        raise LookupError(package)

    monkeypatch.setattr(ament_packages, 'get_package_share_directory', not_installed)
    assert description_path() == SOURCE_URDF
    assert config_path() == SOURCE_CONFIG
