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


@pytest.fixture(scope='module')
def node(tmp_path_factory):
    # start from the pre-chapter-3 compensator (config/friction.yaml's default is the MRAC
    # since issue 9): a later params file pins baseline without the turntable layer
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
