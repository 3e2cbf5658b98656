"""Self-collision on real takes (issue 18, item 3, detection and the guard's refusal; the repair
upstream is not built yet).

- The DB's checked link pairs: no pair adjacent through links without geometry (upper arm
  with thorax, forearm with upper arm, hand with forearm, head and thorax with the root), and
  every arm link against the thorax or the root and the other arm.
- The rest pose (every joint 0) does not interpenetrate.
- Over the 40 HDM05 takes' offline commands (``trial_pipeline``, position and speed limits
  kept) the check finds what the issue measured: commands that put a forearm or a hand into
  the body by more than 5 mm — 264 of 9,533 (measured), the deepest 60 mm (a
  ``throwBasketball`` take's right forearm in the thorax); the count is asserted to a band, the
  deepest to 40-80 mm.
- With the guard's check on (``db_sim``'s ``self_collision``), on four takes that hold such
  commands, no executed command interpenetrates by more than the margin: checked by a check
  of its own on every command the driver executed, not the guard's.
"""

from __future__ import annotations

import functools
import glob
from pathlib import Path

import numpy as np
import pytest

from db_sim_robot.collision import MARGIN_M, SelfCollision
from db_sim_robot.driver import LockstepDriver
from db_sim_robot.safety import CommandGuard
from db_sim_robot.simulation import DBSimulation
from puppet_bringup.trial_pipeline import LimitedTrial, limited_trial

ROOT = Path(__file__).resolve().parents[4]
TAKES = sorted(glob.glob(str(ROOT / 'data/mocap/hdm05/amc/*/*.amc')))
ADJACENT = {
    ('L_upper_arm', 'thorax'), ('L_forearm', 'L_upper_arm'), ('L_hand', 'L_forearm'),
    ('R_upper_arm', 'thorax'), ('R_forearm', 'R_upper_arm'), ('R_hand', 'R_forearm'),
    ('head', 'thorax'), ('pelvis', 'thorax'),
}  # fmt: skip


@functools.cache
def trials() -> tuple[LimitedTrial, ...]:
    return tuple(limited_trial(take) for take in TAKES)


@functools.cache
def check() -> SelfCollision:
    return SelfCollision(trials()[0].names)


def test_the_checked_pairs_leave_out_the_adjacent_links() -> None:
    pairs = {tuple(sorted(p)) for p in check().pairs}
    assert not pairs & {tuple(sorted(p)) for p in ADJACENT}
    for side in 'LR':
        other = 'R' if side == 'L' else 'L'
        for link in ('forearm', 'hand'):
            for body in ('thorax', 'pelvis', 'head', f'{other}_forearm', f'{other}_hand'):
                assert tuple(sorted((f'{side}_{link}', body))) in pairs, (side, link, body)


def test_the_rest_pose_does_not_interpenetrate() -> None:
    contact = check().deepest(np.zeros(len(check().names)))
    assert contact.depth <= MARGIN_M, contact


def test_real_commands_that_sink_an_arm_into_the_body_are_found() -> None:
    depths = []
    worst = None
    for trial in trials():
        for i, q in enumerate(trial.q_desired):
            contact = check().deepest(q)
            depths.append(contact.depth)
            if worst is None or contact.depth > worst[0].depth:
                worst = (contact, trial.source.stem, i)
    depths_m = np.array(depths)
    found = int((depths_m > MARGIN_M).sum())
    assert worst is not None
    contact, stem, frame = worst
    print(
        f'{found} of {len(depths_m)} commands interpenetrate > {MARGIN_M * 1e3:g} mm; deepest '
        f'{contact.depth * 1e3:.1f} mm ({contact.a}-{contact.b}, {stem} frame {frame})'
    )
    assert 150 <= found <= 400
    assert 0.04 <= worst[0].depth <= 0.08
    assert {worst[0].a, worst[0].b} & {'thorax', 'pelvis'}


#: takes with interpenetrating commands (measured: 13, 18, 17 and 65 of them)
COLLIDING = [2, 13, 15, 33]
#: dg_throwBasketball_007 and _008 start inside the body (their first frames: the right forearm
#: in the thorax by up to 59 mm): the robot is put at a trial's first pose unchecked
#: (``sim.reset`` here, ``LockstepDriver.approach`` in ``db_sim``), so the guard has no safe
#: pose to hold
STARTS_INSIDE = [
    pytest.param(k, marks=pytest.mark.xfail(strict=True, reason='the first pose is unchecked'))
    for k in (34, 35)
]


@pytest.mark.parametrize('take', [*COLLIDING, *STARTS_INSIDE])
def test_with_the_guard_on_no_executed_command_interpenetrates(take: int) -> None:
    trial = trials()[take]
    sim = DBSimulation(trial.names)
    sim.reset(trial.q_desired[0])
    guard = CommandGuard(sim.envelope, sim.q, SelfCollision(trial.names))
    driver = LockstepDriver(sim, guard, 1.0 / trial.rate_hz, 0.1)
    executed_commands = []
    original = sim.track

    def track(start, end, duration):  # type: ignore[no-untyped-def]
        executed_commands.append(end[0].copy())
        return original(start, end, duration)

    sim.track = track  # type: ignore[method-assign]
    for i in range(len(trial.q_desired)):
        stamp = round(i * 1e9 / trial.rate_hz)
        driver.command(stamp, trial.q_desired[i], trial.qd_desired[i], np.zeros(len(trial.names)))
    independent = SelfCollision(trial.names)  # not the guard's own
    depths = [independent.deepest(q).depth for q in executed_commands]
    assert len(executed_commands) == len(trial.q_desired)
    assert max(depths) <= MARGIN_M, max(depths)
    assert guard.clamped['self_collision'] > 0  # it had commands to refuse
    assert guard.refused_depth > MARGIN_M
