"""What the ``launch_pytest`` tests share: a DDS domain and an output folder per test module,
and ``puppet.launch.py`` with the project's arguments (``launch`` imported when used: it is
not installed where ``../shared/wheels`` is absent, and those tests skip)."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import pytest

from puppet_graph.files import package_file


def launch_domain(name: str) -> Callable[..., Iterator[Path]]:
    """A module fixture ``out``: an output folder, with this process on a DDS domain of its
    own while the module runs (the launched processes inherit its environment)."""

    @pytest.fixture(scope='module')
    def out(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
        from domain_coordinator import domain_id

        with domain_id() as domain, pytest.MonkeyPatch.context() as patch:
            folder = tmp_path_factory.mktemp(name)
            patch.setenv('ROS_DOMAIN_ID', str(domain))
            patch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
            patch.setenv('ROS_LOG_DIR', str(folder / 'ros_log'))
            yield folder

    return out


def graph_launch(out: Path, arguments: Mapping[str, str]) -> Any:
    """``puppet.launch.py`` with ``arguments``, recording into ``out/bags`` and saving the
    feedforward into ``out/feedforward``, then ``launch_pytest``'s ReadyToTest."""
    import launch_pytest
    from launch import LaunchDescription
    from launch.actions import IncludeLaunchDescription
    from launch.launch_description_sources import PythonLaunchDescriptionSource

    given = {'output_dir': str(out / 'bags'), 'save_dir': str(out / 'feedforward'), **arguments}
    launch_file = package_file('puppet_bringup', 'launch/puppet.launch.py')
    return LaunchDescription(
        [
            IncludeLaunchDescription(
                PythonLaunchDescriptionSource(str(launch_file)), launch_arguments=given.items()
            ),
            launch_pytest.actions.ReadyToTest(),
        ]
    )
