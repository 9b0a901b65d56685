"""The ``viewer`` node: the graph's topics, live, on a Foxglove WebSocket server.

Open the Foxglove app, *Open connection* → *Foxglove WebSocket* →
``ws://localhost:8765`` (``viewer.port``), and import ``config/foxglove_layout.json``.

Subscribes to every topic of the graph with ``raw=True`` (no deserialization) and logs
each message's CDR bytes, as received, on the topic's channel
(:mod:`unicycle_bag.viewer_config`: ``cdr`` messages, ``ros2msg`` schemas), with the
message's own stamp as its time (simulated time in lockstep; a ``TFMessage`` or a
``MarkerArray``: its first element's; messages without a stamp: the newest ``/clock``).
Each ``/clock`` is also the server's time (the SDK's ``time`` capability), so the app's
clock follows simulated time.  A latched topic's last
messages are sent again to every client that subscribes to its channel.

Off the step path: its own process; the WebSocket server runs on the SDK's own threads
and drops the oldest queued message of a client that falls behind (``viewer.backlog``);
the subscriptions are best-effort (latched topics: reliable), so no publisher waits for
the viewer; it publishes nothing on the graph and the time source does not wait for it
(not a participant).  Its cost on the graph is a row of ``make bench``
(:mod:`unicycle_bench.bench_viewer`).

On SIGINT or SIGTERM it stops the server and exits 0.  A bad parameter, or a port that is
taken, stops start-up with a message naming it, exit status 2.
"""

from __future__ import annotations

import sys
import threading
from collections import deque
from collections.abc import Sequence
from functools import partial
from typing import Any

import foxglove
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from unicycle_lockstep.cdr import first_element_stamp_ns
from unicycle_lockstep.cdr import stamp_ns as cdr_stamp_ns
from unicycle_model.config import ConfigError
from unicycle_model.paramset import ParameterError
from unicycle_ros.node import StopSignals, spin_turn
from unicycle_ros.params import declare_params
from unicycle_scenario import topics as T

from .msg_definitions import MessageDefinitionError
from .recorder_node import message_class, qos_profile
from .viewer_config import (
    DEPTH,
    MESSAGE_ENCODING,
    SCHEMA_ENCODING,
    ViewerChannel,
    ViewerParams,
    stamp_kind,
    viewer_channels,
)

__all__ = ['ViewerNode', 'main']

#: the node's name (in the graph's namespace)
NODE_NAME = 'viewer'


class _Listener(foxglove.ServerListener):
    """Sends a latched channel's last messages to a client when it subscribes."""

    def __init__(self, node: ViewerNode) -> None:
        self._node = node

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self._node.resend_latched(channel.topic)


class ViewerNode(Node):
    """Serves the graph's topics on a Foxglove WebSocket server (``viewer.host``,
    ``viewer.port``)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self.params: ViewerParams = declare_params(self, ViewerParams, 'viewer').value
        self.channels: list[ViewerChannel] = viewer_channels(self.resolve_topic_name)
        self.received = 0
        self._clock_topic = self.resolve_topic_name(T.CLOCK)
        self._clock_ns: int | None = None
        self._lock = threading.Lock()
        self._latched: dict[str, deque[tuple[bytes, int]]] = {
            c.topic: deque(maxlen=DEPTH) for c in self.channels if c.latched}
        self._fox_context = foxglove.Context()     # (Node._context is rclpy's)
        self._fox: dict[str, Any] = {}
        self._stopped = False
        for ch in self.channels:
            schema = foxglove.Schema(name=ch.type, encoding=SCHEMA_ENCODING,
                                     data=ch.schema.encode('utf-8'))
            self._fox[ch.topic] = foxglove.Channel(ch.topic, schema=schema,
                                                   message_encoding=MESSAGE_ENCODING,
                                                   context=self._fox_context)
        try:
            self.server = foxglove.start_server(
                name='unicycle', host=self.params.host, port=self.params.port,
                capabilities=[foxglove.Capability.Time], supported_encodings=[MESSAGE_ENCODING],
                server_listener=_Listener(self), context=self._fox_context,
                message_backlog_size=self.params.backlog)
        except RuntimeError as err:
            raise ConfigError(f'viewer.host = {self.params.host!r}, viewer.port = '
                              f'{self.params.port}: cannot serve there: {err} (give another '
                              'viewer.port, e.g. --viewer-port or viewer_port:=)') from None
        readers = {'leading': cdr_stamp_ns, 'first_element': first_element_stamp_ns}
        self._stamp_of = {c.topic: readers.get(stamp_kind(c.type)) for c in self.channels}
        for ch in self.channels:
            self.create_subscription(message_class(ch.type), ch.topic,
                                     partial(self._on_message, ch.topic), qos_profile(ch.qos),
                                     raw=True)
        self.url = f'ws://{self.params.host}:{self.server.port}'
        self.get_logger().info(f'serving {len(self.channels)} topics on {self.url} (Foxglove: '
                               f'Open connection -> Foxglove WebSocket -> '
                               f'ws://localhost:{self.server.port})')

    def _on_message(self, topic: str, data: bytes) -> None:
        data = bytes(data)
        self.received += 1
        reader = self._stamp_of[topic]
        stamp = reader(data) if reader is not None else None
        if topic == self._clock_topic and stamp is not None:
            self._clock_ns = stamp
            self.server.broadcast_time(stamp)
        log_time = stamp if stamp else (self._clock_ns or 0)
        latched = self._latched.get(topic)
        if latched is not None:
            with self._lock:
                latched.append((data, log_time))
        self._fox[topic].log(data, log_time=log_time)

    def resend_latched(self, topic: str) -> None:
        """Log the last messages of latched ``topic`` again (a client just subscribed);
        called on the server's thread."""
        latched = self._latched.get(topic)
        if not latched:
            return
        with self._lock:
            kept = list(latched)
        for data, log_time in kept:
            self._fox[topic].log(data, log_time=log_time)

    def close(self) -> None:
        """Stop the server (idempotent)."""
        if not self._stopped:
            self._stopped = True
            self.server.stop()


def main(argv: Sequence[str] | None = None) -> int:
    """Console script ``viewer`` (``ros2 run unicycle_bag viewer --ros-args ...``)."""
    stop = StopSignals()        # SIGINT, SIGTERM: the loop ends at its next turn
    stop.install()
    rclpy.init(args=list(argv) if argv is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    node: ViewerNode | None = None
    status = 0
    try:
        node = ViewerNode()
        executor = EventsExecutor()
        executor.add_node(node)
        never = Future()    # the loop ends on a signal: each turn is at most 0.1 s
        while stop.signum is None and rclpy.ok():
            spin_turn(executor, 'events', never)
    except (ConfigError, ParameterError, ParameterException, MessageDefinitionError) as err:
        print(f'viewer: {err}', file=sys.stderr)
        status = 2
    finally:
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == '__main__':
    sys.exit(main())
