"""The compensator node's live ``friction.*`` changes reach the law (no graph, no traffic)."""

import os
from pathlib import Path

import pytest
import rclpy
from rclpy.parameter import Parameter

from unicycle_friction.compensator import BaselineCompensation, NoCompensation
from unicycle_friction.compensator_node import FrictionCompensatorNode

CONFIG = Path(__file__).resolve().parents[3] / 'config'
DOMAIN = 94


def built(outputs):
    """compute's outputs with the deferred ones built (step_node publishes them so)."""
    return [(pub, msg() if callable(msg) else msg) for pub, msg in outputs]


@pytest.fixture(scope='module')
def node(tmp_path_factory):
    # start from the pre-chapter-3 compensator (config/friction.yaml's default is the
    # chapter-3 MRAC): a later params file pins baseline without the turntable layer
    pin = tmp_path_factory.mktemp('params') / 'friction_baseline.yaml'
    pin.write_text('/**/friction_compensator:\n  ros__parameters:\n    friction:\n'
                   '      method: baseline\n      turntable_model: false\n')
    files = [*(CONFIG / f for f in ('robot.yaml', 'graph.yaml', 'friction.yaml')), pin]
    args = ['--ros-args', '-r', '__ns:=/frictionlawtest',
            *[a for f in files for a in ('--params-file', str(f))]]
    domain = DOMAIN + int(os.environ.get('UNICYCLE_TEST_DOMAIN_OFFSET', '0'))
    rclpy.init(args=args, domain_id=domain)
    try:
        n = FrictionCompensatorNode()
        try:
            yield n
        finally:
            n.destroy_node()
    finally:
        rclpy.try_shutdown()


def test_live_method_change_switches_the_law(node):
    assert node.core.params.method == 'baseline' and type(node.core.law) is BaselineCompensation
    assert node.set_parameters([Parameter('friction.method', value='none')])[0].successful
    assert node.core.params.method == 'none' and type(node.core.law) is NoCompensation
    assert node.set_parameters([Parameter('friction.method', value='baseline')])[0].successful
    assert type(node.core.law) is BaselineCompensation


def test_live_gain_change_reaches_the_running_law(node):
    law = node.core.law
    assert node.set_parameters([Parameter('friction.baseline_c', value=2.0)])[0].successful
    assert node.core.law is law and node.core.estimates() == [2.0]


def test_unregistered_method_is_refused_and_the_law_kept(node):
    law = node.core.law
    result = node.set_parameters([Parameter('friction.method', value='mrac')])[0]
    assert not result.successful and "'mrac' is not allowed" in result.reason
    assert node.core.law is law


def test_mrac_state_carries_method_fixes_estimates_and_refusals_go_to_diagnostics(node):
    from types import SimpleNamespace

    from unicycle_model.signals import Measurement
    published = []
    node.diagnose = lambda level, message, stamp_ns, **kw: published.append((level, message))
    assert node.set_parameters([Parameter('friction.method', value='mrac_turntable'),
                                Parameter('friction.turntable_model', value=True)])[0].successful
    meas = Measurement(0.0, 0.0, 0.05, 0.0, 0.0, 3.3, 0.0)
    gs = {'gamma_gs': SimpleNamespace(torque=0.01)}
    node.compute(0, meas, None, gs)
    (_, cmd), (_, state) = built(node.compute(1, meas, None, gs))
    assert state.method == 'mrac_turntable'
    assert 'error_reset(z=1)' in state.fixes and 'turntable_model(adaptive c_t)' in state.fixes
    assert list(state.parameter_names) == node.core.estimate_names
    assert state.parameters[0] > 0.0 and state.tracking_error == state.tracking_error
    bad = Measurement(0.0, 0.0, float('nan'), 0.0, 0.0, 3.3, 0.0)
    before = node.core.estimates()
    (_, cmd2), (_, state2) = built(node.compute(2, bad, None, gs))
    assert cmd2.torque == cmd.torque and node.core.estimates() == before
    assert published and 'non-finite measurement' in published[-1][1]
    assert node.set_parameters([Parameter('friction.method', value='baseline'),
                                Parameter('friction.turntable_model', value=False)])[0].successful


