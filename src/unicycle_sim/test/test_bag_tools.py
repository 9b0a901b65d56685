"""redrive, rerun and compare on bags the test records itself (in process, no DDS).

The bag is written by :func:`unicycle_sim.rerun.record_inprocess` with the messages
the graph's nodes publish; the graph test ``test/test_graph_bag_tools.py`` runs the same
checks on a bag of the real node graph.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from unicycle_analysis.compare import compare, first_divergence
from unicycle_bag.bag_reader import load_run, read_run_metadata
from unicycle_bag.bag_writer import BagWriter, TopicSpec
from unicycle_model.config import ConfigError
from unicycle_model.timebase import period_ns
from unicycle_scenario.locate import default_params_files
from unicycle_sim import redrive as redrive_mod
from unicycle_sim.bag_run import NotOurBagError, parse_overrides, run_from_files
from unicycle_sim.redrive import NODES, redrive
from unicycle_sim.rerun import record_inprocess, rerun

SCENARIO = """
name: bagtools
description: short run with a heading step and a sideways push
duration: 6.0
seed: 3
initial: {wheel_speed: 3.3, heading_deg: 0.0, roll_deg: 0.0, pitch_deg: 0.0}
setpoints:
  - {t: 1.0, heading_deg: 15.0}
disturbances:
  - {t: 2.5, kind: push, lateral_force: 60.0, height: 0.9, duration: 0.15}
criteria:
  no_fall: true
  settling_time: 1.0
