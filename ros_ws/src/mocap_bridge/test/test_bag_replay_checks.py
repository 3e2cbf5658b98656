"""``bag_replay`` goes through the checked reader (issue 20): a damaged bag is one ``[FATAL]``
line and exit 2 at start-up; ``salvage: true`` plays the usable messages, and never waits for
a log time outside the recorded range (it waited 11.6 days for one moved message)."""

from __future__ import annotations

import re
import time
from pathlib import Path

from bag_damage import cut_bag, on_topic, rewrite_bag

from puppet_graph.processes import NodeProcess, child_env

ROOT = Path(__file__).resolve().parents[4]
A = ROOT / 'bags' / 'reference' / 'HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0'
DAYS_11_6 = round(11.6 * 86400e9)


def play(tmp_path: Path, domain: int, bag: Path, name: str, **params: object) -> tuple[int, str]:
    """Run bag_replay on ``bag`` to its end (at most 60 s); exit code and log."""
    env = child_env(domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    node = NodeProcess(
        'mocap_bridge',
        'bag_replay',
        log_dir=tmp_path / name,
        env=env,
        params={'bag': str(bag), **params},
    ).start()
    try:
        code = node.wait(60)
    finally:
        node.stop()
    return code, node.log_path.read_text(errors='replace')


def test_a_cut_bag_is_refused_at_start(tmp_path: Path, ros_domain: int) -> None:
    bag = cut_bag(A, tmp_path / 'cut', 90_000)
    code, log = play(tmp_path, ros_domain, bag, 'strict')
    assert code == 2, log
    fatal = [line for line in log.splitlines() if line.startswith('[FATAL]')]
    assert len(fatal) == 1 and 'Traceback' not in log, log
    assert str(bag) in fatal[0] and 'unfinished MCAP file' in fatal[0]
    # names a topic whose count falls short of the metadata's (which one depends on where the
    # cut lands in the recorded order)
    assert re.search(r'topic /[\w/]+: \d+ messages? read, metadata.yaml says \d+', fatal[0]), fatal


def test_salvage_plays_a_bag_without_waiting_for_a_time_it_did_not_record(
    tmp_path: Path, ros_domain: int
) -> None:
    late = on_topic('/db/joint_states', 40, lambda t, data: (t + DAYS_11_6, data))
    bag = rewrite_bag(A, tmp_path / 'late', edit=late)
    code, log = play(tmp_path, ros_domain, bag, 'strict')
    assert code == 2 and '11.6 days after the recorded end' in log, log
    started = time.monotonic()
    code, log = play(tmp_path, ros_domain, bag, 'salvage', salvage=True)
    took = time.monotonic() - started
    assert code == 0, log
    assert 'salvaged: 555 of 556 messages usable, 1 dropped' in log, log
    assert 'sent 555 messages' in log, log
    assert took < 45, f'{took:.1f} s for a 1.1 s bag'
