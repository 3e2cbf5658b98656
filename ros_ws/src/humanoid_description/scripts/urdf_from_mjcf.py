#!/usr/bin/env python3
"""Write a robot's URDF from its MuJoCo model (MJCF), by a recipe: ``urdf/<robot>.recipe.yaml``.

A robot that ships as MJCF (MuJoCo Menagerie's, from a pinned PyPI wheel) needs a URDF as well:
it is the ROS ``robot_description`` other software draws, and the file the graph's kinematics
(Pinocchio) and limits read. This writes it from the compiled MJCF, so that the two models are
the same rigid-body system (``test_mjcf_robots.py`` checks forward kinematics and the mass
matrix of the URDF in Pinocchio against MuJoCo's of the MJCF):

* every body is a link with its inertial (mass, centre of mass, principal inertia in the
  ``iquat`` frame);
* a body whose hinge is in the recipe's ``joints`` is a revolute joint: axis, range, effort
  (the joint's ``actuatorfrcrange``, else the control range of the motor that drives it, times
  its gear), the recipe's velocity, damping and friction (``frictionloss``);
  every other body hangs on a fixed joint (the root's free joint and the legs: pelvis fixed,
  legs held at their zero);
* the mesh geoms of the visual group are ``<visual>`` meshes under ``package://`` + the
  recipe's ``meshes`` prefix.

Rotor inertia (MJCF ``armature``) has no URDF field; the robot YAML carries it
(``armature``), read from the same MJCF by the test. Run, after editing a recipe or updating the
wheel::

    source scripts/env.sh && python ros_ws/src/humanoid_description/scripts/urdf_from_mjcf.py g1

and commit the URDF with its recipe.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import warnings
from pathlib import Path

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from humanoid_description.errors import DescriptionError
from humanoid_description.files import python_package_file
from puppet_graph.files import read_yaml

HERE = Path(__file__).resolve().parents[1]


def _num(x: float) -> str:
    text = f'{float(x):.9g}'
    return '0' if text in ('-0', '0') else text


def _vec(values: np.ndarray) -> str:
    return ' '.join(_num(v) for v in values)


def _rpy(quat_wxyz: np.ndarray) -> str:
    """URDF's fixed-axis roll-pitch-yaw; at pitch ±90° (an inertia frame) scipy's choice of
    roll = 0 is one of the equal answers, so its warning is silenced."""
    w, x, y, z = quat_wxyz
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', UserWarning)
        return _vec(Rotation.from_quat([x, y, z, w]).as_euler('xyz'))


def _origin(pos: np.ndarray, quat: np.ndarray) -> str:
    return f'<origin xyz="{_vec(pos)}" rpy="{_rpy(quat)}"/>'


def _effort(model: mujoco.MjModel, j: int, mjcf: Path) -> float:
    """The joint's torque limit [N·m]: its ``actuatorfrcrange``, else its one motor's
    ``ctrlrange`` times the gear (the H1's MJCF states efforts on the motors)."""
    if model.jnt_actfrclimited[j]:
        return float(model.jnt_actfrcrange[j][1])
    joint_type = int(mujoco.mjtTrn.mjTRN_JOINT)
    motors = [
        a
        for a in range(model.nu)
        if model.actuator_trntype[a] == joint_type and model.actuator_trnid[a][0] == j
    ]
    if len(motors) != 1 or not model.actuator_ctrllimited[motors[0]]:
        raise SystemExit(
            f'{mjcf}: joint {model.joint(j).name}: no actuatorfrcrange, and not one motor with '
            f'a ctrlrange ({len(motors)} actuators)'
        )
    a = motors[0]
    return float(max(abs(model.actuator_ctrlrange[a])) * abs(model.actuator_gear[a][0]))


def make_urdf(robot: str) -> str:
    recipe_path = HERE / 'urdf' / f'{robot}.recipe.yaml'
    recipe = read_yaml(recipe_path, DescriptionError)
    mjcf = python_package_file(recipe['mjcf'])
    spec = mujoco.MjSpec.from_file(str(mjcf))
    model = spec.compile()
    movable = re.compile(recipe['joints'])
    velocity = {re.compile(k): float(v) for k, v in recipe['velocity'].items()}
    visual_group = int(recipe.get('visual_group', 2))
    meshes = {m.name: m for m in spec.meshes}
    lines = [
        '<?xml version="1.0"?>',
        '<!--',
        f'  {recipe["title"]}.',
        f'  Written by scripts/urdf_from_mjcf.py from urdf/{robot}.recipe.yaml: do not edit,',
        "  rerun it. The rigid-body model is the MJCF's:",
        f'    {recipe["mjcf"]}',
        f'  ({recipe["licence"]}).',
        '  Revolute: the joints the recipe names (`joints`); every other joint of the MJCF is',
        '  fixed at its zero (the root link is fixed: MuJoCo and Pinocchio make it the world).',
        '  Velocity limits (not in the MJCF), rad/s:',
    ]
    lines += [f'    {line}' for line in recipe['velocity_source'].strip().splitlines()]
    lines += ['-->', f'<robot name="{recipe["name"]}">']
    hinge_type = int(mujoco.mjtJoint.mjJNT_HINGE)
    for b in range(1, model.nbody):
        body = spec.body(model.body(b).name)
        name = model.body(b).name
        lines.append(f'  <link name="{name}">')
        if model.body_mass[b] > 0:
            inertia = model.body_inertia[b]
            lines += [
                '    <inertial>',
                f'      {_origin(model.body_ipos[b], model.body_iquat[b])}',
                f'      <mass value="{_num(model.body_mass[b])}"/>',
                f'      <inertia ixx="{_num(inertia[0])}" ixy="0" ixz="0" '
                f'iyy="{_num(inertia[1])}" iyz="0" izz="{_num(inertia[2])}"/>',
                '    </inertial>',
            ]
        for geom in body.geoms:
            if geom.type != mujoco.mjtGeom.mjGEOM_MESH or geom.group != visual_group:
                continue
            mesh = meshes[geom.meshname]
            file = Path(mesh.file).name
            scale = '' if np.allclose(mesh.scale, 1.0) else f' scale="{_vec(mesh.scale)}"'
            lines += [
                '    <visual>',
                f'      {_origin(geom.pos, geom.quat)}',
                f'      <geometry><mesh filename="package://{recipe["meshes"]}/{file}"{scale}/>'
                '</geometry>',
                '    </visual>',
            ]
        lines.append('  </link>')
        parent = model.body(int(model.body_parentid[b])).name
        if model.body_parentid[b] == 0:
            continue  # the root link
        joints = [
            j
            for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b])
            if movable.fullmatch(model.joint(j).name)
        ]
        origin = _origin(model.body_pos[b], model.body_quat[b])
        if not joints:
            lines += [
                f'  <joint name="{name}_fixed" type="fixed">',
                f'    {origin}',
                f'    <parent link="{parent}"/>',
                f'    <child link="{name}"/>',
                '  </joint>',
            ]
            continue
        (j,) = joints
        joint = model.joint(j)
        if model.jnt_type[j] != hinge_type or np.any(model.jnt_pos[j] != 0):
            raise SystemExit(f'{mjcf}: joint {joint.name}: expected a hinge at its body origin')
        speeds = [v for pattern, v in velocity.items() if pattern.fullmatch(joint.name)]
        if len(speeds) != 1:
            raise SystemExit(f'{recipe_path}: velocity: {len(speeds)} entries match {joint.name}')
        effort = _effort(model, j, mjcf)
        dof = int(model.jnt_dofadr[j])
        lower, upper = model.jnt_range[j]
        lines += [
            f'  <joint name="{joint.name}" type="revolute">',
            f'    {origin}',
            f'    <parent link="{parent}"/>',
            f'    <child link="{name}"/>',
            f'    <axis xyz="{_vec(model.jnt_axis[j])}"/>',
            f'    <limit lower="{_num(lower)}" upper="{_num(upper)}" effort="{_num(effort)}" '
            f'velocity="{_num(speeds[0])}"/>',
            f'    <dynamics damping="{_num(model.dof_damping[dof])}" '
            f'friction="{_num(model.dof_frictionloss[dof])}"/>',
            '  </joint>',
        ]
    lines.append('</robot>')
    return '\n'.join(lines) + '\n'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('robot', help='the recipe urdf/ROBOT.recipe.yaml; writes urdf/ROBOT.urdf')
    parser.add_argument('--check', action='store_true', help='exit 1 if the file differs')
    args = parser.parse_args(argv)
    text = make_urdf(args.robot)
    out = HERE / 'urdf' / f'{args.robot}.urdf'
    if args.check:
        same = out.is_file() and out.read_text(encoding='utf-8') == text
        print(f'{out}: {"up to date" if same else "differs from its recipe"}')
        return 0 if same else 1
    out.write_text(text, encoding='utf-8')
    print(f'wrote {out} ({math.ceil(len(text) / 1024)} KiB)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
