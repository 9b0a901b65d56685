"""The recorder node over real DDS (own domain, localhost): stamps, QoS, clean close."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from unicycle_lockstep.cdr import stamp_ns

pytestmark = pytest.mark.graph
DOMAIN = 77
PERIOD_NS = 54_945_055


def domain() -> int:
    """This test's ROS domain (shifted by ``UNICYCLE_TEST_DOMAIN_OFFSET``)."""
    return DOMAIN + int(os.environ.get('UNICYCLE_TEST_DOMAIN_OFFSET', '0'))


def recorder_env() -> dict[str, str]:
    return dict(os.environ, ROS_DOMAIN_ID=str(domain()), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')


def start_recorder(bag: Path, topics: list[str] | None, extra: list[str] = ()) -> subprocess.Popen:
    """``topics=None``: no ``recorder.topics`` (the graph's topics)."""
    listed = [] if topics is None else \
        ['-p', f'recorder.topics:=[{",".join(repr(t) for t in topics)}]']
    args = [sys.executable, '-m', 'unicycle_bag.recorder_node', '--ros-args',
            '-r', '__ns:=/unicycle', '-p', f'recorder.output_dir:={bag}', *listed, *extra]
    return subprocess.Popen(args, env=recorder_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def wait_recorder_matched(node, topics: list[str], pubs: list, timeout: float = 20.0) -> None:
    """Until the recorder's readiness status on ``/diagnostics`` reports a matched publisher
    on each of ``topics`` and each of ``pubs`` has matched a subscription."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor

    from unicycle_lockstep.readiness import MATCHED_KEY, parse_matched
    from unicycle_ros.qos import DIAGNOSTICS_QOS

    seen: dict[str, int] = {}

    def on_status(msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name.endswith('recorder'):
                for kv in status.values:
                    if kv.key == MATCHED_KEY:
                        seen.clear()
                        seen.update(parse_matched(kv.value))

    sub = node.create_subscription(DiagnosticArray, '/diagnostics', on_status, DIAGNOSTICS_QOS)
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    deadline = time.monotonic() + timeout
    try:
        while not (all(seen.get(f'sub {t}', 0) >= 1 for t in topics)
                   and all(p.get_subscription_count() >= 1 for p in pubs)):
            assert time.monotonic() < deadline, f'recorder did not match: {seen}'
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.remove_node(node)
        executor.shutdown()
        node.destroy_subscription(sub)


def acked(*pubs, timeout: float = 10.0) -> None:
    """Until every matched reader has acknowledged everything each of ``pubs`` (reliable)
    has published: the samples are in the recorder's reader, which drains it on SIGINT."""
    from rclpy.duration import Duration
    for pub in pubs:
        assert pub.wait_for_all_acked(Duration(seconds=timeout)), \
            f'{pub.topic_name}: not acknowledged within {timeout} s'


def test_recorder_records_stamped_messages_and_closes_on_sigint(tmp_path, monkeypatch):
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String

    from unicycle_msgs.msg import PlantTruth, Setpoint

    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    scenario = tmp_path / 'scn.yaml'
    scenario.write_text('name: x\n')
    bag = tmp_path / 'bag'
    rec = start_recorder(bag, ['truth:unicycle_msgs/msg/PlantTruth',
                               'setpoint:unicycle_msgs/msg/Setpoint:transient_local',
                               '/clock:rosgraph_msgs/msg/Clock', 'chatter:std_msgs/msg/String'],
                         ['-p', f'recorder.metadata_files:=[{str(scenario)!r}]',
                          '-p', "recorder.run_info:=['seed=5']"])
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain())
    try:
        node = rclpy.create_node('feeder', namespace='/unicycle', context=ctx)
        reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        pub_truth = node.create_publisher(PlantTruth, 'truth', reliable)
        pub_sp = node.create_publisher(Setpoint, 'setpoint', latched)
        pub_clock = node.create_publisher(Clock, '/clock', reliable)
        pub_chat = node.create_publisher(String, 'chatter', reliable)
        sp = Setpoint(wheel_speed=3.3)
        pub_sp.publish(sp)                        # before the recorder matched: latched
        # both sides matched: the recorder's readiness status says its subscriptions see
        # our publishers (a writer that matched a reader the reader has not yet matched
        # sends samples it only gets by repair, late: 16 truths a second behind)
        wait_recorder_matched(node, ['/unicycle/truth', '/unicycle/setpoint', '/clock',
                                     '/unicycle/chatter'],
                              [pub_truth, pub_sp, pub_clock, pub_chat])
        # ... and the latched setpoint delivered: the next one (k = 10) evicts it from the
        # depth-1 history, and a reader that matched but has not fetched it yet never will
        assert pub_sp.wait_for_all_acked(Duration(seconds=10)), 'latched setpoint not acked'
        for k in range(1, 101):
            ns = k * PERIOD_NS
            clock = Clock()
            clock.clock.sec, clock.clock.nanosec = ns // 10**9, ns % 10**9
            truth = PlantTruth(roll=k * 1e-3)
            truth.header.stamp = clock.clock
            pub_clock.publish(clock)
            pub_truth.publish(truth)
            if k % 10 == 0:
                sp = Setpoint(wheel_speed=3.3 + k * 0.01)
                sp.header.stamp = clock.clock
                pub_sp.publish(sp)
            if k == 50:
                pub_chat.publish(String(data='no stamp here'))
            # every 20 steps, all of them in the recorder's reader before the next /clock
            # goes out: a truth then lies inside its log window (2 s simulated, 36 steps)
            # whatever the machine's speed (a fixed publishing pace let a loaded machine
            # log a truth 44 steps late).  An acknowledgement waits for the writer's
            # heartbeat (seconds), so not every step.
            if k % 20 == 0:
                acked(pub_clock, pub_truth, pub_sp, pub_chat)
    finally:
        rec.send_signal(signal.SIGINT)
        out, _ = rec.communicate(timeout=20)
        rclpy.try_shutdown(context=ctx)
    assert rec.returncode == 0, out
    assert 'bag closed' in out

    import yaml
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['custom_data']['unicycle.bag_state'] == 'closed'
    store = get_typestore(Stores.EMPTY)
    got: dict[str, list] = {}
    with Reader(bag) as reader:
        topics = {c.topic for c in reader.connections}
        assert topics == {'/unicycle/truth', '/unicycle/setpoint', '/clock', '/unicycle/chatter'}
        for c in reader.connections:
            store.register(get_types_from_msg(c.msgdef.data, c.msgtype))
        for c, t, raw in reader.messages():
            got.setdefault(c.topic, []).append((t, store.deserialize_cdr(raw, c.msgtype), raw))
    truth = got['/unicycle/truth']
    assert [t for t, _, _ in truth] == [k * PERIOD_NS for k in range(1, 101)]
    assert [round(m.roll * 1e3) for _, m, _ in truth] == list(range(1, 101))
    assert [t for t, _, _ in got['/clock']] == [k * PERIOD_NS for k in range(1, 101)]
    sps = got['/unicycle/setpoint']
    assert len(sps) == 11 and sps[0][0] == 0            # the latched one, stamp 0
    assert all(t == stamp_ns(raw) for t, _, raw in sps)
    # a message without a leading stamp gets the receive time on the graph's clock (the
    # newest /clock: sent at k = 50), not the wall clock, which would stretch the bag
    (t_chat, m_chat, _), = got['/unicycle/chatter']
    assert m_chat.data == 'no stamp here' and 40 * PERIOD_NS <= t_chat <= 60 * PERIOD_NS

    from mcap.reader import make_reader
    with open(bag / 'bag_0.mcap', 'rb') as f:
        meta = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    run = meta['unicycle_run']
    assert run[f'file:{scenario.resolve()}'] == 'name: x\n' and run['seed'] == '5'


def test_recorder_keeps_every_distinct_foreign_message_and_a_byte_identical_repeat_once(
        tmp_path, monkeypatch):
    """The recorder kept one message per (topic, stamp): of 300 ``ros2 topic pub``-style
    messages (all stamped 0) about 56 survived.  Now distinct messages are all recorded,
    in the order received; a byte-identical repeat (a lockstep re-delivery) once."""
    import rclpy
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    from unicycle_msgs.msg import TorqueCommand

    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    bag = tmp_path / 'bag'
    # keep_all on both sides (reliable): the burst below is delivered whole, at whatever
    # pace the recorder takes it (its default keep_last 100 needed a publisher pace)
    rec = start_recorder(bag, ['wheel/torque_cmd:unicycle_msgs/msg/TorqueCommand:keep_all'])
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain())
    try:
        node = rclpy.create_node('foreign', namespace='/unicycle', context=ctx)
        pub = node.create_publisher(TorqueCommand, 'wheel/torque_cmd',
                                    QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                                               history=HistoryPolicy.KEEP_ALL))
        wait_recorder_matched(node, ['/unicycle/wheel/torque_cmd'], [pub])
        for i in range(300):                      # distinct, all stamped 0
            pub.publish(TorqueCommand(torque=0.001 * i))
        repeat = TorqueCommand(torque=-1.0)
        repeat.header.stamp.sec = 7
        for _ in range(3):                        # one message delivered three times
            pub.publish(repeat)
        acked(pub)
    finally:
        rec.send_signal(signal.SIGINT)
        out, _ = rec.communicate(timeout=20)
        rclpy.try_shutdown(context=ctx)
    assert rec.returncode == 0, out
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    store = get_typestore(Stores.EMPTY)
    with Reader(bag) as reader:
        for c in reader.connections:
            store.register(get_types_from_msg(c.msgdef.data, c.msgtype))
        torques = [store.deserialize_cdr(raw, c.msgtype).torque
                   for c, _t, raw in reader.messages()]
    assert torques == [0.001 * i for i in range(300)] + [-1.0]
    assert '2 byte-identical repeats' in out


