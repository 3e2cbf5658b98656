"""ROS plumbing shared by the graph's nodes (the package's only rclpy code, with the
``*_node.py`` files).

* :mod:`.qos`: the topics' QoS and message classes by type name;
* :mod:`.parameters`: where each parameter comes from, typed declaration with a
  ``ParameterDescriptor``, located errors, freezing after start-up;
* :mod:`.process`: a node's process (``run``), waiting for the graph, message stamps;
* :mod:`.stage`: publishing without loss, and the buffering stage node every filter is.

The graph's topic names are :mod:`puppet_graph.topics`; the sanity ranges of a stream are
:mod:`puppet_graph.joint_stream`'s, here as ``ros_io.*`` for the nodes.
"""

from puppet_graph.joint_stream import (
    MAX_ABS_HUMAN_CHANNEL,
    MAX_ABS_JOINT_ANGLE,
    MAX_ABS_JOINT_EFFORT,
    MAX_ABS_JOINT_VELOCITY,
    out_of_range,
)

from .parameters import (
    MAX_LOOKAHEAD_S,
    MAX_RATE_HZ,
    READ_AT_START,
    ParameterError,
    check_command_line,
    check_file_sections,
    declare_options,
    declare_value,
    freeze_parameters,
    located,
    parameter_sources,
    typed_value,
)
from .process import run, stamp_msg, stamp_ns, wait_for_graph, wait_for_subscribers
from .qos import (
    EVENT_QOS,
    LATCHED_QOS,
    STREAM_QOS,
    message_class,
    offered_qos,
    qos_for,
    replay_qos,
)
from .stage import (
    CATCH_UP_BURST,
    CATCH_UP_RATE,
    DELIVER_TIMEOUT_S,
    MIN_PACING_S,
    PACING_INTERVALS,
    PUBLISH_PATIENCE_S,
    GrowingCountWarning,
    SourcePublisher,
    StageNode,
    checked_frame,
    count_drop,
    publish_or_count,
)

__all__ = [
    'CATCH_UP_BURST',
    'CATCH_UP_RATE',
    'DELIVER_TIMEOUT_S',
    'EVENT_QOS',
    'GrowingCountWarning',
    'LATCHED_QOS',
    'MAX_ABS_HUMAN_CHANNEL',
    'MAX_ABS_JOINT_ANGLE',
    'MAX_ABS_JOINT_EFFORT',
    'MAX_ABS_JOINT_VELOCITY',
    'MAX_LOOKAHEAD_S',
    'MAX_RATE_HZ',
    'MIN_PACING_S',
    'PACING_INTERVALS',
    'PUBLISH_PATIENCE_S',
    'READ_AT_START',
    'STREAM_QOS',
    'ParameterError',
    'SourcePublisher',
    'StageNode',
    'check_command_line',
    'check_file_sections',
    'checked_frame',
    'count_drop',
    'declare_options',
    'declare_value',
    'freeze_parameters',
    'located',
    'message_class',
    'offered_qos',
    'out_of_range',
    'parameter_sources',
    'publish_or_count',
    'qos_for',
    'replay_qos',
    'run',
    'stamp_msg',
    'stamp_ns',
    'typed_value',
    'wait_for_graph',
    'wait_for_subscribers',
]
