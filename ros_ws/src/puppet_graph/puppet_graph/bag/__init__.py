"""Crash-safe rosbag2 (MCAP) bags of serialized ROS 2 messages, without ROS.

This package writes and reads rosbag2 bag folders — ``metadata.yaml`` plus one ``.mcap`` file —
from CDR bytes and message type names such as ``sensor_msgs/msg/JointState``. It imports no
``rclpy``, so the same code runs in a recorder node (which subscribes with ``raw=True`` and
hands the bytes to :meth:`BagWriter.write`), in scripts and in tests.

Import from here; the modules, lowest first:

* :mod:`~puppet_graph.bag.definitions` — message definitions and type hashes
  (:func:`message_definition`, :func:`type_description_hash`).
* :mod:`~puppet_graph.bag.mcap_file` — one MCAP file, record by record: the writer settings
  and the sequential reader that stops cleanly at a truncation.
* :mod:`~puppet_graph.bag.metadata` — QoS profiles (:func:`qos_profile`) and
  ``metadata.yaml``, written as rosbag2 writes it, read and validated.
* :mod:`~puppet_graph.bag.writer` — :class:`BagWriter`, the file format it follows and its
  crash safety.
* :mod:`~puppet_graph.bag.folder` — a bag path resolved into its MCAP files, the file list
  checked.
* :mod:`~puppet_graph.bag.check` — :func:`check_bag`, :class:`CheckedBag`,
  :class:`BagMessage`.
* :mod:`~puppet_graph.bag.reader` — the checked reader: :func:`open_bag`, :func:`read_bag`,
  :func:`bag_closed`.
* :mod:`~puppet_graph.bag.recovery` — unfinished bags: :func:`bag_info`, :func:`recover`.
"""

from .check import BagMessage, CheckedBag, check_bag
from .definitions import message_definition, type_description_hash
from .mcap_file import _open_mcap_writer as _open_mcap_writer
from .metadata import METADATA_VERSION as METADATA_VERSION
from .metadata import ROS_DISTRO as ROS_DISTRO
from .metadata import qos_profile
from .reader import bag_closed as bag_closed
from .reader import open_bag, read_bag
from .recovery import bag_info, recover
from .writer import DEFAULT_CHUNK_SIZE as DEFAULT_CHUNK_SIZE
from .writer import DEFAULT_FLUSH_PERIOD_S as DEFAULT_FLUSH_PERIOD_S
from .writer import BagWriter
from .writer import Compression as Compression

__all__ = [
    'BagMessage',
    'BagWriter',
    'CheckedBag',
    'bag_info',
    'check_bag',
    'message_definition',
    'qos_profile',
    'open_bag',
    'read_bag',
    'recover',
    'type_description_hash',
]
