"""``param_check.NODE_PARAM_SETS`` says what each node declares: checked against the nodes.

The start-up check refuses unknown keys by that table, so a node that declares a new
parameter set without an entry there would have its keys refused: this test builds each
node of the graph in-process (the shipped params files) and compares.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path

import pytest

from unicycle_bringup.param_check import declared_names
from unicycle_scenario.graph import build_graph
from unicycle_scenario.locate import default_params_files

pytestmark = pytest.mark.graph      # rclpy nodes: DDS participants
CONFIG = Path(__file__).resolve().parents[3] / 'config'
DOMAIN = 86

#: the node class behind each executable of the graph
NODE_CLASSES = {
    ('unicycle_plant', 'plant'): 'unicycle_plant.plant_node:PlantNode',
    ('unicycle_teleop', 'commander'): 'unicycle_teleop.commander_node:CommanderNode',
    ('unicycle_control', 'longitudinal_controller'):
        'unicycle_control.controller_nodes:LongitudinalControllerNode',
    ('unicycle_control', 'lateral_controller'):
        'unicycle_control.controller_nodes:LateralControllerNode',
    ('unicycle_friction', 'friction_compensator'):
        'unicycle_friction.compensator_node:FrictionCompensatorNode',
    ('unicycle_bag', 'recorder'): 'unicycle_bag.recorder_node:RecorderNode',
    ('unicycle_viz', 'robot_state'): 'unicycle_viz.robot_state_node:RobotStateNode',
    ('unicycle_bag', 'viewer'): 'unicycle_bag.viewer_node:ViewerNode',
}


def test_node_param_sets_match_what_the_nodes_declare(tmp_path, monkeypatch):
    import rclpy

    monkeypatch.chdir(tmp_path)                    # the recorder's default bag goes here
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    files = default_params_files(CONFIG)
    args = ['--ros-args', '-r', '__ns:=/unicycle', '-p', 'viewer.port:=0']   # any free port
    for f in files:
        args += ['--params-file', str(f)]
    rclpy.init(args=args, domain_id=DOMAIN + int(os.environ.get('UNICYCLE_TEST_DOMAIN_OFFSET',
                                                                 '0')))
    try:
        for spec in build_graph(view=True).all_nodes:
            module, _, cls = NODE_CLASSES[(spec.package, spec.executable)].partition(':')
            node = getattr(importlib.import_module(module), cls)()
            try:
                declared = set(node.list_parameters([], 0).names)
            finally:
                if hasattr(node, 'close'):
                    node.close()
                node.destroy_node()
            rclpy_own = {'start_type_description_service'}     # not every rclpy has it
            assert declared - rclpy_own == set(declared_names(spec)) - rclpy_own, spec.name
            assert not any(n.endswith('.null') for n in declared), spec.name   # bench-only
    finally:
        rclpy.try_shutdown()
