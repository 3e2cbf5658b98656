"""The running graph served to the Foxglove app over its WebSocket protocol, with the
``foxglove-sdk`` package from PyPI: a viewer needs no ROS install (issue 17, item 2).

Channels, named as the graph's topics (absolute), so that one layout (:func:`layout`) serves
a trial bag and the live view alike:

- ``/robot_description`` and ``/human/robot_description``: each URDF as JSON ``{"data": …}``
  under the schema name ``std_msgs/msg/String`` (the 3D panel's URDF layers read it);
- ``/tf``: one ``foxglove.FrameTransforms`` per joint-state frame of a tree (the robot's
  executed ``db/joint_states``, the performer's ``human/joint_states``): the moving links'
  transforms, stamped with the frame's header stamp — the transforms the recorder writes into
  every bag's ``/tf`` (:class:`puppet_graph.tf_frames.TfFrames`, frames ``robot/<link>`` and
  ``performer/<link>`` under ``world``);
- ``/tf_static``: the fixed links and each tree's root under ``world``;
- ``/limits/velocity/joint_states`` and ``/db/joint_states``: the commands and the robot
  state as JSON in ``sensor_msgs/msg/JointState``'s shape, for the plots.

The protocol keeps nothing for a client that subscribes late: the descriptions and the static
transforms go out again whenever a client subscribes to them. The meshes a URDF names as
``package://PACKAGE/PATH`` are served as the protocol's assets from that package's share
directory, and nothing outside it. The server binds to ``127.0.0.1`` unless told otherwise.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import foxglove
import numpy as np
import numpy.typing as npt
from foxglove.channels import FrameTransformsChannel
from foxglove.messages import FrameTransform, FrameTransforms, Quaternion, Timestamp, Vector3
from foxglove.websocket import ServerListener

from . import topics
from .tf_frames import ROOT_FRAME, TfError, TfFrames, TreeSpec

#: The JSON schemas of the description and joint-state channels (the ROS messages' fields).
STRING_SCHEMA = {'type': 'object', 'properties': {'data': {'type': 'string'}}}
_NUMBERS = {'type': 'array', 'items': {'type': 'number'}}
JOINT_STATE_SCHEMA = {
    'type': 'object',
    'properties': {
        'header': {
            'type': 'object',
            'properties': {
                'stamp': {
                    'type': 'object',
                    'properties': {'sec': {'type': 'integer'}, 'nanosec': {'type': 'integer'}},
                },
                'frame_id': {'type': 'string'},
            },
        },
        'name': {'type': 'array', 'items': {'type': 'string'}},
        'position': _NUMBERS,
        'velocity': _NUMBERS,
        'effort': _NUMBERS,
    },
}
#: The joint streams plotted: the robot commands and what the robot did.
PLOTTED = (topics.ROBOT_COMMAND, topics.ROBOT_STATE)


def _json_channel(topic: str, name: str, schema: dict[str, Any], context: Any) -> Any:
    return foxglove.Channel(
        topics.in_bag(topic),
        schema=foxglove.Schema(name=name, encoding='jsonschema', data=json.dumps(schema).encode()),
        message_encoding='json',
        context=context,
    )


def _transforms(
    stamp_ns: int, pairs: Sequence[tuple[str, str]], values: npt.NDArray[np.float64]
) -> FrameTransforms:
    """``pairs`` (parent, child) with ``values`` (E, 7: translation, quaternion x y z w)."""
    time = Timestamp(sec=stamp_ns // 1_000_000_000, nsec=stamp_ns % 1_000_000_000)
    return FrameTransforms(
        transforms=[
            FrameTransform(
                timestamp=time,
                parent_frame_id=parent,
                child_frame_id=child,
                translation=Vector3(x=row[0], y=row[1], z=row[2]),
                rotation=Quaternion(x=row[3], y=row[4], z=row[5], w=row[6]),
            )
            for (parent, child), row in zip(pairs, values.tolist(), strict=True)
        ]
    )


def package_asset(uri: str) -> bytes | None:
    """The file a ``package://PACKAGE/PATH`` URI names, from that package's share directory
    (ament index); None for any other URI, a path that leaves the directory, or no file."""
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    if not uri.startswith('package://'):
        return None
    package, _, rest = uri[len('package://') :].partition('/')
    try:
        share = os.path.normpath(get_package_share_directory(package))
    except (PackageNotFoundError, ValueError):
        return None
    path = os.path.normpath(os.path.join(share, rest))
    if not path.startswith(share + os.sep) or not os.path.isfile(path):
        return None
    return Path(path).read_bytes()


class _Listener(ServerListener):
    """Calls back when a client subscribes to a channel."""

    def __init__(self, on_subscribe: Callable[[str], None]) -> None:
        self._on_subscribe = on_subscribe

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self._on_subscribe(channel.topic)


class LiveView:
    """A Foxglove WebSocket server fed with the graph's descriptions and joint states.

    Args:
        trees: the trees whose transforms are served (absolute topic names).
        host: the address to listen on.
        port: the TCP port (0: any free one; :attr:`port` says which).
        assets: the asset handler (URI → bytes or None).

    Attributes:
        sent: ``/tf`` messages sent per tree prefix.
        skipped: joint-state frames that gave no transforms, per topic.
        errors: the last reason per topic a description or frame was not used.
    """

    def __init__(
        self,
        trees: Sequence[TreeSpec],
        host: str = '127.0.0.1',
        port: int = topics.LIVE_VIEW_PORT,
        assets: Callable[[str], bytes | None] = package_asset,
    ) -> None:
        self.context = foxglove.Context()
        context = self.context
        self.trees = {t.joint_states_topic: t for t in trees}
        self._by_description = {t.description_topic: t for t in trees}
        self.tf = FrameTransformsChannel(topics.TF, context=context)
        self.tf_static = FrameTransformsChannel(topics.TF_STATIC, context=context)
        self._descriptions = {
            t.description_topic: _json_channel(
                t.description_topic, topics.STRING, STRING_SCHEMA, context
            )
            for t in trees
        }
        self._plots = {
            '/' + topic: _json_channel(topic, topics.JOINT_STATE, JOINT_STATE_SCHEMA, context)
            for topic in PLOTTED
        }
        self._urdf: dict[str, str] = {}  # per description topic, the latest URDF
        self._frames: dict[str, TfFrames] = {}  # per joint-state topic
        self._order: dict[tuple[str, tuple[str, ...]], npt.NDArray[np.int64]] = {}
        self.sent = {t.prefix: 0 for t in trees}
        self.skipped: dict[str, int] = {}
        self.errors: dict[str, str] = {}
        self.server = foxglove.start_server(
            name='puppet live view',
            host=host,
            port=port,
            server_listener=_Listener(self._resend),
            asset_handler=assets,
            context=context,
        )

    @property
    def port(self) -> int:
        return int(self.server.port)

    def description(self, topic: str, urdf: str) -> None:
        """A tree's URDF (``topic``: its description topic)."""
        spec = self._by_description.get(topic)
        if spec is None:
            return
        if self._urdf.get(topic) != urdf:
            try:
                frames = TfFrames(urdf, spec.prefix, spec.offset)
            except TfError as err:
                self.errors[topic] = str(err)
                self._frames.pop(spec.joint_states_topic, None)
                return
            self._urdf[topic] = urdf
            self._frames[spec.joint_states_topic] = frames
        self._resend(topic)
        self._resend(topics.TF_STATIC)

    def _resend(self, topic: str) -> None:
        """Send a description or the static transforms again (a client subscribed)."""
        if topic in self._urdf:
            self._descriptions[topic].log({'data': self._urdf[topic]})
        elif topic == topics.TF_STATIC and self._frames:
            rows = [frames.static_rows() for frames in self._frames.values()]
            pairs = [pair for tree_pairs, _ in rows for pair in tree_pairs]
            self.tf_static.log(_transforms(0, pairs, np.concatenate([v for _, v in rows])))

    def joint_state(
        self,
        topic: str,
        stamp_ns: int,
        names: Sequence[str],
        position: Sequence[float],
        velocity: Sequence[float] = (),
        effort: Sequence[float] = (),
    ) -> None:
        """A joint-state frame on ``topic`` (absolute): its tree's ``/tf`` and, for a plotted
        stream, the frame itself."""
        plot = self._plots.get(topic)
        if plot is not None:
            sec, nanosec = divmod(stamp_ns, 1_000_000_000)
            plot.log(
                {
                    'header': {'stamp': {'sec': sec, 'nanosec': nanosec}, 'frame_id': ''},
                    'name': list(names),
                    'position': list(position),
                    'velocity': list(velocity),
                    'effort': list(effort),
                },
                log_time=stamp_ns,
            )
        spec = self.trees.get(topic)
        if spec is None:
            return
        frames = self._frames.get(topic)
        if frames is None:
            self._skip(topic, 'no description yet')
            return
        key = (topic, tuple(names))
        order = self._order.get(key)
        try:
            if order is None:
                order = self._order[key] = frames.columns(names)
            translations, quaternions = frames.moving(np.asarray(position, float)[order])
        except (TfError, IndexError) as err:
            self._skip(topic, str(err))
            return
        values = np.concatenate((translations, quaternions), axis=1)
        self.tf.log(_transforms(stamp_ns, frames.moving_frames, values), log_time=stamp_ns)
        self.sent[spec.prefix] += 1

    def _skip(self, topic: str, why: str) -> None:
        self.skipped[topic] = self.skipped.get(topic, 0) + 1
        self.errors[topic] = why

    def close(self) -> None:
        self.server.stop()


