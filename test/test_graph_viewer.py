"""The live viewer over real DDS and a real WebSocket: what a Foxglove client is served.

A protocol client (:mod:`unicycle_bag.viewer_client`, ``websockets``, subprotocol
``foxglove.sdk.v1``) connects to the viewer of a ``make run`` graph (the runner with
``--viewer``, lockstep paced at real time, as ``make teleop`` runs it) and subscribes to
every channel.  It must be offered every topic of the graph in its ROS 2 encodings (CDR
messages, the ``ros2msg`` schema that rosbags decodes the bytes with), the latched robot
description, and ``/tf`` at the step rate on the messages' own clock: every step's
frames, 18.2 per simulated second, the same stamps as the bag's.  The run with the viewer
records the same bag as one without (it is no participant and publishes nothing).
"""

from __future__ import annotations

import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from unicycle_bag.msg_definitions import message_definition
from unicycle_bag.viewer_client import capture
from unicycle_scenario import topics as T
from unicycle_scenario.graph import DEFAULT_GRAPH
from unicycle_viz.frames import BASE_FOOTPRINT, ODOM

from graph_helpers import REPO, offset_domain, short_straight

pytestmark = pytest.mark.graph
DOMAIN = 102
STEP_NS = 54_945_055
#: simulated seconds the client must see /tf for
WATCH_S = 3.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return int(s.getsockname()[1])


def _run(scenario: Path, runs: Path, domain: int, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, '-m', 'unicycle_bringup.run_cli', '--scenario', str(scenario),
         '--runs-dir', str(runs), '--domain-id', str(domain), *extra], cwd=REPO,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _decoder(channel: dict):
    """A CDR decoder built from the channel's advertised schema alone (rosbags)."""
    store = get_typestore(Stores.EMPTY)
    name = channel['schemaName']
    text = channel['schema']
    types = {}
    for i, part in enumerate(text.split('=' * 80)):
        lines = part.strip().splitlines()
        if i == 0:
            types.update(get_types_from_msg(part, name))
        elif lines and lines[0].startswith('MSG: '):
            sub = lines[0][5:].strip()
            sub = sub if '/msg/' in sub else sub.replace('/', '/msg/')
            types.update(get_types_from_msg('\n'.join(lines[1:]), sub))
    store.register(types)
    return lambda raw: store.deserialize_cdr(raw, name)


def _tf_stamps(messages, decode) -> list[int]:
    """Stamps [ns] of the odom -> base_footprint transform (the truth's), one per message."""
    out = []
    for raw in messages:
        for tr in decode(raw).transforms:
            if tr.header.frame_id == ODOM and tr.child_frame_id == BASE_FOOTPRINT:
                out.append(tr.header.stamp.sec * 10**9 + tr.header.stamp.nanosec)
    return out


def _bag_tf_stamps(bag: Path) -> list[int]:
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic == T.TF]
        out = []
        for conn, _t, raw in reader.messages(connections=conns):
            for tr in reader.deserialize(raw, conn.msgtype).transforms:
                if tr.header.frame_id == ODOM and tr.child_frame_id == BASE_FOOTPRINT:
                    out.append(tr.header.stamp.sec * 10**9 + tr.header.stamp.nanosec)
    return out


def _digests(bag: Path) -> dict:
    sys.path.insert(0, str(REPO / 'tools'))
    try:
        from bag_digest import SIMULATED, digests
    finally:
        sys.path.pop(0)
    return digests(bag, (*SIMULATED, T.TF))