def test_bad_parameter_stops_start_up_naming_it(tmp_path):
    rec = start_recorder(tmp_path / 'bag', ['truth:unicycle_msgs/msg/PlantTruth:latched'])
    out, _ = rec.communicate(timeout=30)
    assert rec.returncode == 2
    assert 'recorder.topics' in out and 'latched' in out
    assert not (tmp_path / 'bag').exists()


def test_recorder_records_the_graph_s_topics_and_stores_the_time_source_s_report(tmp_path):
    """Without ``recorder.topics`` the recorder subscribes to every topic of the graph; the
    run report on /diagnostics goes into the bag's run report record at close."""
    import rclpy
    import yaml
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    from unicycle_bag.bag_reader import read_run_report
    from unicycle_scenario.graph import DEFAULT_GRAPH
    from unicycle_scenario.report import RunReport
    from unicycle_scenario.topics import resolve

    bag = tmp_path / 'bag'
    rec = start_recorder(bag, None)
    report = RunReport('complete', exit_code=0, steps=7, sim_time=0.3, wall_time=0.1,
                       real_time_factor=3.0, participants=('commander',))
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain())
    try:
        node = rclpy.create_node('plant', namespace='/unicycle', context=ctx)
        from unicycle_ros.qos import DIAGNOSTICS_QOS
        pub = node.create_publisher(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        deadline = time.monotonic() + 20
        while pub.get_subscription_count() == 0:
            assert time.monotonic() < deadline, 'recorder did not subscribe'
            time.sleep(0.05)
        for text in (RunReport('stepping').to_yaml(), report.to_yaml()):
            msg = DiagnosticArray(status=[DiagnosticStatus(
                name='plant: run', values=[KeyValue(key='run_report', value=text)])])
            pub.publish(msg)
            acked(pub)      # in the recorder's reader (by repair if it matched us late)
    finally:
        rec.send_signal(signal.SIGINT)
        out, _ = rec.communicate(timeout=20)
        rclpy.try_shutdown(context=ctx)
    assert rec.returncode == 0, out
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    topics = [e['topic_metadata']['name'] for e in info['topics_with_message_count']]
    assert sorted(topics) == sorted(resolve(t) for t in DEFAULT_GRAPH.topics())
    assert read_run_report(bag) == report


def test_two_recorders_started_with_the_default_output_get_two_bags(tmp_path):
    """A second ``ros2 run unicycle_bringup recorder`` refused the fixed default
    ``runs/launch/bag`` (and the plant then waited 30 s for it)."""
    graph_yaml = Path(__file__).resolve().parents[3] / 'config' / 'graph.yaml'
    args = [sys.executable, '-m', 'unicycle_bag.recorder_node', '--ros-args',
            '-r', '__ns:=/unicycle', '--params-file', str(graph_yaml)]
    recs = [subprocess.Popen(args, env=recorder_env(), cwd=tmp_path, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True) for _ in range(2)]
    try:
        deadline = time.monotonic() + 30
        while len(list((tmp_path / 'runs').glob('recorder-*/bag/metadata.yaml'))) < 2:
            assert time.monotonic() < deadline and all(r.poll() is None for r in recs), \
                [r.poll() for r in recs]
            time.sleep(0.05)
    finally:
        for r in recs:
            r.send_signal(signal.SIGINT)
        outs = [r.communicate(timeout=20)[0] for r in recs]
    assert [r.returncode for r in recs] == [0, 0], outs
