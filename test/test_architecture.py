"""The layering of the workspace's packages (docs/design.md, package rules) as a test.

Runs the rules of ``tools/import_graph.py`` in-process on the real tree and asserts none is
broken, and proves on small synthetic trees that each rule can fail.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _load_tool():
    name = 'unicycle_tools_import_graph'
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, ROOT / 'tools' / 'import_graph.py')
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up while the class is built
    spec.loader.exec_module(module)
    return module


ig = _load_tool()


def _violations(root: Path) -> list[str]:
    modules, found = ig.scan(root)
    return [v.format(root) for v in ig.check(modules, found)]


def test_the_workspace_keeps_its_layers():
    violations = _violations(ROOT)
    assert violations == [], 'import rules broken:\n' + '\n'.join(violations)


def test_every_package_of_the_workspace_has_a_layer():
    modules, _ = ig.scan(ROOT)
    packages = {m.package for m in modules}
    assert packages, 'no module found under src/'
    assert packages <= set(ig.ALLOWED)


# --- the rules can fail: synthetic trees -------------------------------------------------

def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    """A workspace at ``tmp_path`` with ``src/<pkg>/<pkg>/__init__.py`` for every package
    named in ``files`` (paths relative to ``src/``) and those files."""
    for rel, text in files.items():
        path = tmp_path / 'src' / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        pkg = rel.split('/')[0]
        init = tmp_path / 'src' / pkg / pkg / '__init__.py'
        if not init.exists():
            init.parent.mkdir(parents=True, exist_ok=True)
            init.write_text('')
    return tmp_path


def _one(tmp_path: Path, rel: str, text: str, **extra: str) -> list[str]:
    return _violations(_tree(tmp_path, {rel: text, **extra}))


@pytest.mark.parametrize('rel, text', [
    ('unicycle_model/unicycle_model/a.py', 'import unicycle_scenario.spec\n'),
    ('unicycle_scenario/unicycle_scenario/spec.py', 'from unicycle_plant.surfaces import X\n'),
    ('unicycle_ros/unicycle_ros/node.py', 'from unicycle_plant import plant\n'),
    ('unicycle_teleop/unicycle_teleop/commander.py', 'import unicycle_plant\n'),
    ('unicycle_plant/unicycle_plant/plant.py', 'from unicycle_control.lateral import L\n'),
    ('unicycle_control/unicycle_control/lateral.py', 'import unicycle_friction\n'),
    ('unicycle_analysis/unicycle_analysis/cli.py', 'from unicycle_teleop import x\n'),
    ('unicycle_analysis/unicycle_analysis/cli.py', 'import unicycle_bringup.run_cli\n'),
    ('unicycle_msgs/unicycle_msgs/x.py', 'import unicycle_model\n'),
    ('unicycle_sim/unicycle_sim/rerun.py', 'import unicycle_bench.bench\n'),
    ('unicycle_bringup/unicycle_bringup/run_cli.py', 'from unicycle_sim import inprocess\n'),
])
def test_layer_rule_catches_an_upward_or_sideways_import(tmp_path, rel, text):
    violations = _one(tmp_path, rel, text)
    assert len(violations) == 1, violations
    assert f'{rel}:1: [layer]' in violations[0]


@pytest.mark.parametrize('rel, text', [
    ('unicycle_model/unicycle_model/a.py', 'import rclpy\n'),
    ('unicycle_scenario/unicycle_scenario/topics.py', 'from rosgraph_msgs.msg import Clock\n'),
    ('unicycle_plant/unicycle_plant/plant.py', 'from sensor_msgs.msg import Imu\n'),
    ('unicycle_plant/unicycle_plant/plant.py', 'from diagnostic_msgs.msg import KeyValue\n'),
    ('unicycle_control/unicycle_control/lateral.py', 'from unicycle_ros.convert import f\n'),
    ('unicycle_friction/unicycle_friction/compensator.py', 'import unicycle_msgs.msg\n'),
    ('unicycle_teleop/unicycle_teleop/commander.py', 'from rclpy.node import Node\n'),
    ('unicycle_analysis/unicycle_analysis/bag_reader.py', 'import launch_ros\n'),
])
def test_core_ros_rule_catches_ros_in_a_core(tmp_path, rel, text):
    violations = _one(tmp_path, rel, text)
    assert any(f'{rel}:1: [core-ros]' in v for v in violations), violations


@pytest.mark.parametrize('rel, text', [
    ('unicycle_plant/unicycle_plant/plant.py', 'from .plant_node import PlantNode\n'),
    ('unicycle_plant/unicycle_plant/plant.py', 'from . import plant_node\n'),
    ('unicycle_control/unicycle_control/lateral.py', 'import unicycle_control.controller_nodes\n'),
    ('unicycle_teleop/unicycle_teleop/commander.py', 'from unicycle_plant.time_master import M\n'),
])
def test_core_node_rule_catches_a_core_importing_a_node_module(tmp_path, rel, text):
    pkg = rel.split('/')[0]
    violations = _one(tmp_path, rel, text, **{
        f'{pkg}/{pkg}/plant_node.py': '', f'{pkg}/{pkg}/controller_nodes.py': '',
        'unicycle_plant/unicycle_plant/time_master.py': ''})
    assert any(f'{rel}:1: [core-node]' in v for v in violations), violations


def test_unknown_package_rule_asks_for_a_layer(tmp_path):
    violations = _one(tmp_path, 'unicycle_replay/unicycle_replay/source.py', 'import numpy\n')
    assert len(violations) == 1 and '[unknown-package]' in violations[0], violations


def test_imports_inside_functions_and_dynamic_literals_count(tmp_path):
    text = ('def f():\n'
            '    import rclpy\n'
            'def g():\n'
            '    import importlib\n'
            '    return importlib.import_module("unicycle_plant.plant")\n')
    violations = _one(tmp_path, 'unicycle_scenario/unicycle_scenario/a.py', text)
    assert any(':2: [core-ros]' in v for v in violations), violations
    assert any(':5: [layer]' in v for v in violations), violations


def test_relative_imports_are_resolved_to_their_package(tmp_path):
    root = _tree(tmp_path, {
        'unicycle_scenario/unicycle_scenario/sub/__init__.py': 'from .. import spec\n',
        'unicycle_scenario/unicycle_scenario/sub/deep.py': 'from ..spec import Scenario\n',
        'unicycle_scenario/unicycle_scenario/spec.py': 'import unicycle_model\n',
    })
    modules, found = ig.scan(root)
    edges = ig.module_edges(modules, found)
    assert ('unicycle_scenario.sub', 'unicycle_scenario.spec') in edges
    assert ('unicycle_scenario.sub.deep', 'unicycle_scenario.spec') in edges
    assert ig.package_edges(modules, found) == [('unicycle_scenario', 'unicycle_model')]
    assert ig.check(modules, found) == []


def test_allowed_imports_pass(tmp_path):
    violations = _violations(_tree(tmp_path, {
        'unicycle_plant/unicycle_plant/plant_node.py':
            'import rclpy\nfrom unicycle_msgs.msg import PlantTruth\n'
            'from unicycle_ros.step_node import S\nfrom unicycle_scenario import topics\n'
            'from .plant import Plant\n',
        'unicycle_plant/unicycle_plant/plant.py': 'import numpy\nimport unicycle_model\n',
        'unicycle_ros/unicycle_ros/convert.py':
            'import rclpy\nfrom sensor_msgs.msg import Imu\nimport unicycle_scenario\n',
        'unicycle_analysis/unicycle_analysis/cli.py':
            'import unicycle_scenario.spec\nimport unicycle_model.signals\n',
        'unicycle_bench/unicycle_bench/bench.py':
            'import rclpy\nimport unicycle_plant.plant\nimport unicycle_analysis.cli\n',
        'unicycle_bringup/launch/x.launch.py': 'import launch_ros\n',
        # test files are not checked
        'unicycle_model/test/test_a.py': 'import rclpy\nimport unicycle_bringup\n',
    }))
    assert violations == []


def test_command_line_check_exits_1_with_one_line_per_violation(tmp_path, capsys):
    root = _tree(tmp_path, {
        'unicycle_model/unicycle_model/a.py': 'import rclpy\nimport unicycle_plant\n',
        'unicycle_plant/unicycle_plant/b.py': '',
    })
    assert ig.main(['--root', str(root), '--check']) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines == [
        'src/unicycle_model/unicycle_model/a.py:1: [core-ros] core module unicycle_model.a '
        'imports rclpy (cores never import ROS; move it to a node module)',
        'src/unicycle_model/unicycle_model/a.py:2: [layer] unicycle_model imports '
        'unicycle_plant (upward or sideways; unicycle_model may import: none of ours)',
    ]
    assert ig.main(['--root', str(root)]) == 0
    assert capsys.readouterr().out == 'unicycle_model -> unicycle_plant\n'


def test_every_package_declares_the_packages_it_imports():
    """An import of a sibling package is an ``exec_depend`` of the importer's package.xml
    (colcon orders the build by them; a missing one works here only by luck of order)."""
    import xml.etree.ElementTree as ET
    modules, found = ig.scan(ROOT)
    missing = []
    for pkg, dep in ig.package_edges(modules, found):
        xml = ET.parse(ROOT / 'src' / pkg / 'package.xml').getroot()
        declared = {e.text for e in xml if e.tag in ('exec_depend', 'depend')}
        if dep not in declared:
            missing.append(f'{pkg} imports {dep} but its package.xml does not depend on it')
    assert missing == [], '\n'.join(missing)
