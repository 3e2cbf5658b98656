#!/usr/bin/env python3
"""Write ``urdf/db.urdf``, the Sarcos DB upper body, from the tables below.

The URDF is the source of truth that every tool loads (ROS ``robot_description``, Pinocchio,
MuJoCo); this script only keeps it consistent when a number changes: edit a table here, run

    .venv/bin/python ros_ws/src/humanoid_description/scripts/make_db_urdf.py

and commit both files. Conventions (REP 103): x forward, y left, z up; every link frame is
parallel to the pelvis frame at the zero configuration (standing, arms hanging straight down,
palms facing the body, head level). Limits come from SPEC §4 in degrees and are converted
with ``math.radians``.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

OUTPUT = Path(__file__).resolve().parents[1] / 'urdf' / 'db.urdf'

#: Total mass of the robot [kg]; the fixed pelvis link takes what the upper body leaves.
TOTAL_MASS = 80.0

# --- geometry [m] ---------------------------------------------------------------------------
PELVIS_HEIGHT = 1.0  # pelvis origin above the floor (the URDF root is the world origin)
TRUNK_JOINT_Z = 0.10  # trunk joints above the pelvis origin
SHOULDER_Z = 0.45  # shoulder joints above the trunk joints
SHOULDER_Y = 0.20  # shoulder joints from the mid-sagittal plane
NECK_Z = 0.53  # neck joints above the trunk joints (0.08 above the shoulders)
UPPER_ARM = 0.258  # shoulder → elbow (SPEC §4, from the Sarcos CB)
FOREARM = 0.241  # elbow → wrist (SPEC §4)
HAND = 0.08  # wrist → end of the hand


@dataclass(frozen=True)
class JointRow:
    """One joint of SPEC §4's table plus what the table leaves to us."""

    name: str
    lower_deg: float
    upper_deg: float
    velocity_deg: float
    effort: float  # [N·m]
    damping: float  # [N·m·s/rad]
    friction: float  # [N·m]
    meaning: str  # what a positive angle does


# Effort limits: a hydraulic 80 kg humanoid — trunk 300, shoulder 150, elbow 100, wrist and
# neck 30 N·m. Damping and Coulomb friction: oil flow and seal friction, estimates.
TRUNK = [
    JointRow('B_TR', -30, 30, 60, 300.0, 8.0, 2.0, 'trunk rotation, turns the thorax left'),
    JointRow('B_TAA', -15, 15, 60, 300.0, 8.0, 2.0, 'trunk ab/adduction, leans right (-y)'),
    JointRow('B_TFE', -15, 30, 60, 300.0, 8.0, 2.0, 'trunk flexion, leans forward (+x)'),
]
NECK = [
    JointRow('B_HN', -30, 30, 120, 30.0, 0.3, 0.05, 'head nod, chin down (face turns to -z)'),
    JointRow('B_HT', -20, 20, 120, 30.0, 0.3, 0.05, 'head tilt, ear to the right shoulder'),
    JointRow('B_HR', -45, 45, 120, 30.0, 0.3, 0.05, 'head rotation, looks left'),
]
ARM = [  # name without the side prefix
    JointRow('SFE', -45, 100, 100, 150.0, 1.0, 0.2, 'shoulder flexion, arm forward (+x)'),
    JointRow('SAA', -10, 100, 100, 150.0, 1.0, 0.2, 'shoulder abduction, arm sideways out'),
    JointRow('HR', -60, 60, 150, 150.0, 0.5, 0.1, 'humeral rotation, internal (medial)'),
    JointRow('EB', 0, 120, 150, 100.0, 0.5, 0.1, 'elbow flexion, forearm forward/up'),
    JointRow('WR', -60, 60, 150, 30.0, 0.1, 0.02, 'wrist rotation, pronation'),
    JointRow('WFE', -45, 45, 150, 30.0, 0.1, 0.02, 'wrist flexion, hand to the palm side'),
    JointRow('WAA', -20, 20, 150, 30.0, 0.1, 0.02, 'wrist abduction (radial dev.), hand fwd'),
]

