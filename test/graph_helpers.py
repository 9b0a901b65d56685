"""Helpers of the graph tests."""

import os
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / 'config'


#: added to every test's ROS_DOMAIN_ID, so that two test sessions on one machine (two
#: checkouts, CI beside a developer) do not hear each other: ``UNICYCLE_TEST_DOMAIN_OFFSET``.
DOMAIN_OFFSET = int(os.environ.get('UNICYCLE_TEST_DOMAIN_OFFSET', '0'))


def offset_domain(domain: int) -> int:
    """The ROS domain of a test that asks for ``domain`` (plus :data:`DOMAIN_OFFSET`)."""
    out = domain + DOMAIN_OFFSET
    if not 0 <= out <= 232:
        raise ValueError(f'ROS_DOMAIN_ID {out} (test domain {domain} + '
                         f'UNICYCLE_TEST_DOMAIN_OFFSET {DOMAIN_OFFSET}) is outside [0, 232]')
    return out


def graph_env(domain: int) -> dict[str, str]:
    """Environment of one test's graph: its own domain, localhost discovery."""
    return {'ROS_DOMAIN_ID': str(offset_domain(domain)),
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}


def bag_truth(bag_dir) -> np.ndarray:
    """``/unicycle/truth`` of a bag, read with rosbags: rows (stamp [ns], roll, pitch,
    heading, roll rate, yaw rate, wheel speed, turntable speed, x, y)."""
    with AnyReader([Path(bag_dir)]) as reader:
        conns = [c for c in reader.connections if c.topic == '/unicycle/truth']
        rows = []
        for conn, _stamp, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, conn.msgtype)
            rows.append((m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, m.roll, m.pitch,
                         m.heading, m.roll_rate, m.yaw_rate, m.wheel_speed, m.turntable_speed,
                         m.x, m.y))
    return np.array(rows, dtype=float)


def inprocess_truth(run) -> np.ndarray:
    """The same rows from an in-process run."""
    return np.array([(s, t.roll, t.pitch, t.heading, t.roll_rate, t.yaw_rate, t.wheel_speed,
                      t.turntable_speed, t.x, t.y)
                     for s, t in zip(run.stamps_ns, run.truth)], dtype=float)
