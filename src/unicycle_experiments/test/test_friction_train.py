"""``friction_train``: a bag recorded from a short in-process baseline run in, a weights file
that the ``nn`` law loads and a training-curve PNG out."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest
from rclpy.serialization import serialize_message

from unicycle_bag.bag_writer import BagWriter, TopicSpec
from unicycle_experiments.friction_train import main
from unicycle_friction.compensator import CompensatorParams, FrictionCompensator
from unicycle_friction.neural import load_weights
from unicycle_model.config import load_paramset, load_robot_params
from unicycle_model.conventions import TURNTABLE_JOINT, WHEEL_JOINT
from unicycle_scenario import topics as T
from unicycle_scenario.locate import default_params_files, find_scenario
from unicycle_scenario.spec import load_scenario
from unicycle_sim.inprocess import run_inprocess

REPO = Path(__file__).resolve().parents[3]


def _stamp(msg, ns: int):
    msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10**9, ns % 10**9
    return msg


def record_baseline_bag(path: Path, seconds: float = 8.0) -> Path:
    """An in-process run of the speed_steps scenario (baseline law, eq 2.14) written as a
    bag of the graph's topics (the recorder's format, :class:`BagWriter`)."""
    from sensor_msgs.msg import Imu, JointState

    from unicycle_msgs.msg import PlantTruth, TorqueCommand

    files = default_params_files(REPO / 'config')
    scenario = dataclasses.replace(load_scenario(find_scenario('speed_steps',
                                                               REPO / 'config' / 'scenarios')),
                                   duration=seconds)
    run = run_inprocess(files, scenario)
    names = {k: T.resolve(k) for k in (T.TRUTH, T.IMU, T.JOINT_STATES, T.LATERAL_TORQUE_GS,
                                       T.TURNTABLE_TORQUE_CMD)}
    types = {T.TRUTH: 'unicycle_msgs/msg/PlantTruth', T.IMU: 'sensor_msgs/msg/Imu',
             T.JOINT_STATES: 'sensor_msgs/msg/JointState',
             T.LATERAL_TORQUE_GS: 'unicycle_msgs/msg/TorqueCommand',
             T.TURNTABLE_TORQUE_CMD: 'unicycle_msgs/msg/TorqueCommand'}
    with BagWriter(path, [TopicSpec(names[k], types[k]) for k in names]) as writer:
        for k, ns in enumerate(run.stamps_ns):
            truth = _stamp(PlantTruth(), ns)
            for f in dataclasses.fields(run.truth[k]):
                setattr(truth, f.name, getattr(run.truth[k], f.name))
            m = run.measurements[k]
            imu = _stamp(Imu(), ns)
            imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z = (
                m.roll_rate, m.pitch_rate, m.yaw_rate)
            js = _stamp(JointState(), ns)
            js.name = [WHEEL_JOINT, TURNTABLE_JOINT]
            js.velocity = [m.wheel_speed, m.turntable_speed]
            gs, cmd = _stamp(TorqueCommand(), ns), _stamp(TorqueCommand(), ns)
            gs.torque, cmd.torque = run.gamma_gs[k], run.turntable_torque[k]
            for key, msg in ((T.TRUTH, truth), (T.IMU, imu), (T.JOINT_STATES, js),
                             (T.LATERAL_TORQUE_GS, gs), (T.TURNTABLE_TORQUE_CMD, cmd)):
                writer.write(names[key], serialize_message(msg), ns)
    return path


@pytest.fixture(scope='module')
def bag(tmp_path_factory) -> Path:
    return record_baseline_bag(tmp_path_factory.mktemp('ft') / 'bag')


def test_friction_train_writes_weights_the_nn_law_loads_and_a_plot(bag, tmp_path, capsys):
    out = tmp_path / 'w.yaml'
    code = main([str(bag), '-o', str(out), '--epochs', '4', '--hidden', '4', '--prune', '0.05',
                 '--prune-epochs', '2'])
    text = capsys.readouterr().out
    assert code == 0, text
    assert re.search(r'bag: \d{3} samples', text)
    rows = [line.split() for line in text.splitlines() if re.match(r'\s+\d+\s+(init|train|'
                                                                     r'pruned|retrain)', line)]
    assert [r[1] for r in rows] == ['init'] + ['train'] * 4 + ['pruned'] + ['retrain'] * 2
    zero = float(next(line.split()[2] for line in text.splitlines() if 'F_hat=0' in line))
    assert float(rows[-1][2]) < float(rows[0][2]) and float(rows[-1][2]) < zero  # it learns
    w = load_weights(out)
    assert w.inputs == ('yaw_rate', 'wheel_speed', 'torque_gs')
    assert w.metadata['made_by'].startswith('friction_train') and 'bag' in w.metadata['bags']
    assert out.with_suffix('.png').stat().st_size > 10_000
    files = default_params_files(REPO / 'config')
    params = load_paramset(files, '/unicycle/friction_compensator', CompensatorParams,
                           'friction', {'friction.method': 'nn',
                                        'friction.nn_weights_file': str(out)})
    comp = FrictionCompensator(params, 25.0, 0.5, load_robot_params(files))
    assert comp.law.net.inputs == w.inputs  # type: ignore[attr-defined]


def test_friction_train_refuses_bad_arguments_and_unreadable_bags(tmp_path, capsys):
    assert main([str(tmp_path / 'none'), '-o', str(tmp_path / 'w.yaml')]) == 2
    assert 'none' in capsys.readouterr().err
    assert main([str(tmp_path), '-o', str(tmp_path / 'w.yaml'), '--inputs', 'speed']) == 2
    assert 'speed' in capsys.readouterr().err
    assert not (tmp_path / 'w.yaml').exists()
