"""Start-up of the node processes: no heavy module a node does not use.

Each node of the graph is imported in a fresh interpreter, through the module its console
script names (the ``console_scripts`` entry point ``ros2 run`` starts), and then its core is
built from the default params files as the node builds it; the heavy modules must not be
loaded.  ``sympy`` (seconds: code generation and tests only -- the models are generated
code), ``scipy.signal`` (0.7-2 s here: :mod:`unicycle_model.discretize` replaces it),
``scipy.optimize`` / ``scipy.stats`` / ``scipy.interpolate`` (pulled in by
``scipy.signal``), ``matplotlib`` and ``pandas`` (plots, analysis), ``dask`` (campaigns).
"""

from __future__ import annotations

import json
import subprocess
import sys
from importlib.metadata import entry_points

import pytest

from unicycle_scenario.graph import DEFAULT_GRAPH

#: modules no node process may load (import or default-configured core construction)
HEAVY = ('sympy', 'scipy.signal', 'scipy.optimize', 'scipy.stats', 'scipy.interpolate',
         'matplotlib', 'pandas', 'dask', 'numba', 'torch')

_PROBE = r'''
import importlib, json, sys
mod = importlib.import_module(sys.argv[1])
after_import = sorted(m for m in sys.argv[2].split(',') if m in sys.modules)
built = sys.argv[3]
if built:
    from unicycle_model.config import load_paramset
    from unicycle_model.params import RobotParams
    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.topics import NAMESPACE
    files = default_params_files()

    def node_paramset(files, node, cls, prefix):
        return load_paramset(files, f'{NAMESPACE}/{node}', cls, prefix)
    robot = node_paramset(files, 'plant', RobotParams, 'robot')
    if built == 'plant':
        from unicycle_plant.params import PlantParams
        from unicycle_plant.plant import Plant
        Plant(robot, node_paramset(files, 'plant', PlantParams, 'plant'), 1)
    elif built == 'lateral_controller':
        from unicycle_control.lateral import LateralController
        from unicycle_control.params import LateralParams
        LateralController(robot, node_paramset(files, built, LateralParams, 'lateral'))
    elif built == 'longitudinal_controller':
        from unicycle_control.longitudinal import LongitudinalController
        from unicycle_control.params import LongitudinalParams
        LongitudinalController(robot, node_paramset(files, built, LongitudinalParams,
                                                    'longitudinal'))
    elif built == 'friction_compensator':
        from unicycle_friction.compensator import CompensatorParams, FrictionCompensator
        FrictionCompensator(node_paramset(files, built, CompensatorParams, 'friction'),
                            robot.drive.yaw_gear_ratio, robot.actuators.yaw_torque_limit, robot)
after_build = sorted(m for m in sys.argv[2].split(',') if m in sys.modules)
print(json.dumps({'import': after_import, 'build': after_build}))
'''

#: nodes whose core the probe builds (the others have no design work at start-up)
_CORES = ('plant', 'lateral_controller', 'longitudinal_controller', 'friction_compensator')


def _node_module(package: str, executable: str) -> str:
    dist = package.replace('_', '-')
    for ep in entry_points(group='console_scripts', name=executable):
        if ep.dist is None or ep.dist.name.replace('_', '-') == dist:
            return ep.module
    raise AssertionError(f'no console script {executable!r} of {package} installed '
                         '(run tools/setup.sh)')


def _loaded(module: str, core: str) -> dict[str, list[str]]:
    out = subprocess.run([sys.executable, '-c', _PROBE, module, ','.join(HEAVY), core],
                         check=True, capture_output=True, text=True, timeout=120)
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize('spec', DEFAULT_GRAPH.start_order, ids=lambda s: s.name)
def test_node_process_loads_no_heavy_module(spec):
    module = _node_module(spec.package, spec.executable)
    core = spec.name if spec.name in _CORES else ''
    loaded = _loaded(module, core)
    assert loaded['import'] == [], f'{module} imports {loaded["import"]} (start-up time)'
    assert loaded['build'] == [], (f'building the {spec.name} core from the default params '
                                   f'files imports {loaded["build"]}')


def test_the_probe_sees_a_heavy_import():
    """The check can fail: a module that imports scipy.signal is caught."""
    loaded = _loaded('scipy.signal', '')
    assert 'scipy.signal' in loaded['import'] and 'scipy.stats' in loaded['import']
