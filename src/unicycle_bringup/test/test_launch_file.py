"""The launch file starts the graph runner's graph (``launch`` is not on PyPI here).

``launch`` and ``launch_ros`` are replaced by minimal stand-ins that record what the
launch file asks for; the test then checks it against ``graph_runner.GRAPH``, the
namespace and the params files, which must exist in the installed share directory.
"""

import importlib.util
import sys
import types
from pathlib import Path

import pytest
from unicycle_bringup.graph_runner import DEFAULT_PARAMS_FILES, GRAPH, NAMESPACE

LAUNCH = Path(__file__).resolve().parents[1] / 'launch' / 'unicycle.launch.py'


class _Recorded:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration:
    values: dict = {}

    def __init__(self, name):
        self.name = name

    def perform(self, context):
        return context[self.name]


@pytest.fixture()
def stubs(monkeypatch, tmp_path):
    share = tmp_path / 'share'
    (share / 'config').mkdir(parents=True)
    for f in DEFAULT_PARAMS_FILES:
        (share / 'config' / f).write_text('{}')
    mods = {
        'launch': types.SimpleNamespace(LaunchDescription=lambda actions: actions),
        'launch.actions': types.SimpleNamespace(DeclareLaunchArgument=_Recorded,
                                                OpaqueFunction=_Recorded),
        'launch.substitutions': types.SimpleNamespace(LaunchConfiguration=_LaunchConfiguration),
        'launch_ros': types.SimpleNamespace(),
        'launch_ros.actions': types.SimpleNamespace(Node=_Recorded),
        'ament_index_python.packages': types.SimpleNamespace(
            get_package_share_directory=lambda pkg: str(share)),
    }
    for name, mod in mods.items():
        monkeypatch.setitem(sys.modules, name, mod)
    spec = importlib.util.spec_from_file_location('unicycle_launch', LAUNCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module, share


def _nodes(module, share, **args):
    actions = module.generate_launch_description()
    defaults = {a.args[0]: a.kwargs['default_value'] for a in actions
                if isinstance(a, _Recorded) and 'default_value' in a.kwargs}
    context = {**defaults, **args}
    opaque = [a for a in actions if 'function' in a.kwargs][0]
    return opaque.kwargs['function'](context), context


def test_launch_starts_every_node_of_the_graph_with_the_params_files(stubs):
    module, share = stubs
    nodes, context = _nodes(module, share)
    assert context['config_dir'] == str(share / 'config')
    got = [(n.kwargs['name'], n.kwargs['package'], n.kwargs['executable']) for n in nodes]
    assert got == [(s.name, s.package, s.executable) for s in GRAPH]
    for n in nodes:
        assert n.kwargs['namespace'] == NAMESPACE.strip('/')
        files = [p for p in n.kwargs['parameters'] if isinstance(p, str)]
        assert files == [str(share / 'config' / f) for f in DEFAULT_PARAMS_FILES]
        assert all(Path(f).is_file() for f in files)
    plant = [n for n in nodes if n.kwargs['name'] == 'plant'][0]
    participants = plant.kwargs['parameters'][-1]['run.participants'].split(',')
    assert sorted(participants) == sorted(s.name for s in GRAPH if s.name != 'plant')


def test_launch_without_recorder_and_in_realtime(stubs):
    module, share = stubs
    nodes, _ = _nodes(module, share, record='false', mode='realtime')
    names = [n.kwargs['name'] for n in nodes]
    assert 'recorder' not in names and 'plant' in names
    for n in nodes:
        extra = n.kwargs['parameters'][-1]
        assert extra['graph.mode'] == 'realtime' and extra['use_sim_time'] is False