"""
#: k = 0 ... ceil(6 s / period)
STEPS = math.ceil(6e9 / period_ns(18.2)) + 1


def make_bag(tmp: Path, scenario_text: str = SCENARIO) -> Path:
    """Record the scenario in process into ``tmp/bag`` (returns the bag)."""
    tmp.mkdir(parents=True, exist_ok=True)
    scen = tmp / 'bagtools.yaml'
    scen.write_text(scenario_text, encoding='utf-8')
    bag = tmp / 'bag'
    record_inprocess(run_from_files(default_params_files(), scen), bag)
    return bag


@pytest.fixture(scope='module')
def bag(tmp_path_factory) -> Path:
    return make_bag(tmp_path_factory.mktemp('bagtools'))


@pytest.mark.parametrize('node', list(NODES))
def test_redrive_with_the_bag_s_own_parameters_is_bit_identical(bag, node):
    result = redrive(bag, node)
    assert len(result.stamps_ns) == STEPS
    assert result.identical(), result.table()
    # the channels carry the run, not zeros: the comparison is not vacuous
    torque = result.channels[0]
    assert np.nanmax(np.abs(torque.recorded)) > 1e-3


def test_redrive_sees_a_changed_gain_and_writes_a_table_and_a_plot(bag, tmp_path, capsys):
    result = redrive(bag, 'friction_compensator', ['friction.mrac.gain=2.0'])
    assert not result.identical()
    first = result.first_difference()
    assert first is not None and first[1].endswith('turntable/torque_cmd.torque')
    out = tmp_path / 'rd'
    code = redrive_mod.main([str(bag), '--node', 'lateral_controller', '--set',
                             'lateral.law=feedback_lti', '--out', str(out)])
    assert code == 0
    text = (out / 'redrive.txt').read_text()
    assert 'lateral_controller:lateral.law=feedback_lti' in text
    assert 'first difference' in text
    assert (out / 'redrive.png').stat().st_size > 10_000


def test_redrive_without_overrides_fails_when_the_recorded_commands_differ(bag, tmp_path):
    """A bag whose recorded command differs from what the core computes: exit status 1."""
    from rosbags.rosbag2 import Reader
    changed = tmp_path / 'changed'
    with Reader(bag) as reader:
        specs = {c.topic: TopicSpec(c.topic, c.msgtype) for c in reader.connections}
        with BagWriter(changed, list(specs.values())) as writer:
            writer.add_metadata('unicycle_run', read_run_metadata(bag))
            for i, (conn, t, raw) in enumerate(reader.messages()):
                raw = bytes(raw)
                if conn.topic.endswith('wheel/torque_cmd') and i > 200 and i < 400:
                    # ... float64 torque, bool saturated, 7 bytes padding, uint64 run_id:
                    # flip the torque's least significant bit
                    pos = len(raw) - 24
                    raw = raw[:pos] + bytes([raw[pos] ^ 1]) + raw[pos + 1:] if pos > 12 \
                        else raw
                writer.write(conn.topic, raw, t)
    res = redrive(changed, 'longitudinal_controller')
    assert not res.identical()
    assert redrive_mod.main([str(changed), '--node', 'longitudinal_controller']) == 1


def test_overrides_go_to_every_node_that_has_the_parameter(bag):
    files = default_params_files()
    over = parse_overrides(['robot.actuators.yaw_torque_limit=2.0', 'lateral.law=lti_lqg',
                            'plant:plant.noise=false'], files)
    assert over['lateral_controller'] == {'robot.actuators.yaw_torque_limit': 2.0,
                                          'lateral.law': 'lti_lqg'}
    assert over['friction_compensator'] == {'robot.actuators.yaw_torque_limit': 2.0}
    assert over['plant']['plant.noise'] is False
    with pytest.raises(ConfigError, match='no node has parameter'):
        parse_overrides(['lateral.nope=1'], files)
    with pytest.raises(ConfigError, match='unknown node'):
        parse_overrides(['nobody:lateral.law=1'], files)


def test_rerun_without_overrides_reproduces_the_bag_bit_for_bit(bag, tmp_path):
    res = rerun(bag, out=tmp_path / 'again')
    assert res.divergence is None
    assert res.steps == STEPS


def test_rerun_with_overrides_is_a_what_if_bag_linked_to_its_parent(bag, tmp_path):
    res = rerun(bag, ['friction.method=none', 'friction.turntable_model=false'],
                out=tmp_path / 'whatif')
    assert res.divergence is not None          # no compensation: another run
    meta = read_run_metadata(res.bag)
    assert meta['parent_bag'] == str(bag.resolve())
    assert meta['overrides'] == ('friction_compensator:friction.method=none; '
                                 'friction_compensator:friction.turntable_model=False')
    # the what-if bag carries its overrides in its scenario: it re-runs by itself
    again = rerun(res.bag, out=tmp_path / 'whatif_again')
    assert again.divergence is None
    run = load_run(res.bag)
    assert np.all(run.friction['friction_estimate'] == 0.0)


def test_compare_names_the_first_divergence_and_tables_the_deltas(bag, tmp_path):
    whatif = rerun(bag, ['lateral.q_heading=4.0'], out=tmp_path / 'gain').bag
    div = first_divergence(bag, whatif)
    assert div is not None
    # the changed node's output diverges first; the trajectory one step later
    assert div.topic == '/unicycle/lateral/torque_gs' and div.field == 'torque'
    truth = first_divergence(bag, whatif, topics=['truth'])
    assert truth is not None and truth.stamp_ns == div.stamp_ns + period_ns(18.2)
    png = tmp_path / 'cmp.png'
    text = compare([bag, whatif], png)
    assert f'first divergence at step {div.step}' in text and 'lateral/torque_gs torque' in text
    assert 'max |roll|' in text and 'Δ' in text
    assert png.stat().st_size > 20_000
    assert first_divergence(bag, bag) is None


def _strip_metadata(bag: Path, out: Path) -> Path:
    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        specs = [TopicSpec(c.topic, c.msgtype) for c in reader.connections]
        with BagWriter(out, specs) as writer:
            for conn, t, raw in reader.messages():
                writer.write(conn.topic, bytes(raw), t)
    return out


def test_a_foreign_bag_compares_but_redrive_and_rerun_refuse_it_by_name(bag, tmp_path):
    foreign = _strip_metadata(bag, tmp_path / 'foreign')
    with pytest.raises(NotOurBagError, match="redrive needs the bag's 'unicycle_run'"):
        redrive(foreign, 'lateral_controller')
    with pytest.raises(NotOurBagError, match="rerun needs the bag's 'unicycle_run'"):
        rerun(foreign)
    assert redrive_mod.main([str(foreign), '--node', 'lateral_controller']) == 2
    assert first_divergence(bag, foreign) is None
    assert 'identical on every simulated topic' in compare([bag, foreign])


def test_rerun_refuses_a_realtime_bag(bag, tmp_path):
    rt = tmp_path / 'rt'
    shutil.copytree(bag, rt)
    meta = read_run_metadata(bag)
    meta['mode'] = 'realtime'
    shutil.rmtree(rt)
    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        specs = [TopicSpec(c.topic, c.msgtype) for c in reader.connections]
        with BagWriter(rt, specs) as writer:
            writer.add_metadata('unicycle_run', meta)
            for conn, t, raw in reader.messages():
                writer.write(conn.topic, bytes(raw), t)
    with pytest.raises(NotOurBagError, match='rerun needs a lockstep run'):
        rerun(rt)
    res = redrive(rt, 'lateral_controller')      # realtime: newest setpoint <= t_k
    assert any('realtime bag' in w for w in res.warnings)
    assert res.identical()     # the commander's setpoints carry the step's own stamp here
    assert yaml.safe_load((rt / 'metadata.yaml').read_text())


def test_analyze_draws_thesis_figure_sets_by_name(bag, tmp_path, capsys):
    from unicycle_analysis import cli
    from unicycle_analysis.figures import FIGURES
    out = tmp_path / 'figs'
    assert cli.main([str(bag), '--no-png', '--figure', 'fig3_16', '--figure', 'fig4_15',
                     '--figure-dir', str(out)]) == 0
    for name in ('fig3_16', 'fig4_15'):
        assert (out / f'{name}.png').stat().st_size > 30_000
    assert [p.ylabel for p in FIGURES['fig3_16'].panels][:5] == [
        'roll rate [deg/s]', 'roll [deg]', 'yaw rate [deg/s]', 'friction [N m]',
        'tracking error [deg/s]']
    assert [p.ylabel for p in FIGURES['fig4_15'].panels] == [
        'wheel speed [rad/s]', 'Omegadot/Omega [1/s]', 'roll [deg]', 'scheduled gains']
    with pytest.raises(SystemExit):
        cli.main([str(bag), '--no-png', '--figure', 'fig9_99'])


def test_redrive_adds_the_scheduled_gains_to_the_chapter_4_figures(bag, tmp_path):
    result = redrive(bag, 'lateral_controller')
    gains = result.internals
    assert sorted(gains) == sorted(f'gain.{n}' for n in
                                   ('K_roll_rate', 'K_roll', 'K_yaw_rate', 'K_heading',
                                    'K_integrator'))
    assert all(np.all(np.isfinite(v)) for v in gains.values())
    paths = redrive_mod.redrive_figures(result, ['fig4_13'], tmp_path)
    assert paths[0].stat().st_size > 30_000


def test_csv_has_one_file_per_topic_with_si_units_and_exact_values(bag, tmp_path):
    import csv

    from unicycle_analysis.csv_export import export_csv
    files = {p.name: p for p in export_csv(bag, tmp_path / 'csv')}
    assert {'unicycle.truth.csv', 'unicycle.imu.csv', 'unicycle.wheel.torque_cmd.csv',
            'unicycle.friction.state.csv', 'clock.csv'} <= set(files)
    with open(files['unicycle.truth.csv'], newline='') as f:
        rows = list(csv.reader(f))
    head = rows[0]
    for col in ('log_time [ns]', 't [s]', 'roll [rad]', 'yaw_rate [rad/s]', 'x [m]',
                'yaw_friction_torque [N*m]', 'fallen', 'surface'):
        assert col in head, col
    run = load_run(bag)
    roll = np.array([float(r[head.index('roll [rad]')]) for r in rows[1:]])
    assert np.array_equal(roll, run.truth['roll'])          # exact, not rounded
    with open(files['unicycle.imu.csv'], newline='') as f:
        imu_head = next(csv.reader(f))
    assert 'angular_velocity.z [rad/s]' in imu_head
    with open(files['unicycle.wheel.torque_cmd.csv'], newline='') as f:
        assert 'torque [N*m]' in next(csv.reader(f))


def test_the_foxglove_layout_plots_fields_that_our_bags_have(bag):
    """config/foxglove_layout.json: every plotted path names a recorded topic and one of its
    message's fields; every panel of the layout tree is configured."""
    import json

    from unicycle_analysis.messages import flatten
    from unicycle_bag.bag_reader import read_bag
    from unicycle_scenario.locate import config_dir
    doc = json.loads((config_dir() / 'foxglove_layout.json').read_text())
    data = read_bag(bag)
    fields = {t: {k for k, _ in flatten(msgs[0][1])} for t, msgs in data.messages.items()
              if msgs}
    paths = [p['value'] for cfg in doc['configById'].values() for p in cfg.get('paths', [])]
    assert len(paths) >= 12
    for path in paths:
        topic = max((t for t in fields if path.startswith(t + '.')), key=len, default=None)
        assert topic is not None, path
        assert path[len(topic) + 1:] in fields[topic], path
    covered = {p.split('.')[0] for p in paths}
    for wanted in ('/unicycle/truth', '/unicycle/setpoint', '/unicycle/wheel/torque_cmd',
                   '/unicycle/turntable/torque_cmd', '/unicycle/friction/state'):
        assert wanted in covered

    def leaves(node):
        if isinstance(node, str):
            return [node]
        return leaves(node['first']) + leaves(node['second'])
    assert sorted(leaves(doc['layout'])) == sorted(doc['configById'])
    # the 3D panel: the robot from /robot_description posed by /tf, the markers and the
    # odometry, all in the bag; it follows a frame the bag's /tf carries
    three = doc['configById']['3D!robot']
    assert set(three['topics']) <= set(data.messages)
    assert {'/robot_description', '/unicycle/markers'} <= set(three['topics'])
    frames = {tr.child_frame_id for _t, m in data.messages['/tf'][:1] for tr in m.transforms}
    assert three['followTf'] in frames and three['layers']['grid']['frameId'] == 'odom'


