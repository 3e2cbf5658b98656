"""No arm through the body (issue 18, item 3), on real takes.

The check every assertion here rests on is this test's own: Pinocchio's collision model of the
URDF with coal's signed distances (``coal_depth``), not the MuJoCo check
(:mod:`humanoid_description.collision`) that the repair and the guard use.

- The DB's checked link pairs: none adjacent through links without geometry (upper arm with
  thorax, forearm with upper arm, hand with forearm, head and thorax with the root); every arm
  link against the thorax or the root and the other arm.
- Unrepaired (``limited_trial(repair=False)``), the 40 HDM05 takes' commands sink an arm into
  the body by more than 5 mm: 264 of 9,533 measured, the deepest 60 mm (a ``throwBasketball``
  take's right forearm in the thorax); both checks agree on it to 0.1 mm.
- Repaired (the shipped chain: ``trial_pipeline`` as the ``joint_limit_scaler`` node does it),
  no command of the 40 HDM05 takes interpenetrates by more than the margin, and every one
  stays inside the position limits; on the Bandai Namco takes (where ``../shared`` has them)
  the velocity limiter after the repair pulls a few frames back in: the guard holds those,
  and none it lets through interpenetrates.
- The guard alone (``db_sim``'s ``self_collision``) on unrepaired commands: on four takes that
  hold such commands no executed command interpenetrates; two takes start inside the body
  (the robot is put at a trial's first pose unchecked: no safe pose to hold), strict xfail.
"""

from __future__ import annotations

import functools
import glob
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from db_sim_robot.driver import LockstepDriver
from db_sim_robot.safety import CommandGuard
from db_sim_robot.simulation import DBSimulation
from humanoid_description.collision import MARGIN_M, SelfCollision
from humanoid_description.files import description_path, robot_files
from limit_filters.limits import load_robot_limits
from puppet_bringup.trial_pipeline import LimitedTrial, limited_trial

ROOT = Path(__file__).resolve().parents[4]
TAKES = sorted(glob.glob(str(ROOT / 'data/mocap/hdm05/amc/*/*.amc')))
BANDAI = sorted(glob.glob(str(ROOT.parent / 'shared/mocap/bandai_namco/*/data/*.bvh')))
STRESS = 'stress' in os.environ.get('PYTEST_ADDOPTS', '')
ADJACENT = {
    ('L_upper_arm', 'thorax'), ('L_forearm', 'L_upper_arm'), ('L_hand', 'L_forearm'),
    ('R_upper_arm', 'thorax'), ('R_forearm', 'R_upper_arm'), ('R_hand', 'R_forearm'),
    ('head', 'thorax'), ('pelvis', 'thorax'),
}  # fmt: skip


class CoalCheck:
    """Deepest penetration [m] of non-adjacent links at a pose, by Pinocchio and coal."""

    def __init__(self, names: tuple[str, ...]) -> None:
        urdf = str(description_path())
        self.model, self.geometry = pin.buildModelsFromUrdf(
            urdf, geometry_types=pin.GeometryType.COLLISION
        )[:2]
        robot = ET.parse(urdf).getroot()
        parent = {
            j.find('child').get('link'): j.find('parent').get('link')  # type: ignore[union-attr]
            for j in robot.iter('joint')
        }
        links = robot.iter('link')
        shaped = {link.get('name') for link in links if link.find('collision') is not None}

        def shaped_parent(link: str) -> str | None:
            link = parent.get(link)  # type: ignore[assignment]
            while link is not None and link not in shaped:
                link = parent.get(link)  # type: ignore[assignment]
            return link

        link_of = [self.model.frames[g.parentFrame].name for g in self.geometry.geometryObjects]
        adjacent = {frozenset((a, shaped_parent(a))) for a in shaped}
        for i in range(len(link_of)):
            for j in range(i + 1, len(link_of)):
                pair = frozenset((link_of[i], link_of[j]))
                if len(pair) == 2 and pair not in adjacent:
                    self.geometry.addCollisionPair(pin.CollisionPair(i, j))
        self.data, self.geometry_data = self.model.createData(), pin.GeometryData(self.geometry)
        self.index = [self.model.joints[self.model.getJointId(n)].idx_q for n in names]

    def depth(self, q: np.ndarray) -> float:
        pose = pin.neutral(self.model)
        pose[self.index] = q
        pin.computeDistances(self.model, self.data, self.geometry, self.geometry_data, pose)
        return max(0.0, -min(r.min_distance for r in self.geometry_data.distanceResults))


@functools.cache
def trials(repair: bool) -> tuple[LimitedTrial, ...]:
    return tuple(limited_trial(take, repair=repair) for take in TAKES)


@functools.cache
def coal() -> CoalCheck:
    return CoalCheck(trials(True)[0].names)


def test_the_checked_pairs_leave_out_the_adjacent_links() -> None:
    pairs = {tuple(sorted(p)) for p in SelfCollision(trials(True)[0].names).pairs}
    assert not pairs & {tuple(sorted(p)) for p in ADJACENT}
    for side, other in (('L', 'R'), ('R', 'L')):
        for link in ('forearm', 'hand'):
            for body in ('thorax', 'pelvis', 'head', f'{other}_forearm', f'{other}_hand'):
                assert tuple(sorted((f'{side}_{link}', body))) in pairs, (side, link, body)


