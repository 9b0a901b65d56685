"""BagWriter bags read back by two independent readers; killed and truncated bags."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from unicycle_bag.bag_writer import BagWriter, BagWriterError, TopicSpec
from unicycle_bag.msg_definitions import type_description_hash
from unicycle_bag.recover import recover_bag, recover_main

from bag_samples import NS, PERIOD_NS, TOPICS, step_messages, write_sample_bag

HERE = Path(__file__).resolve().parent


def rosbags_read(path: Path) -> dict[str, list[tuple[int, object]]]:
    """Every message, deserialized by rosbags with types taken from the bag's schemas."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.EMPTY)
    out: dict[str, list[tuple[int, object]]] = {}
    with Reader(path) as reader:
        for conn in reader.connections:
            store.register(get_types_from_msg(conn.msgdef.data, conn.msgtype))
            out[conn.topic] = []
        for conn, t, raw in reader.messages():
            out[conn.topic].append((t, store.deserialize_cdr(raw, conn.msgtype)))
    return out


def test_rosbags_reads_everything_back(tmp_path):
    bag = tmp_path / 'run'
    write_sample_bag(bag, 120)
    msgs = rosbags_read(bag)
    assert set(msgs) == {t.name for t in TOPICS}
    for topic, items in msgs.items():
        assert len(items) == 120, topic
        stamps = [t for t, _ in items]
        assert stamps == [k * PERIOD_NS for k in range(120)], topic
    for k, (t, m) in enumerate(msgs[f'{NS}/truth']):
        assert m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == t
        assert (m.roll, m.heading, m.surface, m.fallen) == (1e-3 * k, -2e-3 * k, 'tile',
                                                            k % 7 == 0)
    assert [m.torque for _, m in msgs[f'{NS}/wheel/torque_cmd']] == [-0.5 * k for k in range(120)]
    assert list(msgs[f'{NS}/joint_states'][5][1].velocity) == [5.0, -5.0]
    assert msgs['/diagnostics'][9][1].status[0].values[0].value == '9'
    assert msgs['/clock'][3][1].clock.nanosec == 3 * PERIOD_NS


def test_metadata_yaml_is_rosbag2_v9(tmp_path):
    bag = tmp_path / 'run'
    write_sample_bag(bag, 30)
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert (info['version'], info['storage_identifier'], info['ros_distro']) == (9, 'mcap', 'jazzy')
    assert info['relative_file_paths'] == ['run_0.mcap'] and (bag / 'run_0.mcap').is_file()
    assert info['message_count'] == 30 * len(TOPICS)
    assert info['duration']['nanoseconds'] == 29 * PERIOD_NS
    assert info['custom_data']['unicycle.bag_state'] == 'closed'
    topics = {e['topic_metadata']['name']: e for e in info['topics_with_message_count']}
    sp = topics[f'{NS}/setpoint']['topic_metadata']
    assert sp['offered_qos_profiles'][0]['durability'] == 'transient_local'
    assert sp['offered_qos_profiles'][0]['reliability'] == 'reliable'
    assert sp['type_description_hash'] == type_description_hash('unicycle_msgs/msg/Setpoint')
    assert all(e['message_count'] == 30 for e in topics.values())