#: Joint axes in the joint frame (= parent link frame orientation) for the left arm; the
#: right arm mirrors them through the x-z plane: axis (x, y, z) → (-x, y, -z), so every
#: positive angle has the same anatomical meaning on both sides.
LEFT_ARM_AXES = {
    'SFE': (0, -1, 0),
    'SAA': (1, 0, 0),
    'HR': (0, 0, -1),
    'EB': (0, -1, 0),
    'WR': (0, 0, -1),
    'WFE': (-1, 0, 0),
    'WAA': (0, -1, 0),
}


@dataclass(frozen=True)
class Shape:
    """A primitive: ``box`` (size x y z), ``cylinder`` (radius, length along ``axis``) or
    ``sphere`` (radius), centred at ``xyz`` in the link frame."""

    kind: str
    dims: tuple[float, ...]
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: str = 'z'  # cylinders only
    collide: bool = True  # also a <collision> element


@dataclass(frozen=True)
class LinkRow:
    name: str
    mass: float  # [kg]
    com: tuple[float, float, float]  # [m] in the link frame
    inertia: tuple[float, float, float]  # principal moments about the COM [kg·m²] (x, y, z)
    shapes: tuple[Shape, ...]
    color: str
    note: str


def box_inertia(m: float, sx: float, sy: float, sz: float) -> tuple[float, float, float]:
    return (m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12, m * (sx**2 + sy**2) / 12)


def cylinder_inertia(m: float, r: float, h: float, axis: str) -> tuple[float, float, float]:
    across = m * (3 * r**2 + h**2) / 12
    along = m * r**2 / 2
    x, y, z = (along if a == axis else across for a in 'xyz')
    return (x, y, z)


def sphere_inertia(m: float, r: float) -> tuple[float, float, float]:
    i = 0.4 * m * r**2
    return (i, i, i)


def side_links(side: str) -> list[LinkRow]:
    return [
        LinkRow(
            f'{side}_shoulder_fe',
            0.8,
            (0.0, 0.0, 0.0),
            cylinder_inertia(0.8, 0.055, 0.09, 'y'),
            (Shape('cylinder', (0.055, 0.09), axis='y', collide=False),),
            'grey',
            'shoulder housing of the SFE actuator',
        ),
        LinkRow(
            f'{side}_shoulder_aa',
            0.8,
            (0.0, 0.0, 0.0),
            cylinder_inertia(0.8, 0.05, 0.10, 'x'),
            (Shape('cylinder', (0.05, 0.10), axis='x', collide=False),),
            'grey',
            'SAA actuator',
        ),
        LinkRow(
            f'{side}_upper_arm',
            2.6,
            (0.0, 0.0, -UPPER_ARM / 2),
            cylinder_inertia(2.6, 0.045, UPPER_ARM, 'z'),
            (Shape('cylinder', (0.045, UPPER_ARM - 0.06), (0.0, 0.0, -UPPER_ARM / 2)),),
            'blue',
            f'shoulder to elbow, {UPPER_ARM} m',
        ),
        LinkRow(
            f'{side}_forearm',
            1.6,
            (0.0, 0.0, -FOREARM / 2),
            cylinder_inertia(1.6, 0.04, FOREARM, 'z'),
            (Shape('cylinder', (0.04, FOREARM - 0.05), (0.0, 0.0, -FOREARM / 2)),),
            'blue',
            f'elbow to wrist, {FOREARM} m',
        ),
        LinkRow(
            f'{side}_wrist_rot',
            0.3,
            (0.0, 0.0, 0.0),
            cylinder_inertia(0.3, 0.035, 0.04, 'z'),
            (Shape('cylinder', (0.035, 0.04), collide=False),),
            'grey',
            'WR actuator at the wrist',
        ),
        LinkRow(
            f'{side}_wrist_fe',
            0.2,
            (0.0, 0.0, 0.0),
            cylinder_inertia(0.2, 0.025, 0.06, 'x'),
            (Shape('cylinder', (0.025, 0.06), axis='x', collide=False),),
            'grey',
            'WFE actuator',
        ),
        LinkRow(
            f'{side}_hand',
            0.6,
            (0.0, 0.0, -HAND / 2),
            box_inertia(0.6, 0.08, 0.03, HAND),
            # thumb forward (+x), palm facing the body (normal -y on the left, +y on the right)
            (Shape('box', (0.08, 0.03, HAND - 0.01), (0.0, 0.0, -HAND / 2 - 0.005)),),
            'skin',
            f'hand, {HAND} m, palm towards the body',
        ),
    ]