def test_viewer_serves_the_graph_in_ros2_encodings_and_tf_at_the_step_rate(tmp_path):
    domain = offset_domain(DOMAIN)
    port = _free_port()
    scenario = short_straight(tmp_path, 'viewer_short', 8.0)
    runner = _run(scenario, tmp_path / 'view', domain, '--viewer', '--viewer-port', str(port),
                  '--pace', '1.0')
    try:
        def enough(seen) -> bool:
            tf = seen.messages.get(T.TF, [])
            return len(tf) > WATCH_S * 18.2 + 20
        seen = capture(f'ws://127.0.0.1:{port}', seconds=90.0, connect_timeout=60.0,
                       done=enough)
        # a client that joins seconds after the description was published (the first one
        # saw WATCH_S of stepping) still gets it: the viewer sends latched topics again
        late = capture(f'ws://127.0.0.1:{port}', seconds=30.0, connect_timeout=10.0,
                       done=lambda c: bool(c.messages.get(T.ROBOT_DESCRIPTION)))
        out, _ = runner.communicate(timeout=120)
    finally:
        if runner.poll() is None:
            runner.kill()
    assert runner.returncode == 0, out
    assert seen.subprotocol == 'foxglove.sdk.v1'
    # every topic of the graph, in its ROS 2 encodings, with the bags' schema
    wanted = {T.resolve(t): ty for t, ty, _q in DEFAULT_GRAPH.recorded_topics()}
    assert set(seen.channels) == set(wanted)
    for topic, ch in seen.channels.items():
        assert (ch['encoding'], ch['schemaEncoding'], ch['schemaName']) == \
            ('cdr', 'ros2msg', wanted[topic]), topic
        assert ch['schema'] == message_definition(wanted[topic]), topic
    # the latched robot description, to the first client and to the late one
    for client in (seen, late):
        (urdf,) = [raw for _t, raw in client.messages[T.ROBOT_DESCRIPTION]]
        assert '<robot' in _decoder(seen.channels[T.ROBOT_DESCRIPTION])(urdf).data
    assert seen.messages.get(T.TF_STATIC)
    # /tf: every step's frames, on the step grid, 18.2 per simulated second
    stamps = np.array(sorted(set(_tf_stamps([raw for _t, raw in seen.messages[T.TF]],
                                            _decoder(seen.channels[T.TF])))))
    assert len(stamps) > WATCH_S * 18.2
    assert np.all(stamps % STEP_NS == 0)
    steps = np.diff(stamps) // STEP_NS
    assert np.all(steps == 1), f'steps missing between received /tf: {np.flatnonzero(steps > 1)}'
    first = int(np.ceil(stamps[0] / 1e9))
    last = int(np.floor(stamps[-1] / 1e9))
    per_second = [int(np.sum((stamps >= s * 10**9) & (stamps < (s + 1) * 10**9)))
                  for s in range(first, last)]
    assert per_second and all(n in (18, 19) for n in per_second), per_second
    rate = (len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-9)
    assert rate == pytest.approx(1e9 / STEP_NS, rel=1e-6)
    # the same stamps as the bag's over what the client saw
    (run_dir,) = (tmp_path / 'view').iterdir()
    in_bag = np.array(sorted(_bag_tf_stamps(run_dir / 'bag')))
    window = in_bag[(in_bag >= stamps[0]) & (in_bag <= stamps[-1])]
    assert np.array_equal(window, stamps)
    # the server's time followed /clock: simulated time on the step grid
    assert seen.times and all(t % STEP_NS == 0 for t in seen.times)
    # the same bag as without the viewer (flat out, not paced: lockstep is deterministic)
    plain = _run(scenario, tmp_path / 'plain', domain)
    out, _ = plain.communicate(timeout=120)
    assert plain.returncode == 0, out
    (plain_dir,) = (tmp_path / 'plain').iterdir()
    viewed = _digests(run_dir / 'bag')
    assert viewed[T.TF][0] > 0
    assert viewed == _digests(plain_dir / 'bag')


def test_a_taken_viewer_port_stops_the_run_before_anything_starts(tmp_path):
    from unicycle_bringup import run_cli

    with socket.socket() as taken:
        taken.bind(('127.0.0.1', 0))
        taken.listen()
        port = taken.getsockname()[1]
        code = run_cli.main(['--scenario', 'straight', '--viewer', '--viewer-port', str(port),
                             '--runs-dir', str(tmp_path)])
    assert code == 2
    assert not any(tmp_path.iterdir())                  # no run directory: nothing started
