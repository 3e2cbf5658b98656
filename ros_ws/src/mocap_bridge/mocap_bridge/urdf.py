"""The performer's skeleton as a URDF, so any ROS tool can draw the performer.

Each segment becomes a link named after it. Its channels become a chain of joints named
``<segment>_<channel>`` (``rx`` → a revolute joint about x, ``tx`` → a prismatic joint along x),
in the channel order, joined by massless links ``<segment>__<channel>``; the first joint of the
chain carries the segment's rest offset and rotation. A segment without channels hangs from
its parent by a fixed joint ``<segment>_fixed``. The tree starts at the link ``world`` (z up),
with a fixed joint to ``source_world`` holding the source's axis convention.

With ``human/joint_states`` carrying the channel values (:attr:`Skeleton.channel_names`), the
link poses of this URDF equal :func:`mocap_bridge.motion.forward_kinematics` (a test checks it
with Pinocchio). The performer has no joint limits: revolute and prismatic joints get limits
wide enough never to bind (``±HUMAN_ANGLE_LIMIT`` rad, ``±HUMAN_TRAVEL_LIMIT`` m).
"""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET

import numpy as np
from scipy.spatial.transform import Rotation

from .motion import FloatArray, Skeleton

HUMAN_ANGLE_LIMIT = 100.0
HUMAN_TRAVEL_LIMIT = 1000.0
BONE_RADIUS = 0.015


def _fmt(values: FloatArray) -> str:
    return ' '.join(f'{v:.17g}' for v in values)


def _origin(parent: ET.Element, xyz: FloatArray, quat: FloatArray) -> None:
    with warnings.catch_warnings():  # at ±90° pitch scipy picks yaw = 0: still exact
        warnings.simplefilter('ignore', UserWarning)
        rpy = Rotation.from_quat(quat).as_euler('xyz')  # URDF rpy: fixed-axis roll, pitch, yaw
    ET.SubElement(parent, 'origin', xyz=_fmt(xyz), rpy=_fmt(rpy))


def _bone_visual(link: ET.Element, tip: FloatArray) -> None:
    length = float(np.linalg.norm(tip))
    if length < 1e-6:
        return
    align, _ = Rotation.align_vectors([tip / length], [[0.0, 0.0, 1.0]])
    visual = ET.SubElement(link, 'visual')
    _origin(visual, tip / 2.0, align.as_quat())
    geometry = ET.SubElement(visual, 'geometry')
    ET.SubElement(geometry, 'cylinder', radius=f'{BONE_RADIUS}', length=f'{length:.6g}')


def skeleton_to_urdf(skeleton: Skeleton, name: str = 'performer') -> str:
    """Build the URDF text of a skeleton.

    Args:
        skeleton: the segment tree (offsets in metres).
        name: the URDF robot name.

    Returns:
        The URDF document as a string.
    """
    robot = ET.Element('robot', name=name)
    ET.SubElement(robot, 'link', name='world')
    ET.SubElement(robot, 'link', name='source_world')
    fixed = ET.SubElement(robot, 'joint', name='source_world_fixed', type='fixed')
    _origin(fixed, np.zeros(3), skeleton.world_rotation)
    ET.SubElement(fixed, 'parent', link='world')
    ET.SubElement(fixed, 'child', link='source_world')

    identity = np.array([0.0, 0.0, 0.0, 1.0])
    for j, segment in enumerate(skeleton.names):
        parent_index = skeleton.parents[j]
        parent = 'source_world' if parent_index < 0 else skeleton.names[parent_index]
        chans = skeleton.channels[j]
        steps = [(f'{segment}_{c}', c) for c in chans] or [(f'{segment}_fixed', '')]
        for k, (joint_name, kind) in enumerate(steps):
            child = segment if k == len(steps) - 1 else f'{segment}__{kind}'
            if child != segment:
                ET.SubElement(robot, 'link', name=child)
            if not kind:
                joint_type = 'fixed'
            else:
                joint_type = 'prismatic' if kind.startswith('t') else 'revolute'
            joint = ET.SubElement(robot, 'joint', name=joint_name, type=joint_type)
            if k == 0:
                _origin(joint, skeleton.offsets[j], skeleton.rest_rotations[j])
            else:
                _origin(joint, np.zeros(3), identity)
            ET.SubElement(joint, 'parent', link=parent)
            ET.SubElement(joint, 'child', link=child)
            if kind:
                axis = {'x': '1 0 0', 'y': '0 1 0', 'z': '0 0 1'}[kind[1]]
                ET.SubElement(joint, 'axis', xyz=axis)
                bound = HUMAN_TRAVEL_LIMIT if joint_type == 'prismatic' else HUMAN_ANGLE_LIMIT
                ET.SubElement(
                    joint, 'limit', lower=f'{-bound}', upper=f'{bound}', effort='0', velocity='0'
                )
            parent = child
        link = ET.SubElement(robot, 'link', name=segment)
        _bone_visual(link, skeleton.ends[j])
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding='unicode') + '\n'
