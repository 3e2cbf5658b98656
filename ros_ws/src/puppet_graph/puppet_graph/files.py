"""Where a package's installed files are: its ``share`` folder, else the source tree.

Parameter files, URDFs, robot maps and DDS profiles are installed to
``share/<package>/...`` by ``colcon build``; run from a source checkout (the tests, the
benchmarks) the same file is ``ros_ws/src/<package>/...``. One lookup for every package.
"""

from __future__ import annotations

from pathlib import Path

#: The workspace's ``ros_ws/src`` (this file is ``ros_ws/src/puppet_graph/puppet_graph/``).
SOURCE = Path(__file__).resolve().parents[2]


def package_file(package: str, relative: str | Path) -> Path:
    """``relative`` under ``package``'s installed share folder if it is there, else under its
    source folder ``ros_ws/src/<package>/`` (which may not hold it either: the caller says
    what is missing)."""
    try:
        from ament_index_python.packages import get_package_share_directory

        installed = Path(get_package_share_directory(package)) / relative
    except (ImportError, LookupError, OSError, ValueError):  # not installed, no ament index
        installed = None
    if installed is not None and installed.exists():
        return installed
    return SOURCE / package / relative
