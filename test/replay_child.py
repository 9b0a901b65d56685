"""Subscriber process of the replay test: records what it receives, byte for byte.

``python replay_child.py [--steps N] [--expect M] OUT.pkl SECONDS TOPIC=TYPE[:transient_local]
...``: subscribes (raw, reliable, keep-all) to each topic; after SECONDS without a new message
(or 120 s; with ``--expect M``: SECONDS after the M-th message, so that an extra one is still
seen, or 600 s -- the count, not the machine's speed, ends the wait) writes
``{'messages': {topic: [bytes, ...]}, 'typed': {topic: [bytes, ...]}}``
to OUT.pkl, ``typed`` being ``serialize_message(deserialize_message(bytes))`` of each
message (the typed message as rclpy sees it, for a comparison that does not rest on the
raw bytes).  ``--steps N``: call the replay's ``/replay/step`` service N times first (the
replay was started paused).
"""

import importlib
import pickle
import sys
import time

import rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message


def main() -> int:
    args = sys.argv[1:]
    steps = 0
    expect = 0
    while args[0] in ('--steps', '--expect'):
        if args[0] == '--steps':
            steps = int(args[1])
        else:
            expect = int(args[1])
        args = args[2:]
    out, quiet = args[0], float(args[1])
    rclpy.init()
    node = rclpy.create_node('replay_listener')
    got: dict[str, list[bytes]] = {}
    typed: dict[str, list[bytes]] = {}
    classes = {}
    last = {'t': time.monotonic(), 'any': False}
    for spec in args[2:]:
        topic, _, rest = spec.partition('=')
        type_name, _, durability = rest.partition(':')
        pkg, _, name = type_name.split('/')
        cls = getattr(importlib.import_module(f'{pkg}.msg'), name)
        classes[topic] = cls
        got[topic] = []
        typed[topic] = []
        qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL,
                         depth=100, durability=DurabilityPolicy.TRANSIENT_LOCAL
                         if durability == 'transient_local' else DurabilityPolicy.VOLATILE)

        def take(data, topic=topic):
            got[topic].append(bytes(data))
            typed[topic].append(serialize_message(deserialize_message(data, classes[topic])))
            last['t'], last['any'] = time.monotonic(), True
        node.create_subscription(cls, topic, take, qos, raw=True)
    print('listening', flush=True)
    if steps:
        from std_srvs.srv import Trigger
        client = node.create_client(Trigger, '/replay/step')
        client.wait_for_service(timeout_sec=30.0)
        for _ in range(steps):
            future = client.call_async(Trigger.Request())
            rclpy.spin_until_future_complete(node, future, timeout_sec=10.0)
            end = time.monotonic() + 0.3
            while time.monotonic() < end:
                rclpy.spin_once(node, timeout_sec=0.05)
    start = time.monotonic()
    while rclpy.ok():
        rclpy.spin_once(node, timeout_sec=0.05)
        now = time.monotonic()
        if expect:
            if (sum(map(len, got.values())) >= expect and now - last['t'] > quiet) \
                    or now - start > 600:
                break
        elif (last['any'] and now - last['t'] > quiet) or now - start > 120:
            break
    with open(out, 'wb') as f:
        pickle.dump({'messages': got, 'typed': typed}, f)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