def body_links() -> list[LinkRow]:
    return [
        LinkRow(
            'trunk_rot',
            1.5,
            (0.0, 0.0, 0.0),
            cylinder_inertia(1.5, 0.08, 0.06, 'z'),
            (Shape('cylinder', (0.08, 0.06), collide=False),),
            'grey',
            'waist: B_TR actuator',
        ),
        LinkRow(
            'trunk_aa',
            1.5,
            (0.0, 0.0, 0.0),
            cylinder_inertia(1.5, 0.06, 0.14, 'x'),
            (Shape('cylinder', (0.06, 0.14), axis='x', collide=False),),
            'grey',
            'waist: B_TAA actuator',
        ),
        LinkRow(
            'thorax',
            24.0,
            (0.0, 0.0, 0.28),
            box_inertia(24.0, 0.22, 0.26, 0.50),
            (
                Shape('box', (0.22, 0.26, 0.50), (0.0, 0.0, 0.28)),
                Shape('cylinder', (0.05, 0.30), (0.0, 0.0, SHOULDER_Z), axis='y'),
            ),
            'blue',
            'chest, shoulder girdle, hydraulic valves; shoulders 0.45 m above',
        ),
        LinkRow(
            'neck_nod',
            0.3,
            (0.0, 0.0, 0.0),
            cylinder_inertia(0.3, 0.03, 0.06, 'y'),
            (Shape('cylinder', (0.03, 0.06), axis='y', collide=False),),
            'grey',
            'B_HN actuator',
        ),
        LinkRow(
            'neck_tilt',
            0.3,
            (0.0, 0.0, 0.0),
            cylinder_inertia(0.3, 0.03, 0.06, 'x'),
            (Shape('cylinder', (0.03, 0.06), axis='x', collide=False),),
            'grey',
            'B_HT actuator',
        ),
        LinkRow(
            'head',
            4.4,
            (0.0, 0.0, 0.12),
            sphere_inertia(4.4, 0.10),
            (
                Shape('sphere', (0.10,), (0.0, 0.0, 0.12)),
                Shape('cylinder', (0.035, 0.03), (0.0, 0.0, 0.01), collide=False),
            ),
            'skin',
            'head (cameras), centre 0.12 m above the neck joints',
        ),
    ]


@dataclass(frozen=True)
class JointPlace:
    row: JointRow
    parent: str
    child: str
    xyz: tuple[float, float, float]
    axis: tuple[float, float, float]