def test_unrepaired_commands_sink_an_arm_into_the_body_and_both_checks_find_it() -> None:
    mujoco_check = SelfCollision(trials(False)[0].names)
    found, worst = 0, (0.0, 0.0, '')
    for trial in trials(False):
        for i, q in enumerate(trial.q_desired):
            depth = coal().depth(q)
            found += depth > MARGIN_M
            if depth > worst[0]:
                worst = (depth, mujoco_check.deepest(q).depth, f'{trial.source.stem} frame {i}')
    total = sum(len(t.q_desired) for t in trials(False))
    print(f'unrepaired: {found} of {total} commands interpenetrate > 5 mm; deepest '
          f'{worst[0] * 1e3:.1f} mm (MuJoCo: {worst[1] * 1e3:.1f}) at {worst[2]}')  # fmt: skip
    assert 150 <= found <= 400
    assert 0.04 <= worst[0] <= 0.08 and abs(worst[0] - worst[1]) < 1e-4


def _reaching(trial: LimitedTrial) -> tuple[float, int]:
    """``(deepest penetration [m] of the commands the guard lets through, commands it would
    hold)`` of a repaired trial, after checking that the repair left no frame inside and that
    every command is inside the position limits. The guard lets a command through when the
    MuJoCo check finds it within the margin; coal's depth of those is the figure."""
    assert trial.collisions is not None and trial.collisions.left == 0, trial.collisions
    limits = load_robot_limits(*robot_files(trial.robot)).limits.select(list(trial.names))
    assert np.all(trial.q_desired >= limits.min_position - 1e-9)
    assert np.all(trial.q_desired <= limits.max_position + 1e-9)
    guard_check = SelfCollision(trial.names)
    through = [q for q in trial.q_desired if guard_check.deepest(q).depth <= MARGIN_M]
    return max(coal().depth(q) for q in through), len(trial.q_desired) - len(through)


def test_no_repaired_hdm05_command_interpenetrates() -> None:
    repaired = sum(t.collisions.repaired for t in trials(True) if t.collisions)
    results = [_reaching(t) for t in trials(True)]
    deepest, held = max(r[0] for r in results), sum(r[1] for r in results)
    print(f'HDM05 repaired: {repaired} frames moved out; {held} commands left for the guard; '
          f'deepest through {deepest * 1e3:.2f} mm')  # fmt: skip
    assert repaired > 100  # there was something to repair
    assert held == 0 and deepest <= MARGIN_M


@pytest.mark.skipif(not BANDAI, reason='../shared/mocap/bandai_namco is not present')
def test_no_repaired_bandai_command_reaches_the_robot_inside_the_body() -> None:
    """Every third Bandai Namco take (``make stress``: every one). The velocity limiter after
    the repair pulls a few frames back in; the guard holds those."""
    takes = BANDAI if STRESS else BANDAI[::3]
    results, frames = [], 0
    for take in takes:
        trial = limited_trial(take)
        results.append(_reaching(trial))
        frames += len(trial.q_desired)
    deepest, held = max(r[0] for r in results), sum(r[1] for r in results)
    print(f'Bandai ({len(takes)} takes, {frames} commands): {held} left for the guard; deepest '
          f'through {deepest * 1e3:.2f} mm')  # fmt: skip
    assert deepest <= MARGIN_M + 1e-4
    assert held <= 0.01 * frames


#: takes whose unrepaired commands interpenetrate (measured: 13, 18, 17 and 65 of them)
COLLIDING = [2, 13, 15, 33]
#: dg_throwBasketball_007 and _008 start inside the body (their first frames: the right forearm
#: in the thorax by up to 59 mm)
STARTS_INSIDE = [
    pytest.param(k, marks=pytest.mark.xfail(strict=True, reason='the first pose is unchecked'))
    for k in (34, 35)
]


@pytest.mark.parametrize('take', [*COLLIDING, *STARTS_INSIDE])
def test_the_guard_alone_lets_no_interpenetrating_command_through(take: int) -> None:
    trial = trials(False)[take]
    sim = DBSimulation(trial.names)
    sim.reset(trial.q_desired[0])
    guard = CommandGuard(sim.envelope, sim.q, sim.self_collision)
    driver = LockstepDriver(sim, guard, 1.0 / trial.rate_hz, 0.1)
    executed = []
    original = sim.track

    def track(start, end, duration):  # type: ignore[no-untyped-def]
        executed.append(end[0].copy())
        return original(start, end, duration)

    sim.track = track  # type: ignore[method-assign]
    for i in range(len(trial.q_desired)):
        stamp = round(i * 1e9 / trial.rate_hz)
        driver.command(stamp, trial.q_desired[i], trial.qd_desired[i], np.zeros(len(trial.names)))
    assert len(executed) == len(trial.q_desired)
    assert max(coal().depth(q) for q in executed) <= MARGIN_M
    assert guard.clamped['self_collision'] > 0 and guard.refused_depth > MARGIN_M