def test_mcap_ros2_decodes_and_file_is_small_chunked(tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    bag = tmp_path / 'run'
    write_sample_bag(bag, 300, chunk_size=8 * 1024)
    with open(bag / 'run_0.mcap', 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header, summary = reader.get_header(), reader.get_summary()
        assert header.profile == 'ros2'
        assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
        assert {c.message_encoding for c in summary.channels.values()} == {'cdr'}
        assert summary.statistics.message_count == 300 * len(TOPICS)
        assert len(summary.chunk_indexes) > 20
        # the first chunk also holds the schemas (full definitions, ~9 KB of text)
        sizes = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
        assert max(c.uncompressed_size for c in sizes[1:]) < 8 * 1024 + 2048
        truth = [m for _, ch, _, m in reader.iter_decoded_messages(topics=[f'{NS}/truth'])]
        assert [round(m.roll * 1000) for m in truth] == list(range(300))
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    assert meta['unicycle_run'] == {'file:/x/robot.yaml': 'robot: {}\n', 'seed': '1'}
    assert 'serialized_metadata' in meta['rosbag2']


def test_reorder_window_writes_in_stamp_order(tmp_path):
    bag = tmp_path / 'run'
    topic = TOPICS[0]
    w = BagWriter(bag, [topic], reorder_window_ns=5 * PERIOD_NS)
    data = step_messages(0)[topic.name]
    order = [0, 2, 1, 3, 5, 4, 6, 9, 7, 8, 10, 11, 12, 13]       # jitter within the window
    for k in order:
        w.write(topic.name, data, k * PERIOD_NS)
    assert w.held_messages > 0
    w.write(topic.name, data, 1 * PERIOD_NS)                      # later than the window
    w.close()
    assert w.late_messages == 1
    stamps = [t for t, _ in rosbags_read(bag)[topic.name]]
    assert len(stamps) == len(order) + 1
    assert stamps[:12] == sorted(stamps[:12])


def test_a_paced_topic_lagging_past_the_window_is_still_written_at_its_stamps(tmp_path):
    """A node off the step path (the robot view's /tf) fell more than the 1 s window behind
    the others in a lockstep run -- tens of milliseconds of wall time -- and its message
    was written at its receipt position, not its stamp: the watermark holds the buffer
    until every paced topic has reached the time being written."""
    clock, truth = TOPICS[5], TOPICS[0]
    bag = tmp_path / 'run'
    w = BagWriter(bag, [clock, truth], reorder_window_ns=5 * PERIOD_NS,
                  paced_topics=[clock.name, truth.name], max_hold_ns=40 * PERIOD_NS)
    msgs = {k: step_messages(k) for k in range(60)}
    for k in range(30):                       # the clock runs 30 steps ahead of the truth
        w.write(clock.name, msgs[k][clock.name], k * PERIOD_NS)
    assert w.held_messages == 30              # nothing written: the truth has not started
    for k in range(30, 60):
        w.write(clock.name, msgs[k][clock.name], k * PERIOD_NS)
        w.write(truth.name, msgs[k - 30][truth.name], (k - 30) * PERIOD_NS)
    w.close()
    assert w.late_messages == 0
    read = rosbags_read(bag)
    assert [t for t, _ in read[truth.name]] == [k * PERIOD_NS for k in range(30)]
    assert [t for t, _ in read[clock.name]] == [k * PERIOD_NS for k in range(60)]


def test_a_paced_topic_gone_quiet_holds_the_buffer_no_longer_than_max_hold(tmp_path):
    clock, truth = TOPICS[5], TOPICS[0]
    w = BagWriter(tmp_path / 'run', [clock, truth], reorder_window_ns=5 * PERIOD_NS,
                  paced_topics=[clock.name, truth.name], max_hold_ns=40 * PERIOD_NS)
    w.write(truth.name, step_messages(0)[truth.name], 0)          # then its node dies
    for k in range(100):
        w.write(clock.name, step_messages(k)[clock.name], k * PERIOD_NS)
    assert w.held_messages == 40              # max_hold of log time, not the whole run
    late = step_messages(1)[truth.name]
    w.write(truth.name, late, 1 * PERIOD_NS)  # back after 99 steps: past the hold
    w.close()
    assert w.late_messages == 1
    with pytest.raises(BagWriterError, match='max_hold_ns'):
        BagWriter(tmp_path / 'b', [clock], reorder_window_ns=10, max_hold_ns=5)
    with pytest.raises(BagWriterError, match='not among'):
        BagWriter(tmp_path / 'c', [clock], paced_topics=['/nope'])


def test_refuses_bad_use(tmp_path):
    (tmp_path / 'full').mkdir()
    (tmp_path / 'full' / 'x').write_text('x')
    with pytest.raises(BagWriterError, match='not empty'):
        BagWriter(tmp_path / 'full', TOPICS)
    with pytest.raises(ValueError, match='fully qualified'):
        TopicSpec('truth', 'unicycle_msgs/msg/PlantTruth')
    w = BagWriter(tmp_path / 'b', TOPICS[:1])
    with pytest.raises(BagWriterError, match='not declared'):
        w.write('/nope', b'\x00\x01\x00\x00', 0)
    with pytest.raises(BagWriterError, match='negative'):
        w.write(TOPICS[0].name, b'\x00\x01\x00\x00', -5)
    w.close()
    w.close()                                                     # idempotent
    with pytest.raises(BagWriterError, match='closed'):
        w.write(TOPICS[0].name, b'', 0)


def counts_from_yaml(bag: Path) -> dict[str, int]:
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    return {e['topic_metadata']['name']: e['message_count']
            for e in info['topics_with_message_count']}


def assert_prefix(msgs: dict[str, list]) -> int:
    """Every topic holds steps 0..m-1 without a gap; returns the smallest m."""
    lengths = []
    for topic, items in msgs.items():
        stamps = [t for t, _ in items]
        assert stamps == [k * PERIOD_NS for k in range(len(stamps))], topic
        lengths.append(len(stamps))
    return min(lengths)


@pytest.mark.graph
def test_killed_writer_leaves_a_readable_bag(tmp_path):
    """SIGKILL a writing process: rosbags and mcap read the bag as it is (no repair)."""
    bag = tmp_path / 'killed'
    env = dict(os.environ,
               PYTHONPATH=os.pathsep.join([str(HERE), os.environ.get('PYTHONPATH', '')]))
    child = subprocess.Popen([sys.executable, str(HERE / 'bag_writer_child.py'), str(bag)],
                             stdout=subprocess.PIPE, text=True, env=env)
    try:
        deadline = time.monotonic() + 30
        for line in child.stdout:                                 # wait for ~200 steps
            if line.strip().isdigit() and int(line) >= 200 or time.monotonic() > deadline:
                break
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait(10)
    written = int(line)
    msgs = rosbags_read(bag)                                      # no recovery needed
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['custom_data']['unicycle.bag_state'] == 'recording'
    m = assert_prefix(msgs)
    # lost at most one 32 KiB chunk (~45 steps of these 7 topics) + the 1 s reorder window
    assert written - m < 45 + 19 + 10, (written, m)
    # metadata.yaml never claims more than the file holds
    for topic, n in counts_from_yaml(bag).items():
        assert n <= len(msgs[topic])
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    with open(bag / 'killed_0.mcap', 'rb') as f:
        n_mcap = sum(1 for _ in make_reader(f, decoder_factories=[DecoderFactory()])
                     .iter_decoded_messages())
    assert n_mcap == sum(len(v) for v in msgs.values())
    # recovery turns it into a closed, indexed bag with the same messages
    report = recover_bag(bag)
    assert report.complete and report.messages == n_mcap
    again = rosbags_read(bag)
    assert {k: len(v) for k, v in again.items()} == {k: len(v) for k, v in msgs.items()}
    assert counts_from_yaml(bag) == {k: len(v) for k, v in msgs.items()}


def test_truncated_file_is_recovered(tmp_path):
    """A file cut anywhere (a kill in the middle of a write) is repaired to a prefix."""
    from rosbags.rosbag2.errors import ReaderError

    src = tmp_path / 'src'
    write_sample_bag(src, 200, chunk_size=4096)
    data = (src / 'src_0.mcap').read_bytes()
    previous = -1
    for cut in np.linspace(300, len(data) - 100, 6).astype(int):
        bag = tmp_path / f'cut{cut}'
        bag.mkdir()
        (bag / 'src_0.mcap').write_bytes(data[:cut])
        (bag / 'metadata.yaml').write_text((src / 'metadata.yaml').read_text())
        with pytest.raises(ReaderError):
            rosbags_read(bag)
        if cut == 300:          # before the first chunk: topics kept, no messages
            assert recover_main([str(bag), '--no-backup']) == 0  # the console script
        else:
            report = recover_bag(bag, keep_original=False)
            assert not report.complete and report.messages > 0
        m = assert_prefix(rosbags_read(bag))
        assert m >= previous
        previous = m
    assert previous > 150


def test_analysis_reads_our_bag(tmp_path):
    from unicycle_bag.bag_reader import load_run, scenario_from_bag

    bag = tmp_path / 'run'
    w = BagWriter(bag, TOPICS)
    scenario_text = (Path(__file__).resolve().parents[3] / 'config' / 'scenarios'
                     / 'default.yaml').read_text()
    w.add_metadata('unicycle_run', {'file:/somewhere/scenarios/default.yaml': scenario_text,
                                    'file:/somewhere/robot.yaml': '/**:\n  ros__parameters: {}\n'})
    for k in range(150):
        for topic, data in step_messages(k).items():
            w.write(topic, data, k * PERIOD_NS)
    w.close()
    run = load_run(bag)
    k = np.arange(150)
    assert run.steps == 150 and np.allclose(run.t, k * PERIOD_NS * 1e-9)
    assert np.allclose(run.truth['roll'], 1e-3 * k)
    assert np.array_equal(run.truth['fallen'], k % 7 == 0)
    assert np.allclose(run.wheel_torque_cmd, -0.5 * k)
    assert np.allclose(run.imu['roll_rate'], 0.25 * k)
    assert (np.allclose(run.joints['wheel_speed'], k)
            and np.allclose(run.joints['turntable_speed'], -k))
    assert np.allclose(run.setpoint_wheel_speed, 3.3)
    assert run.metadata['file:/somewhere/robot.yaml'].startswith('/**')
    scenario = scenario_from_bag(run)
    assert (scenario is not None and scenario.name == 'default'
            and scenario.raw_text == scenario_text)


def test_the_run_report_record_round_trips_through_the_bag_reader(tmp_path):
    from unicycle_bag.bag_reader import read_run_report
    from unicycle_scenario.bag_format import RUN_REPORT_KEY, RUN_REPORT_METADATA_NAME
    from unicycle_scenario.report import RunReport

    from bag_samples import write_sample_bag

    plain = write_sample_bag(tmp_path / 'plain', 3)
    assert read_run_report(plain.directory) is None
    report = RunReport('complete', exit_code=0, steps=3, sim_time=0.1, wall_time=0.05,
                       real_time_factor=2.0, participants=('commander', 'recorder'),
                       verdicts={'fall_time': None})
    writer = write_sample_bag(tmp_path / 'with_report', 3, close=False)
    writer.add_metadata(RUN_REPORT_METADATA_NAME, {RUN_REPORT_KEY: report.to_yaml()})
    writer.close()
    assert read_run_report(writer.directory) == report


def _read_both(bag: Path) -> tuple[int, int]:
    """Messages of a bag read as it is by rosbags and by mcap-ros2 (no recovery)."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    n_rosbags = sum(len(v) for v in rosbags_read(bag).values())
    with open(next(bag.glob('*.mcap')), 'rb') as f:
        n_mcap = sum(1 for _ in make_reader(f, decoder_factories=[DecoderFactory()])
                     .iter_decoded_messages())
    return n_rosbags, n_mcap


def test_every_prefix_of_a_bag_with_late_stamps_reads_in_both_readers(tmp_path):
    """A killed realtime recorder left a bag rosbags refused ("Unindexed MCAP messages are
    not in timestamp order"): statuses stamped at their event (0) and foreign stamps from
    the past arrived after newer data.  The file is now in log-time order at every
    checkpoint: a copy taken while writing (what a kill leaves) reads in both readers."""
    import shutil
    bag = tmp_path / 'live'
    w = BagWriter(bag, TOPICS, chunk_size=2048)
    first, second = TOPICS[0].name, TOPICS[1].name
    snapshots = []
    for k in range(400):
        for topic, data in step_messages(k).items():
            w.write(topic, data, 1_800_000_000 * 10**9 + k * PERIOD_NS)   # ROS time
        if k % 7 == 0:                                       # a status stamped 0
            w.write(first, step_messages(0)[first], 0)
        if k % 11 == 0:                                      # a stamp from 30 s ago
            w.write(second, step_messages(k)[second], max(0, (k - 546) * PERIOD_NS))
        if k % 50 == 25:
            snap = tmp_path / f'snap{k}'
            snap.mkdir()
            for f in bag.iterdir():
                shutil.copy(f, snap / f.name.replace('live', f'snap{k}'))
            (snap / 'metadata.yaml').write_text((bag / 'metadata.yaml').read_text()
                                                .replace('live_0.mcap', f'snap{k}_0.mcap'))
            snapshots.append(snap)
    assert w.late_messages > 0
    w.close()
    counts = [_read_both(s) for s in snapshots]
    for n_rosbags, n_mcap in counts:
        assert n_rosbags == n_mcap > 0
    assert [c[0] for c in counts] == sorted(c[0] for c in counts)   # prefixes grow
    assert sum(_read_both(bag)) == 2 * sum(w.message_counts.values())