def _string_bag(path: Path, texts: list[str]) -> Path:
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String
    with BagWriter(path, [TopicSpec('/chatter', 'std_msgs/msg/String')]) as writer:
        for i, text in enumerate(texts):
            writer.write('/chatter', serialize_message(String(data=text)), i * 10**8)
    return path


def test_bags_of_other_graphs_compare_on_their_common_topics_replay_and_export(tmp_path):
    from unicycle_analysis.csv_export import export_csv
    from unicycle_bag.bag_reader import read_raw
    from unicycle_bag.replay_schedule import ReplayOptions, schedule
    a = _string_bag(tmp_path / 'a', ['x', 'y', 'z'])
    b = _string_bag(tmp_path / 'b', ['x', 'y', 'w'])
    text = compare([a, b])
    assert 'no metrics or time histories' in text
    assert "first divergence at step 2 (t = 0.200000 s), /chatter data: 'z' vs 'w'" in text
    assert 'identical on 1 common topics' in compare([a, a])
    assert [i.data for i in schedule(read_raw(a), ReplayOptions())] == \
        [d for _, _, d in read_raw(a).messages]
    (csv_file,) = export_csv(a, tmp_path / 'csv')
    assert csv_file.read_text().splitlines()[1:] == ['0,0.0,x', '100000000,0.1,y',
                                                      '200000000,0.2,z']
    with pytest.raises(NotOurBagError, match='redrive'):
        redrive(a, 'lateral_controller')


