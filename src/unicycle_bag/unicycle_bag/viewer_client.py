"""A Foxglove WebSocket protocol client: what a viewer server advertises, and its messages.

``python -m unicycle_bag.viewer_client [ws://localhost:8765] [--seconds 5]`` prints the
channels the server advertises (topic, encoding, schema name and encoding) and how many
messages of each arrived, with their rate on the messages' own clock (simulated time in
lockstep) -- a check that the live viewer (:mod:`unicycle_bag.viewer_node`) is up and
serves the graph.  :func:`capture` is the same as a function (tests, ``make bench``).

The protocol (Foxglove WebSocket protocol, subprotocol ``foxglove.sdk.v1``, or the older
``foxglove.websocket.v1``): the server sends ``serverInfo`` and ``advertise`` as JSON
text; the client sends ``{"op": "subscribe", "subscriptions": [{"id", "channelId"}]}``;
each message then arrives as a binary frame: opcode ``0x01``, the subscription id
(uint32), the log time [ns] (uint64), the payload (here CDR); opcode ``0x02`` is the
server's time [ns] (uint64).  Little-endian.  Needs ``websockets``; no ROS import.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import struct
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

__all__ = ['SUBPROTOCOLS', 'Capture', 'capture', 'main']

#: subprotocols offered, preferred first (the SDK speaks both)
SUBPROTOCOLS = ('foxglove.sdk.v1', 'foxglove.websocket.v1')
_MESSAGE_DATA, _TIME = 0x01, 0x02


@dataclass
class Capture:
    """What a client saw.

    :param subprotocol: the subprotocol the server chose
    :param server_info: the ``serverInfo`` message
    :param channels: advertised channels by topic (``id``, ``topic``, ``encoding``,
        ``schemaName``, ``schema``, ``schemaEncoding``)
    :param messages: per topic, ``(log time [ns], payload)`` in arrival order
    :param times: the server's time messages [ns]
    """

    subprotocol: str | None = None
    server_info: dict[str, Any] = field(default_factory=dict)
    channels: dict[str, dict[str, Any]] = field(default_factory=dict)
    messages: dict[str, list[tuple[int, bytes]]] = field(default_factory=dict)
    times: list[int] = field(default_factory=list)

    def rate(self, topic: str) -> float:
        """Messages per second of the messages' own clock (log times), NaN for fewer than
        two messages."""
        stamps = sorted({t for t, _ in self.messages.get(topic, [])})
        if len(stamps) < 2 or stamps[-1] == stamps[0]:
            return float('nan')
        return (len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-9)


async def _capture(url: str, seconds: float, connect_timeout: float,
                   done: Callable[[Capture], bool] | None,
                   stop: threading.Event | None) -> Capture:
    import websockets
    from websockets.typing import Subprotocol

    out = Capture()
    deadline = time.monotonic() + connect_timeout
    while True:
        try:
            ws = await websockets.connect(url, subprotocols=[Subprotocol(p) for p in SUBPROTOCOLS],
                                          max_size=None, open_timeout=connect_timeout)
            break
        except (OSError, websockets.exceptions.InvalidHandshake):
            if time.monotonic() > deadline:
                raise ConnectionError(f'{url}: no Foxglove WebSocket server answered within '
                                      f'{connect_timeout:g} s') from None
            await asyncio.sleep(0.1)
    by_sub: dict[int, str] = {}
    end = time.monotonic() + seconds
    async with ws:
        out.subprotocol = ws.subprotocol
        while time.monotonic() < end and not (stop is not None and stop.is_set()):
            try:
                frame = await asyncio.wait_for(ws.recv(), timeout=0.1)
            except TimeoutError:
                continue
            except websockets.exceptions.ConnectionClosed:
                break
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg.get('op') == 'serverInfo':
                    out.server_info = msg
                elif msg.get('op') == 'advertise':
                    subs = []
                    for ch in msg['channels']:
                        out.channels[ch['topic']] = ch
                        sub = len(by_sub) + 1
                        by_sub[sub] = ch['topic']
                        subs.append({'id': sub, 'channelId': ch['id']})
                    await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))
                continue
            if frame[0] == _MESSAGE_DATA:
                sub, log_time = struct.unpack_from('<IQ', frame, 1)
                out.messages.setdefault(by_sub[sub], []).append((log_time, bytes(frame[13:])))
            elif frame[0] == _TIME:
                out.times.append(struct.unpack_from('<Q', frame, 1)[0])
            if done is not None and done(out):
                break
    return out


def capture(url: str = 'ws://localhost:8765', seconds: float = 5.0,
            connect_timeout: float = 30.0, done: Callable[[Capture], bool] | None = None,
            stop: threading.Event | None = None) -> Capture:
    """Connect to a Foxglove WebSocket server, subscribe to every channel it advertises,
    and collect what arrives.

    :param url: the server
    :param seconds: how long to listen [s wall] at most
    :param connect_timeout: how long to keep trying to connect [s wall]
    :param done: called after each message; ``True`` ends the capture early
    :param stop: set from another thread to end the capture
    :raises ConnectionError: when no server answered in time
    """
    return asyncio.run(_capture(url, seconds, connect_timeout, done, stop))


def main(argv: list[str] | None = None) -> int:
    """Console entry: print the channels and the message counts; exit 1 when no server."""
    ap = argparse.ArgumentParser(description=(__doc__ or '').splitlines()[0])
    ap.add_argument('url', nargs='?', default='ws://localhost:8765')
    ap.add_argument('--seconds', type=float, default=5.0, help='how long to listen [s]')
    args = ap.parse_args(argv)
    try:
        seen = capture(args.url, args.seconds, connect_timeout=5.0)
    except ConnectionError as err:
        print(f'viewer_client: {err}', file=sys.stderr)
        return 1
    print(f'{args.url}: subprotocol {seen.subprotocol}, server '
          f'{seen.server_info.get("name", "?")!r}, {len(seen.channels)} channels')
    for topic, ch in sorted(seen.channels.items()):
        n = len(seen.messages.get(topic, []))
        print(f'  {topic:32s} {ch["schemaName"]:36s} {ch["encoding"]}/{ch["schemaEncoding"]}'
              f'  {n:6d} messages, {seen.rate(topic):7.2f} /s (message time)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