def test_dither_outside_its_bound_is_refused_live(node):
    result = node.set_parameters([Parameter('friction.mrac.dither_a', value=2.5)])[0]
    assert not result.successful and '1 - beta <= a <= 1 + beta' in result.reason


def test_diverging_estimate_is_reported_on_diagnostics(node):
    from types import SimpleNamespace

    from unicycle_model.signals import Measurement
    from unicycle_ros.node import OK, WARN
    published = []
    node.diagnose = lambda level, message, stamp_ns, **kw: published.append((level, message))
    assert node.set_parameters([Parameter('friction.method', value='mrac_yaw'),
                                Parameter('friction.mrac.max_estimate', value=0.5)]
                               )[0].successful
    gs = {'gamma_gs': SimpleNamespace(torque=0.0)}
    node.compute(0, Measurement(0.0, 0.0, 0.05, 0.0, 0.0, 3.3, 0.0), None, gs)
    assert published[-1][0] == WARN and 'diverging' in published[-1][1]  # 5.5/3.3 > 0.5
    assert node.set_parameters([Parameter('friction.mrac.max_estimate', value=20.0)]
                               )[0].successful
    node.compute(1, Measurement(0.0, 0.0, 0.05, 0.0, 0.0, 3.3, 0.0), None, gs)
    assert published[-1][0] == OK
    assert node.set_parameters([Parameter('friction.method', value='baseline')])[0].successful


def test_a_failing_step_holds_its_outputs_and_a_failing_late_output_spares_the_command(
        node, monkeypatch):
    """``SensorStepNode._on_step``: a core that raises is reported and the last outputs go
    out again; ``friction/state``, built after the command is out, may fail alone."""
    from types import SimpleNamespace

    from unicycle_model.signals import Measurement
    from unicycle_ros.node import ERROR
    from unicycle_scenario import topics as T

    sent = []
    for attr, name in (('_cmd_pub', 'cmd'), ('_state_pub', 'state')):
        monkeypatch.setattr(node, attr, SimpleNamespace(
            publish=lambda msg, name=name: sent.append((name, msg))))
    diags = []
    monkeypatch.setattr(node, 'diagnose',
                        lambda level, message, stamp_ns, **kw: diags.append((level, message)))
    meas = Measurement(0.0, 0.0, 0.05, 0.0, 0.0, 3.3, 0.0)
    monkeypatch.setattr(node, '_measurement', lambda stamp_ns, imu, js: meas)
    got = {T.IMU: None, T.JOINT_STATES: None, 'gamma_gs': SimpleNamespace(torque=0.01)}
    node._on_step(0, got)
    assert [n for n, _ in sent] == ['cmd', 'state'] and not diags
    first = list(sent)

    def boom(*_args):
        raise RuntimeError('boom')
    monkeypatch.setattr(node.core, 'step', boom)
    node._on_step(54_945_055, got)
    assert diags[-1][0] == ERROR and 'step failed' in diags[-1][1] and 'boom' in diags[-1][1]
    assert sent[2:] == first                      # the last outputs, unchanged
    monkeypatch.undo()
    for attr, name in (('_cmd_pub', 'cmd'), ('_state_pub', 'state')):
        monkeypatch.setattr(node, attr, SimpleNamespace(
            publish=lambda msg, name=name: sent.append((name, msg))))
    monkeypatch.setattr(node, 'diagnose',
                        lambda level, message, stamp_ns, **kw: diags.append((level, message)))
    monkeypatch.setattr(node, '_measurement', lambda stamp_ns, imu, js: meas)
    monkeypatch.setattr(node.core, 'estimates', boom)
    del sent[:]
    node._on_step(2 * 54_945_055, got)
    assert [n for n, _ in sent] == ['cmd']        # the command went out; the state failed
    assert diags[-1][0] == ERROR and 'step output failed' in diags[-1][1]