def test_rerun_plays_recorded_operator_setpoints(bag, tmp_path):
    """A run whose setpoints did not come from the scenario (an operator turned at 2 s):
    with --setpoints recorded the re-run reproduces it; with the scenario's timeline it
    diverges at the first changed setpoint."""
    from rclpy.serialization import deserialize_message, serialize_message
    from rosbags.rosbag2 import Reader

    from unicycle_msgs.msg import Setpoint as SetpointMsg
    first = rerun(bag, ['lateral.q_heading=2.0'], out=tmp_path / 'base')   # a run to edit
    operated = tmp_path / 'operated'
    with Reader(first.bag) as reader:
        specs = [TopicSpec(c.topic, c.msgtype) for c in reader.connections]
        with BagWriter(operated, specs) as writer:
            writer.add_metadata('unicycle_run', read_run_metadata(first.bag))
            for conn, t, raw in reader.messages():
                raw = bytes(raw)
                if conn.topic == '/unicycle/setpoint' and t >= 2_000_000_000:
                    msg = deserialize_message(raw, SetpointMsg)
                    msg.heading = -0.3
                    raw = serialize_message(msg)
                writer.write(conn.topic, raw, t)
    # the edited bag is not a consistent run: re-simulate it with the operator's setpoints
    whatif = rerun(operated, out=tmp_path / 'op_rerun', setpoints='recorded')
    div = first_divergence(operated, whatif.bag, topics=['setpoint'])
    assert div is None                                    # the operator's setpoints, replayed
    run = load_run(whatif.bag)
    late = run.t >= 2.0
    assert np.all(run.setpoint_heading[late] == -0.3)
    assert abs(run.truth['heading'][-1] + 0.3) < abs(run.truth['heading'][-1] - 0.26)
    scen = rerun(operated, out=tmp_path / 'sc_rerun')
    assert scen.divergence is not None and scen.divergence.topic == '/unicycle/setpoint'
    assert scen.divergence.stamp_ns >= 2_000_000_000