def joints_in_chain_order() -> list[JointPlace]:
    places = [
        JointPlace(TRUNK[0], 'pelvis', 'trunk_rot', (0.0, 0.0, TRUNK_JOINT_Z), (0, 0, 1)),
        JointPlace(TRUNK[1], 'trunk_rot', 'trunk_aa', (0.0, 0.0, 0.0), (1, 0, 0)),
        JointPlace(TRUNK[2], 'trunk_aa', 'thorax', (0.0, 0.0, 0.0), (0, 1, 0)),
        JointPlace(NECK[0], 'thorax', 'neck_nod', (0.0, 0.0, NECK_Z), (0, 1, 0)),
        JointPlace(NECK[1], 'neck_nod', 'neck_tilt', (0.0, 0.0, 0.0), (1, 0, 0)),
        JointPlace(NECK[2], 'neck_tilt', 'head', (0.0, 0.0, 0.0), (0, 0, 1)),
    ]
    for side, s in (('L', 1.0), ('R', -1.0)):
        links = [link.name for link in side_links(side)]
        parents = ['thorax', *links[:-1]]
        offsets = [
            (0.0, s * SHOULDER_Y, SHOULDER_Z),
            (0.0, 0.0, 0.0),
            (0.0, 0.0, 0.0),
            (0.0, 0.0, -UPPER_ARM),
            (0.0, 0.0, -FOREARM),
            (0.0, 0.0, 0.0),
            (0.0, 0.0, 0.0),
        ]
        for row, parent, child, xyz in zip(ARM, parents, links, offsets, strict=True):
            ax, ay, az = LEFT_ARM_AXES[row.name]
            axis = (ax, ay, az) if side == 'L' else (-ax, ay, -az)
            side_row = JointRow(
                f'{side}_{row.name}',
                row.lower_deg,
                row.upper_deg,
                row.velocity_deg,
                row.effort,
                row.damping,
                row.friction,
                row.meaning,
            )
            places.append(JointPlace(side_row, parent, child, xyz, axis))
    return places


# --- writing --------------------------------------------------------------------------------
COLORS = {
    'grey': '0.45 0.45 0.5 1',
    'blue': '0.25 0.4 0.7 1',
    'skin': '0.85 0.7 0.6 1',
    'legs': '0.3 0.3 0.35 1',
}


def num(x: float) -> str:
    """Shortest text that parses back to exactly ``x``."""
    if x == int(x):
        return str(int(x))
    return repr(float(x))


def vec(v: tuple[float, ...]) -> str:
    return ' '.join(num(x) for x in v)


def geometry(shape: Shape) -> str:
    if shape.kind == 'box':
        return f'<box size="{vec(shape.dims)}"/>'
    if shape.kind == 'cylinder':
        return f'<cylinder radius="{num(shape.dims[0])}" length="{num(shape.dims[1])}"/>'
    return f'<sphere radius="{num(shape.dims[0])}"/>'


def shape_origin(shape: Shape) -> str:
    rpy = {'x': (0.0, math.pi / 2, 0.0), 'y': (math.pi / 2, 0.0, 0.0), 'z': (0.0, 0.0, 0.0)}
    r = rpy[shape.axis] if shape.kind == 'cylinder' else (0.0, 0.0, 0.0)
    return f'<origin xyz="{vec(shape.xyz)}" rpy="{vec(r)}"/>'


def link_xml(link: LinkRow) -> list[str]:
    ixx, iyy, izz = link.inertia
    out = [
        f'  <!-- {link.note}: {link.mass} kg -->',
        f'  <link name="{link.name}">',
        '    <inertial>',
        f'      <origin xyz="{vec(link.com)}" rpy="0 0 0"/>',
        f'      <mass value="{num(link.mass)}"/>',
        f'      <inertia ixx="{ixx:.6g}" ixy="0" ixz="0"'
        f' iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>',
        '    </inertial>',
    ]
    for shape in link.shapes:
        out += [
            '    <visual>',
            f'      {shape_origin(shape)}',
            f'      <geometry>{geometry(shape)}</geometry>',
            f'      <material name="{link.color}"/>',
            '    </visual>',
        ]
        if shape.collide:
            out += [
                '    <collision>',
                f'      {shape_origin(shape)}',
                f'      <geometry>{geometry(shape)}</geometry>',
                '    </collision>',
            ]
    out.append('  </link>')
    return out


def joint_xml(place: JointPlace) -> list[str]:
    row = place.row
    lo, hi = math.radians(row.lower_deg), math.radians(row.upper_deg)
    vel = math.radians(row.velocity_deg)
    return [
        f'  <!-- {row.name}: positive = {row.meaning}; '
        f'{row.lower_deg:g}..{row.upper_deg:g} deg, {row.velocity_deg:g} deg/s -->',
        f'  <joint name="{row.name}" type="revolute">',
        f'    <parent link="{place.parent}"/>',
        f'    <child link="{place.child}"/>',
        f'    <origin xyz="{vec(place.xyz)}" rpy="0 0 0"/>',
        f'    <axis xyz="{vec(place.axis)}"/>',
        f'    <limit lower="{num(lo)}" upper="{num(hi)}"',
        f'           velocity="{num(vel)}" effort="{num(row.effort)}"/>',
        f'    <dynamics damping="{num(row.damping)}" friction="{num(row.friction)}"/>',
        '  </joint>',
    ]


