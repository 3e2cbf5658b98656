"""Live TF (issue 17, item 4): ``run_trials --tf`` adds ``tf_publisher`` to the graph, and a
plain rclpy ``tf2_msgs`` subscriber in a process of its own (``tf_listener.py``, with the
workspace's ``interfaces/tf2_msgs``, as any tf2 consumer would see it) gets ``/tf`` at the
stream rate and ``/tf_static`` latched. Every robot link of the URDF chains to ``world``
through what it received; the performer's tree is there beside it.

Measured on a real HDM05 take at recorded speed (281 frames, this 2-core VM): the publisher
sends all 281 robot and 281 performer messages; a listener keeping 1000 gets all of them. At
tf2's usual depth of 100 this Python listener falls behind (its rclpy deserializes each
31-segment performer message into objects) and gets 270 and 165: a consumer's limit, not the
publisher's, so the test's listener keeps 1000.
"""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from collections import Counter
from pathlib import Path

import pytest

from humanoid_description.files import description_path
from puppet_bringup.ros_orchestrator import main as run_trials
from puppet_graph.bag import open_bag

ROOT = Path(__file__).resolve().parents[1]
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_bd_throwBasketball_001_120.amc'


def test_a_tf2_subscriber_gets_both_trees_live_at_the_stream_rate(
    tmp_path: Path, ros_domain: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv('ROS_DOMAIN_ID', str(ros_domain))
    received = tmp_path / 'received.json'
    listener = subprocess.Popen(
        [sys.executable, str(ROOT / 'tests' / 'tf_listener.py'), str(received), '1000'],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert listener.stdout is not None and listener.stdout.readline() == 'listening\n'
        code = run_trials(
            ['--trials', str(AMC), '--iterations', '0', '--out', str(tmp_path), '--tf']
        )
        assert code == 0
    finally:
        listener.terminate()
        listener.wait(timeout=10)
    got = json.loads(received.read_text())
    (bag,) = sorted((tmp_path / 'bags').iterdir())
    robot_frames = open_bag(bag, topics='/db/joint_states').counts['/db/joint_states']
    prefixes = Counter(msg[0][1].split('/')[0] for msg in got['tf'] if msg)
    print(f'/tf messages received {dict(prefixes)}, robot frames in the bag {robot_frames}')
    assert prefixes['robot'] >= 0.9 * robot_frames
    assert prefixes['performer'] >= 0.9 * robot_frames  # one performer frame per robot frame
    assert got['static'], 'no /tf_static'
    parent = {
        child: frame for msg in (got['static'][-1], *got['tf'][-20:]) for frame, child, _ in msg
    }
    links = {link.get('name') for link in ET.parse(description_path()).getroot().iter('link')}
    for link in links:
        frame, hops = f'robot/{link}', 0
        while frame != 'world':
            assert frame in parent, f'robot/{link}: no transform to {frame}'
            frame, hops = parent[frame], hops + 1
            assert hops < 100
    assert any(f.startswith('performer/') for f in parent)