def layout() -> str:
    """The Foxglove layout (JSON text) for a trial bag and the live view alike: the robot and
    the performer in a 3D panel (their URDFs from the description topics, posed by ``/tf``)
    beside plots of the first joints' commands against what the robot did. Shipped as
    ``docs/foxglove/puppet.json``; ``python -m puppet_graph.live_view`` prints it."""
    import foxglove.layouts as fl

    def urdf(topic: str, prefix: str, color: str) -> Any:
        return fl.BaseRendererUrdfLayerSettings(
            instance_id=prefix, label=prefix, visible=True, source_type='topic',
            topic=topics.in_bag(topic), frame_prefix=f'{prefix}/', fallback_color=color,
        )  # fmt: skip

    three_d = fl.ThreeDeePanel(
        title='robot (left) and performer',
        config=fl.ThreeDeeConfig(
            fixed_frame=ROOT_FRAME,
            follow_tf=ROOT_FRAME,
            layers={
                'robot': urdf(topics.ROBOT_DESCRIPTION, 'robot', '#9aa6b2'),
                'performer': urdf(topics.HUMAN_DESCRIPTION, 'performer', '#e0a050'),
            },
        ),
    )

    def series(topic: str, joint: int, what: str) -> Any:
        # by header stamp: a robot frame carries its command's stamp
        return fl.PlotSeries(
            value=f'{topics.in_bag(topic)}.position[{joint}]',
            label=f'{what} [{joint}]',
            timestamp_method='headerStamp',
        )

    plots = [
        fl.PlotPanel(
            title=f'joint {joint}: command and robot [rad]',
            config=fl.PlotConfig(
                paths=[
                    series(topics.ROBOT_COMMAND, joint, 'command'),
                    series(topics.ROBOT_STATE, joint, 'robot'),
                ]
            ),
        )
        for joint in range(4)
    ]
    built = fl.Layout(
        content=fl.SplitContainer(
            direction='row',
            items=[
                fl.SplitItem(content=three_d, proportion=2),
                fl.SplitItem(
                    content=fl.SplitContainer(
                        direction='column', items=[fl.SplitItem(content=p) for p in plots]
                    ),
                    proportion=1,
                ),
            ],
        )
    )
    return json.dumps(json.loads(built.to_json()), indent=2) + '\n'


if __name__ == '__main__':
    print(layout(), end='')