def test_a_bag_older_than_the_code_redrives_with_the_missing_parameters_filled_in(bag,
                                                                                 tmp_path,
                                                                                 capsys):
    """A bag whose friction.yaml predates friction.baseline_c: refused naming the parameter
    and the remedy; --fill-missing takes it from the current config (same value here)."""
    from rosbags.rosbag2 import Reader
    meta = read_run_metadata(bag)
    key = next(k for k in meta if k.startswith('file:') and k.endswith('friction.yaml'))
    meta[key] = '\n'.join(line for line in meta[key].splitlines() if 'baseline_c' not in line)
    old = tmp_path / 'old'
    with Reader(bag) as reader:
        specs = [TopicSpec(c.topic, c.msgtype) for c in reader.connections]
        with BagWriter(old, specs) as writer:
            writer.add_metadata('unicycle_run', meta)
            for conn, t, raw in reader.messages():
                writer.write(conn.topic, bytes(raw), t)
    with pytest.raises(ConfigError, match='missing parameter friction.baseline_c'):
        redrive(old, 'friction_compensator')
    assert redrive_mod.main([str(old), '--node', 'friction_compensator']) == 2
    assert '--fill-missing' in capsys.readouterr().err
    res = redrive(old, 'friction_compensator', fill_from=default_params_files())
    assert res.identical(), res.table()
    assert redrive_mod.main([str(old), '--node', 'friction_compensator',
                             '--fill-missing']) == 0


def _with_run_id(bag: Path, out: Path, run_id: int, flip_torque: bool = False) -> Path:
    """A copy of ``bag`` whose messages of our types carry ``run_id`` (their last field);
    ``flip_torque``: also one bit of one wheel torque."""
    import struct

    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        specs = {c.topic: TopicSpec(c.topic, c.msgtype) for c in reader.connections}
        ours = {c.topic for c in reader.connections if c.msgtype.startswith('unicycle_msgs/')}
        with BagWriter(out, list(specs.values())) as writer:
            writer.add_metadata('unicycle_run', read_run_metadata(bag))
            flipped = False
            for conn, t, raw in reader.messages():
                raw = bytes(raw)
                if conn.topic in ours:
                    raw = raw[:-8] + struct.pack('<Q', run_id)
                if flip_torque and not flipped and conn.topic.endswith('wheel/torque_cmd'):
                    pos = len(raw) - 24            # float64 torque, bool, pad, uint64 run_id
                    raw, flipped = raw[:pos] + bytes([raw[pos] ^ 1]) + raw[pos + 1:], True
                writer.write(conn.topic, raw, t)
    return out


def test_two_runs_differing_only_in_their_run_id_compare_and_digest_alike(bag, tmp_path):
    """The run id is a run's identity, not its content: ``compare`` and
    ``tools/bag_digest.py`` leave it out -- and still see a one-bit torque change."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        'bag_digest', Path(__file__).resolve().parents[3] / 'tools' / 'bag_digest.py')
    digest = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(digest)
    a = _with_run_id(bag, tmp_path / 'a', 12345)
    b = _with_run_id(bag, tmp_path / 'b', 2**62 + 7)
    c = _with_run_id(bag, tmp_path / 'c', 12345, flip_torque=True)
    assert first_divergence(a, b) is None
    assert digest.digests(a) == digest.digests(b)
    div = first_divergence(a, c)
    assert div is not None and div.topic.endswith('wheel/torque_cmd') and div.field == 'torque'
    da, dc = digest.digests(a), digest.digests(c)
    assert [t for t in da if da[t] != dc[t]] == ['/unicycle/wheel/torque_cmd']
