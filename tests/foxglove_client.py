"""A Foxglove WebSocket client for the tests: what the Foxglove app does when it connects to
the live view, with the ``websockets`` package — no Foxglove code.

It connects (retrying until the server is up), takes the server's ``advertise``, subscribes
to every advertised channel, and keeps each message data frame (opcode 1: subscription id
u32, log time u64, payload) with its channel's topic. :meth:`FoxgloveClient.decoded` decodes
the payloads by the channel's advertised schema: JSON, or protobuf from the
``FileDescriptorSet`` the server sent (``google.protobuf``).
"""

from __future__ import annotations

import asyncio
import base64
import json
import struct
import threading
import time
from typing import Any

import websockets
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

SUBPROTOCOLS = ['foxglove.sdk.v1', 'foxglove.websocket.v1']
MESSAGE_DATA = 1
FETCH_ASSET_RESPONSE = 4


class FoxgloveClient:
    """Runs in a thread of its own from construction until :meth:`close`.

    Attributes:
        channels: the advertised channels by id.
        received: ``(topic, log time [ns], payload)`` in arrival order.
        assets: request id → (ok, payload or error text).
    """

    def __init__(self, port: int, connect_timeout_s: float = 60.0) -> None:
        self.port = port
        self.channels: dict[int, dict[str, Any]] = {}
        self.received: list[tuple[str, int, bytes]] = []
        self.assets: dict[int, tuple[bool, bytes]] = {}
        self.connected = threading.Event()
        self.error: BaseException | None = None
        self._subscriptions: dict[int, str] = {}
        self._deadline = time.monotonic() + connect_timeout_s
        self._loop = asyncio.new_event_loop()
        self._stop: asyncio.Event | None = None
        self._socket: Any = None
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            self._loop.run_until_complete(self._main())
        except BaseException as err:  # the test reads it
            self.error = err

    async def _main(self) -> None:
        self._stop = asyncio.Event()
        while True:
            try:
                socket = await websockets.connect(
                    f'ws://127.0.0.1:{self.port}', subprotocols=SUBPROTOCOLS, max_size=None
                )
                break
            except OSError:
                if time.monotonic() > self._deadline:
                    raise
                await asyncio.sleep(0.05)
        self._socket = socket
        async with socket:
            self.connected.set()
            receive = asyncio.ensure_future(self._receive(socket))
            await self._stop.wait()
            receive.cancel()

    async def _receive(self, socket: Any) -> None:
        async for message in socket:
            if isinstance(message, str):
                await self._control(socket, json.loads(message))
            elif message[0] == MESSAGE_DATA:
                subscription, log_time = struct.unpack_from('<IQ', message, 1)
                topic = self._subscriptions.get(subscription, '?')
                self.received.append((topic, log_time, bytes(message[13:])))
            elif message[0] == FETCH_ASSET_RESPONSE:
                request, status, length = struct.unpack_from('<IBI', message, 1)
                error = message[10 : 10 + length]
                self.assets[request] = (status == 0, bytes(message[10 + length :] or error))

    async def _control(self, socket: Any, op: dict[str, Any]) -> None:
        if op['op'] == 'advertise':
            new = [c for c in op['channels'] if c['id'] not in self.channels]
            for channel in new:
                self.channels[channel['id']] = channel
                self._subscriptions[channel['id']] = channel['topic']
            subscriptions = [{'id': c['id'], 'channelId': c['id']} for c in new]
            await socket.send(json.dumps({'op': 'subscribe', 'subscriptions': subscriptions}))

    def fetch_asset(self, uri: str, request: int) -> None:
        """Ask for an asset; its answer lands in :attr:`assets` under ``request``."""
        text = json.dumps({'op': 'fetchAsset', 'uri': uri, 'requestId': request})
        asyncio.run_coroutine_threadsafe(self._socket.send(text), self._loop).result(5.0)

    def decoded(self, topic: str) -> list[tuple[int, Any]]:
        """``(log time, message)`` of every message received on ``topic``: a dict for a JSON
        channel, a protobuf message for a protobuf one."""
        (channel,) = [c for c in self.channels.values() if c['topic'] == topic]
        if channel['encoding'] == 'json':
            decode: Any = json.loads
        else:
            files = descriptor_pb2.FileDescriptorSet.FromString(
                base64.b64decode(channel['schema'])
            )
            pool = descriptor_pool.DescriptorPool()
            for file in files.file:
                pool.Add(file)
            decode = message_factory.GetMessageClass(
                pool.FindMessageTypeByName(channel['schemaName'])
            ).FromString
        return [(t, decode(payload)) for name, t, payload in list(self.received) if name == topic]

    def close(self) -> None:
        if self._stop is not None:
            self._loop.call_soon_threadsafe(self._stop.set)
        self._thread.join(timeout=5.0)
