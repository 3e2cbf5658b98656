"""The main job, as far as the graph is built: sample trials through the ROS graph, recorded.

Starts the recorder, the IK mapper, the joint-limit scaler and the velocity limiter, waits
until their topics are connected, then replays each trial of the HDM05
``rotateArmsBothBackward1Reps`` set (5 performers × 2 takes) in its own ``replay`` process at
the file's rate, every process on a private DDS domain, and prints what each trial's bag
holds. Later stages (the simulated robot, learning, the report) join here as they are built.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path

from domain_coordinator import domain_id

from mocap_bridge.bag import bag_info
from mocap_bridge.graph import NodeProcess, NodeProcessError, child_env

ROOT = Path(__file__).resolve().parents[1]
STAGES = [
    ('retarget_core', 'ik_mapper'),
    ('limit_filters', 'joint_limit_scaler'),
    ('limit_filters', 'velocity_limiter'),
]
STAGE_TOPICS = [
    'retarget/joint_states',
    'limits/position/joint_states',
    'limits/velocity/joint_states',
]
TRIALS = sorted((ROOT / 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps').glob('*.amc'))


def wait_for_stages(domain: int) -> None:
    """Until every stage's output has its publisher and subscribers in the graph."""
    import os

    import rclpy

    from mocap_bridge import ros_io

    os.environ['ROS_DOMAIN_ID'] = str(domain)
    rclpy.init()
    try:
        node = rclpy.create_node('demo_graph_probe')
        ros_io.wait_for_graph(
            node,
            {
                'retarget/joint_states': (1, 2),
                'limits/position/joint_states': (1, 2),
                'limits/velocity/joint_states': (1, 1),
            },
            timeout=60.0,
        )
        node.destroy_node()
    finally:
        rclpy.shutdown()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=Path, default=ROOT / 'out' / 'demo')
    parser.add_argument('--rate-scale', type=float, default=1.0)
    args = parser.parse_args()
    out = args.out.resolve()
    bags = out / 'bags'
    shutil.rmtree(bags, ignore_errors=True)  # this run's bags only (the recorder never overwrites)
    with domain_id() as domain:
        env = child_env(int(domain), {'ROS_LOG_DIR': str(out / 'ros_log')})
        record = NodeProcess(
            'mocap_bridge',
            'record',
            log_dir=out / 'logs',
            env=env,
            params={'output_dir': str(bags)},
        ).start()
        stages = [
            NodeProcess(package, name, log_dir=out / 'logs', env=env).start()
            for package, name in STAGES
        ]
        try:
            wait_for_stages(int(domain))
            for n, trial in enumerate(TRIALS, 1):
                replay = NodeProcess(
                    'mocap_bridge',
                    'replay',
                    log_dir=out / 'logs',
                    env=env,
                    node_name='replay',
                    params={
                        'file': str(trial),
                        'rate_scale': args.rate_scale,
                        'wait_for_subscribers': 2,  # the recorder and the IK mapper
                        'wait_for_event_subscribers': 4,  # and both limit filters
                    },
                ).start()
                code = replay.wait(120)
                if code != 0:
                    raise NodeProcessError(
                        f'replay of {trial.name} exited {code}\n{replay.log_tail()}'
                    )
                print(f'[{n}/{len(TRIALS)}] {trial.stem}: replayed', flush=True)
            time.sleep(1.5)  # the stages flush at the end event; the bag closes 0.5 s later
        finally:
            codes = {node.name: node.stop() for node in [record, *stages]}
        failed = [name for name, code in codes.items() if code != 0]
        if failed:
            for node in [record, *stages]:
                if node.name in failed:
                    print(node.log_tail(), file=sys.stderr)
            return 1
    incomplete = []
    for bag in sorted(p for p in bags.iterdir() if p.is_dir()):
        counts = bag_info(bag)['message_counts']
        print(
            f'{bag.relative_to(out)}: ' + ', '.join(f'{t} {c}' for t, c in sorted(counts.items()))
        )
        stages = [f'/{t}' for t in STAGE_TOPICS]
        if bag.name.startswith('live_') or any(
            counts.get(t) != counts.get('/human/joint_states') for t in stages
        ):
            incomplete.append(bag.name)
    print(f'bags in {bags}')
    if incomplete:
        print(f'frames missing from a stage, or outside any trial: {incomplete}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
