"""Declaring parameter sets on a real rclpy node: descriptors, refusals, live changes."""

import os
from dataclasses import dataclass

import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from unicycle_model.paramset import ParameterError, ParamSet, param
from unicycle_ros.params import declare_params

pytestmark = pytest.mark.graph   # a real rclpy context and node: a DDS participant


@dataclass(frozen=True)
class Gains(ParamSet):
    gain: float = param('N*m/rad', 0.0, 10.0, doc='a gain', source='test', read_only=False)
    law: str = param('', doc='a law', source='test', choices=('a', 'b'), read_only=False)
    order: int = param('', 1, 4, doc='an order', source='test')
    on: bool = param('', doc='a switch', source='test', default=True, read_only=False)


@pytest.fixture(scope='module', autouse=True)
def ros():
    with pytest.MonkeyPatch.context() as env:    # restored when the module is done
        if 'ROS_AUTOMATIC_DISCOVERY_RANGE' not in os.environ:
            env.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        rclpy.init(args=['--ros-args', '-r', '__ns:=/paramtest'],
                   domain_id=int(os.environ.get('UNICYCLE_TEST_DOMAIN', '91'))
                   + int(os.environ.get('UNICYCLE_TEST_DOMAIN_OFFSET', '0')))
        try:
            yield
        finally:
            rclpy.try_shutdown()


_count = [0]


def node_with(**values):
    _count[0] += 1
    overrides = [Parameter(f'g.{k}', value=v) for k, v in values.items()]
    return Node(f'params_test_{_count[0]}', parameter_overrides=overrides)


def test_values_descriptors_and_int_for_float():
    node = node_with(gain=2, law='a', order=3)  # 2 written as an integer
    try:
        p = declare_params(node, Gains, 'g')
        assert p.value == Gains(gain=2.0, law='a', order=3)
        assert node.get_parameter('g.gain').type_ == Parameter.Type.DOUBLE
        desc = node.describe_parameter('g.gain')
        assert 'N*m/rad' in desc.description and 'source: test' in desc.description
        assert desc.floating_point_range[0].to_value == 10.0 and not desc.read_only
        assert node.describe_parameter('g.order').read_only
    finally:
        node.destroy_node()


def test_missing_parameter_names_it():
    node = node_with(gain=1.0, law='a')
    try:
        with pytest.raises(ParameterError, match=r'missing parameter g\.order'):
            declare_params(node, Gains, 'g')
    finally:
        node.destroy_node()


def test_out_of_range_names_parameter_value_and_range():
    node = node_with(gain=11.5, law='a', order=2)
    try:
        with pytest.raises(ParameterError,
                           match=r'g\.gain = 11\.5 is out of range \[0\.0, 10\.0\]'):
            declare_params(node, Gains, 'g')
    finally:
        node.destroy_node()


def test_wrong_choice_is_refused():
    node = node_with(gain=1.0, law='c', order=2)
    try:
        with pytest.raises(ParameterError, match=r"g\.law = 'c' is not allowed"):
            declare_params(node, Gains, 'g')
    finally:
        node.destroy_node()


def test_live_change_validated_and_applied():
    node = node_with(gain=1.0, law='a', order=2)
    seen = []
    try:
        p = declare_params(node, Gains, 'g', on_change=seen.append)
        bad = node.set_parameters([Parameter('g.law', value='zzz')])[0]
        assert not bad.successful and "g.law = 'zzz'" in bad.reason
        assert p.value.law == 'a'
        ok = node.set_parameters([Parameter('g.gain', value=4.0)])[0]
        assert ok.successful and p.value.gain == 4.0 and seen[-1].gain == 4.0
        ro = node.set_parameters([Parameter('g.order', value=3)])[0]
        assert not ro.successful and p.value.order == 2
    finally:
        node.destroy_node()


@dataclass(frozen=True)
class Names(ParamSet):
    names: tuple[str, ...] = param('', doc='node names', source='test', default=())
    order: int = param('', 1, 4, doc='an order', source='test', default=1)


def _names_node(**values):
    _count[0] += 1
    overrides = [Parameter(f'n.{k}', value=v) for k, v in values.items()]
    return Node(f'params_test_{_count[0]}', parameter_overrides=overrides)


def test_string_list_is_a_string_array_parameter():
    node = _names_node(names=['commander', 'recorder'])
    try:
        p = declare_params(node, Names, 'n')
        assert p.value.names == ('commander', 'recorder')
        desc = node.describe_parameter('n.names')
        assert desc.type == Parameter.Type.STRING_ARRAY.value and desc.read_only
        assert 'source: test' in desc.description and 'list of strings' in \
            desc.additional_constraints
        assert node.get_parameter('n.names').value == ['commander', 'recorder']
    finally:
        node.destroy_node()


def test_string_list_default_when_unset():
    node = _names_node()
    try:
        assert declare_params(node, Names, 'n').value == Names()
        assert node.describe_parameter('n.names').type == Parameter.Type.STRING_ARRAY.value
    finally:
        node.destroy_node()


def test_comma_separated_string_for_a_string_list_is_refused_by_name():
    node = _names_node(names='commander,recorder')
    try:
        with pytest.raises(ParameterError, match=r"n\.names = 'commander,recorder': expected "
                                                 r"a list of strings"):
            declare_params(node, Names, 'n')
    finally:
        node.destroy_node()


def test_a_float_parameter_stays_a_float_and_booleans_show_no_range():
    """``dynamic_typing`` let ``ros2 param set g.gain 3`` turn the float into an integer;
    booleans showed ``allowed: [-inf, inf]``."""
    node = node_with(gain=2.5, law='a', order=3)
    try:
        p = declare_params(node, Gains, 'g')
        result = node.set_parameters([Parameter('g.gain', Parameter.Type.INTEGER, 3)])[0]
        assert not result.successful and 'type' in result.reason.lower()
        assert node.get_parameter('g.gain').type_ == Parameter.Type.DOUBLE
        assert p.value.gain == 2.5
        assert node.set_parameters([Parameter('g.gain', value=3.0)])[0].successful
        assert p.value.gain == 3.0
        for name in ('g.gain', 'g.law', 'g.order', 'g.on'):
            assert not node.describe_parameter(name).dynamic_typing, name
        assert node.describe_parameter('g.on').additional_constraints == 'allowed: true or false'
    finally:
        node.destroy_node()
