"""Run a launch file under ROS 2's real ``launch`` until some bags are closed (a helper of
tests/test_real_launch.py, in a process of its own: the launch service owns its signals and
event loop), then shut it down.

    python tests/launch_until.py LAUNCH_FILE TIMEOUT_S BAG [BAG ...] -- NAME:=VALUE ...
"""

from __future__ import annotations

import sys
import threading
import time
from pathlib import Path

from launch import LaunchService
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource

from puppet_graph.bag import bag_closed


def main(argv: list[str]) -> int:
    split = argv.index('--')
    launch_file, timeout, *bags = argv[:split]
    arguments = dict(a.split(':=', 1) for a in argv[split + 1 :])
    service = LaunchService()
    service.include_launch_description(
        IncludeLaunchDescription(
            PythonLaunchDescriptionSource(launch_file), launch_arguments=arguments.items()
        )
    )

    def stop_when_recorded() -> None:
        deadline = time.monotonic() + float(timeout)
        while time.monotonic() < deadline and not all(bag_closed(Path(b)) for b in bags):
            time.sleep(0.5)
        time.sleep(2.0)  # the learner's last save after the last bag
        service.shutdown()

    threading.Thread(target=stop_when_recorded, daemon=True).start()
    return service.run()


if __name__ == '__main__':
    raise SystemExit(main(sys.argv[1:]))
