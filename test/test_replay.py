"""replay's pure parts: what it plays (window, filter, remap, /clock), the QoS it offers,
pause/step/rate pacing, and bags cut short (the DDS side: test/test_graph_bag_tools.py)."""

from __future__ import annotations

import importlib.util
import math
import shutil
from pathlib import Path

import pytest

from unicycle_bag.bag_reader import RawTopic, read_raw
from unicycle_bag.bag_writer import QosSpec
from unicycle_bag.replay import main
from unicycle_bag.replay_schedule import (
    PlaybackControl,
    ReplayOptions,
    _parse_remap,
    merged_qos,
    schedule,
)


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    # the bag of unicycle_sim's test_bag_tools (loaded by path: not on sys.path)
    spec = importlib.util.spec_from_file_location(
        '_bag_tools', Path(__file__).resolve().parents[1] / 'src' / 'unicycle_sim' / 'test'
        / 'test_bag_tools.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.make_bag(tmp_path_factory.mktemp('replay'))


def test_schedule_plays_a_window_of_the_chosen_topics_remapped(bag):
    raw = read_raw(bag)
    t0 = raw.messages[0][1]
    opts = ReplayOptions(start=1.0, stop=2.0, topics=frozenset({'/unicycle/imu', '/clock'}),
                         remap={'/unicycle/imu': '/x/imu'})
    items = schedule(raw, opts)
    assert {i.topic for i in items} == {'/x/imu', '/clock'}
    assert all(1e9 <= i.log_ns - t0 <= 2e9 for i in items)
    imu = [d for t, s, d in raw.messages if t == '/unicycle/imu' and 1e9 <= s - t0 <= 2e9]
    assert [i.data for i in items if i.topic == '/x/imu'] == imu
    assert len(imu) == 18 or len(imu) == 19          # 1 s at 18.2 Hz
    # --clock: the recorded /clock is replaced by one from the stamps
    assert not any(i.topic == '/clock' for i in schedule(raw, ReplayOptions(clock=True)))


def test_remap_resolves_relative_names_in_the_namespace():
    assert _parse_remap(['imu:=/a/imu', '/clock:=sim_clock'], '/unicycle') == {
        '/unicycle/imu': '/a/imu', '/clock': '/unicycle/sim_clock'}
    with pytest.raises(ValueError, match='FROM:=TO'):
        _parse_remap(['imu'], '/unicycle')


def test_merged_qos_keeps_reliable_and_transient_local_only_when_every_publisher_has_it():
    tl = QosSpec(durability='transient_local', history='keep_last', depth=1).to_rosbag2()
    vol = QosSpec(reliability='best_effort').to_rosbag2()
    assert merged_qos(RawTopic('/a', 't', '', (tl,))) == QosSpec(
        durability='transient_local', history='keep_last', depth=1)
    assert merged_qos(RawTopic('/a', 't', '', (tl, vol))).durability == 'volatile'
    assert merged_qos(RawTopic('/a', 't', '', (tl, vol))).reliability == 'best_effort'
    assert merged_qos(RawTopic('/a', 't', '', ())) == QosSpec()


def test_rate_pause_and_step_pacing():
    c = PlaybackControl(rate=0.5)
    assert c.due(0, now=100.0) == 0.0                 # first message anchors
    assert c.due(1_000_000_000, now=100.0) == pytest.approx(2.0)   # 1 s at half speed
    c.set_paused(True)
    assert c.due(1_000_000_000, now=101.0) is None    # paused: nothing due
    c.request_step()
    assert c.due(1_000_000_000, now=101.0) == 0.0     # one step due
    c.published(1_000_000_000, now=101.0)
    assert c.due(2_000_000_000, now=101.0) is None    # the step is used up
    c.set_paused(False)
    assert c.due(2_000_000_000, now=150.0) == 0.0     # resumes from where it is
    assert c.due(3_000_000_000, now=150.0) == pytest.approx(2.0)
    fast = PlaybackControl(rate=math.inf)
    assert fast.due(0, 0.0) == 0.0 and fast.due(10**12, 0.0) == 0.0


def test_a_bag_cut_inside_a_record_plays_up_to_the_cut(bag, tmp_path):
    cut = tmp_path / 'cut'
    shutil.copytree(bag, cut)
    mcap = next(cut.glob('*.mcap'))
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) * 2 // 3 + 5])
    full, part = read_raw(bag), read_raw(cut)
    assert not part.complete and 'cut short' in part.problems[0]
    assert 0 < len(part.messages) < len(full.messages)
    assert part.messages == full.messages[:len(part.messages)] or all(
        m in full.messages for m in part.messages)
    (cut / 'metadata.yaml').unlink()           # even without its metadata.yaml
    assert read_raw(cut).messages == part.messages


def test_replay_refuses_bad_options_and_unknown_topics(bag, capsys):
    assert main([str(bag), '--rate', '0']) == 2
    assert main([str(bag), '--topics', 'nope']) == 2
    assert 'not in the bag: /unicycle/nope' in capsys.readouterr().err
    assert main([str(bag.parent / 'missing')]) == 2
