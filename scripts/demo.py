"""The main job, as far as the graph is built: replay sample trials through ROS and record them.

Starts the recorder, then replays each trial of the HDM05 ``rotateArmsBothBackward1Reps`` set
(5 performers × 2 takes) in its own ``replay`` process at the file's rate, every process on a
private DDS domain, and prints what each trial's bag holds. Later stages of the graph (IK,
limits, the simulated robot, learning, the report) join here as they are built.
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
TRIALS = sorted((ROOT / 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps').glob('*.amc'))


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
        try:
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
                        'wait_for_subscribers': 1,
                    },
                ).start()
                code = replay.wait(120)
                if code != 0:
                    raise NodeProcessError(
                        f'replay of {trial.name} exited {code}\n{replay.log_tail()}'
                    )
                print(f'[{n}/{len(TRIALS)}] {trial.stem}: replayed', flush=True)
            time.sleep(1.0)  # the recorder closes a trial's bag 0.5 s after its end event
        finally:
            code = record.stop()
        if code != 0:
            print(record.log_tail(), file=sys.stderr)
            return 1
    for bag in sorted(p for p in bags.iterdir() if p.is_dir()):
        info = bag_info(bag)
        counts = ', '.join(f'{t} {c}' for t, c in sorted(info['message_counts'].items()))
        print(f'{bag.relative_to(out)}: {counts}')
    print(f'bags in {bags}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