def pelvis_link(upper_body_mass: float) -> LinkRow:
    mass = round(TOTAL_MASS - upper_body_mass, 6)
    size = (0.20, 0.28, 1.0)  # pelvis plus both legs down to the floor, as one box
    leg = PELVIS_HEIGHT - 0.08  # legs from under the pelvis box to the floor
    return LinkRow(
        'pelvis',
        mass,
        (0.0, 0.0, -0.4),
        box_inertia(mass, *size),
        (
            Shape('box', (0.20, 0.28, 0.16)),
            Shape('cylinder', (0.065, leg), (0.0, 0.09, -0.08 - leg / 2), collide=True),
            Shape('cylinder', (0.065, leg), (0.0, -0.09, -0.08 - leg / 2), collide=True),
        ),
        'legs',
        'root link, fixed (the DB is mounted at the pelvis); stands for pelvis and legs',
    )


def make_urdf() -> str:
    upper = body_links() + side_links('L') + side_links('R')
    upper_mass = sum(link.mass for link in upper)
    links = [pelvis_link(upper_mass), *upper]
    by_name = {link.name: link for link in links}
    lines = [
        '<?xml version="1.0"?>',
        '<!--',
        '  Sarcos DB humanoid, upper body (SPEC §4): the robot_description of db_sim_robot',
        '  and the one file Pinocchio and MuJoCo load. Written by scripts/make_db_urdf.py',
        '  (edit the tables there and rerun it).',
        '',
        '  Frames (REP 103): x forward, y left, z up. Every link frame is parallel to the pelvis',
        '  frame at the zero configuration: standing, arms hanging straight down (-z), palms',
        '  facing the body, thumbs forward, head level.',
        '  The root link `pelvis` is fixed (MuJoCo fuses it into the world); its origin is',
        f'  {PELVIS_HEIGHT} m above the floor, so the floor is the plane z = -{PELVIS_HEIGHT}.',
        '  Signs: positive angles mean the anatomical name on both arms (the right arm mirrors',
        '  the left through the x-z plane). Limits: SPEC §4, degrees → rad with math.radians.',
        f'  Mass: {TOTAL_MASS} kg in all; moving upper body {upper_mass:.1f} kg; the pelvis link',
        f'  stands for pelvis and fixed legs ({TOTAL_MASS - upper_mass:.1f} kg).',
        '  Effort limits (estimates for a hydraulic 80 kg humanoid): trunk 300, shoulder 150,',
        '  elbow 100, wrist and neck 30 N·m. Damping/friction: oil flow and seals, estimates.',
        '  Collision primitives on pelvis and legs, thorax, head, upper arms, forearms and',
        '  hands; the zero-length actuator links between coincident joints are visual only.',
        '-->',
        '<robot name="sarcos_db">',
    ]
    for name, rgba in COLORS.items():
        lines.append(f'  <material name="{name}"><color rgba="{rgba}"/></material>')
    lines.append('')
    lines += link_xml(by_name['pelvis'])
    for place in joints_in_chain_order():
        lines.append('')
        lines += joint_xml(place)
        lines += link_xml(by_name[place.child])
    lines.append('</robot>')
    return '\n'.join(lines) + '\n'


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--out', type=Path, default=OUTPUT, help='where to write the URDF')
    parser.add_argument('--check', action='store_true', help='exit 1 if the file is stale')
    args = parser.parse_args()
    text = make_urdf()
    if args.check:
        current = args.out.read_text() if args.out.exists() else ''
        raise SystemExit(0 if current == text else 1)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f'wrote {args.out}')


if __name__ == '__main__':
    main()
