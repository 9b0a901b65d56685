"""The launch file starts the graph runner's graph (``launch`` is not on PyPI here).

``launch`` and ``launch_ros`` are replaced by minimal stand-ins that record what the
launch file asks for; the test then checks it against ``graph_runner.GRAPH``, the
namespace and the params files, which must exist in the installed share directory, and
the per-run parameters against the graph runner's (``graph_node_params``), resolved from
the params files each node gets the way rcl resolves them.  (With the real launch_ros a
parameter *dict* holding a list reaches rcl as ``!!python/tuple``: the launch passes the
run's parameters as a file, like the runner.)
"""

import importlib.util
import os
import re
import shutil
import subprocess
import sys
import types
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

from unicycle_bringup.graph_runner import GRAPH, security_args
from unicycle_model.config import node_parameters
from unicycle_scenario.locate import PARAMS_FILES as DEFAULT_PARAMS_FILES
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params, write_run_params
from unicycle_scenario.spec import load_scenario
from unicycle_scenario.topics import NAMESPACE

LAUNCH = Path(__file__).resolve().parents[1] / 'launch' / 'unicycle.launch.py'
CONFIG = Path(__file__).resolve().parents[3] / 'config'
#: the ROS domain these tests' launches lock (shifted by ``UNICYCLE_TEST_DOMAIN_OFFSET``)
DOMAIN = 58 + int(os.environ.get('UNICYCLE_TEST_DOMAIN_OFFSET', '0'))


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
        shutil.copy(CONFIG / f, share / 'config' / f)
    shutil.copytree(CONFIG / 'scenarios', share / 'config' / 'scenarios')
    shutil.copytree(CONFIG / 'dds', share / 'config' / 'dds')
    monkeypatch.delenv('UNICYCLE_SCENARIO_DIR', raising=False)
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN))
    mods = {
        'launch': types.SimpleNamespace(LaunchDescription=lambda actions: actions),
        'launch.actions': types.SimpleNamespace(DeclareLaunchArgument=_Recorded,
                                                OpaqueFunction=_Recorded,
                                                RegisterEventHandler=_Recorded,
                                                EmitEvent=_Recorded, LogInfo=_Recorded,
                                                SetEnvironmentVariable=_Recorded),
        'launch.event_handlers': types.SimpleNamespace(OnProcessExit=_Recorded),
        'launch.events': types.SimpleNamespace(Shutdown=_Recorded),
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
    # the launch's exit hook ends the process: recorded here, never registered
    module.hooks = []
    monkeypatch.setattr(module, 'atexit', types.SimpleNamespace(register=module.hooks.append))
    yield module, share
    for lock in module._DOMAIN_LOCKS:       # held for the launch process's life
        lock.release()


def _nodes(module, share, **args):
    actions = module.generate_launch_description()
    defaults = {a.args[0]: a.kwargs['default_value'] for a in actions
                if isinstance(a, _Recorded) and 'default_value' in a.kwargs}
    context = {**defaults, 'runs_dir': str(share.parent / 'runs'), **args}
    opaque = [a for a in actions if 'function' in a.kwargs][0]
    out = opaque.kwargs['function'](context)
    nodes = [a for a in out if 'executable' in a.kwargs]
    (handler,) = [a for a in out if a.args and isinstance(a.args[0], _Recorded)
                  and 'target_action' in a.args[0].kwargs]    # shutdown when the plant exits
    (on_exit,) = handler.args
    assert on_exit.kwargs['target_action'].kwargs['name'] == 'plant'
    return nodes, context


def _params(node) -> dict:
    """The parameters a launched node gets: its params files resolved as rcl does."""
    files = node.kwargs['parameters']
    assert all(isinstance(f, str) for f in files), files
    return node_parameters(files, f'{NAMESPACE}/{node.kwargs["name"]}')


def test_launch_starts_every_node_of_the_graph_with_the_params_files(stubs):
    module, share = stubs
    nodes, context = _nodes(module, share)
    assert context['config_dir'] == str(share / 'config')
    got = [(n.kwargs['name'], n.kwargs['package'], n.kwargs['executable']) for n in nodes]
    assert got == [(s.name, s.package, s.executable) for s in GRAPH]
    for n in nodes:
        assert n.kwargs['namespace'] == NAMESPACE.strip('/')
        files = n.kwargs['parameters']
        assert files[:-1] == [str(share / 'config' / f) for f in DEFAULT_PARAMS_FILES]
        assert Path(files[-1]).name == 'run_params.yaml'
        assert all(Path(f).is_file() for f in files)
    plant = [n for n in nodes if n.kwargs['name'] == 'plant'][0]
    participants = _params(plant)['run.participants']
    assert sorted(participants) == sorted(s.name for s in GRAPH if s.name != 'plant')


def test_launch_without_recorder_and_in_realtime(stubs):
    module, share = stubs
    nodes, _ = _nodes(module, share, record='false', mode='realtime')
    names = [n.kwargs['name'] for n in nodes]
    assert 'recorder' not in names and 'plant' in names
    for n in nodes:
        extra = _params(n)
        assert extra['graph.mode'] == 'realtime' and extra['use_sim_time'] is False


def test_launch_gives_every_node_the_runner_s_parameters_for_a_scenario_with_disturbances(
        stubs):
    """``scenario:=push`` gets what ``make run`` gives: duration, seed, initial condition,
    surfaces, disturbances, the scenario's ``parameters``, the bag's scenario; the launch
    writes the runner's ``run_params.yaml`` into its run directory."""
    module, share = stubs
    nodes, _ = _nodes(module, share, config_dir=str(CONFIG), scenario='push')
    runs = list((share.parent / 'runs').iterdir())
    assert len(runs) == 1 and runs[0].name.startswith('launch-')
    scenario = load_scenario(CONFIG / 'scenarios' / 'push.yaml')
    assert scenario.environment.events, 'push has disturbances'
    written = yaml.safe_load((runs[0] / 'run_params.yaml').read_text())
    run_id = written['/**']['ros__parameters']['graph']['run_id']
    assert run_id > 0, 'the launch gives the run a fresh id'
    want = graph_node_params(scenario, runs[0], mode='lockstep',
                             files=default_params_files(CONFIG), run_id=run_id)
    expected = write_run_params(share.parent / 'runner_params.yaml', want).read_text()
    assert (runs[0] / 'run_params.yaml').read_text() == expected
    runner_files = [*default_params_files(CONFIG), share.parent / 'runner_params.yaml']
    for n in nodes:
        name = n.kwargs['name']
        files = n.kwargs['parameters']
        assert files == [*(str(CONFIG / f) for f in DEFAULT_PARAMS_FILES),
                         str(runs[0] / 'run_params.yaml')]
        assert _params(n) == node_parameters(runner_files, f'{NAMESPACE}/{name}'), name
    plant = _params([n for n in nodes if n.kwargs['name'] == 'plant'][0])
    assert plant['run.duration'] == scenario.duration and plant['run.seed'] == scenario.seed
    assert plant['plant.environment_file'] == str(scenario.source_path.resolve())
    assert plant['plant.initial_roll'] == scenario.initial.roll
    recorder = _params([n for n in nodes if n.kwargs['name'] == 'recorder'][0])
    assert str(CONFIG / 'scenarios' / 'push.yaml') in recorder['recorder.metadata_files']
    assert 'scenario=push' in recorder['recorder.run_info']
    assert yaml.safe_load(expected)['/**/plant']['ros__parameters']['run']['report_file'] == \
        str(runs[0] / 'run_report.yaml')


def test_launch_gives_the_nodes_the_scenario_s_parameters_section(stubs):
    module, share = stubs
    scenario = load_scenario(CONFIG / 'scenarios' / 'speed_changes.yaml')
    assert scenario.node_params
    nodes, _ = _nodes(module, share, config_dir=str(CONFIG), scenario='speed_changes')
    by_name = {n.kwargs['name']: _params(n) for n in nodes}
    for node, flat in scenario.node_params.items():
        for key, value in flat.items():
            assert by_name[node][key] == value, (node, key)


def test_every_launch_argument_is_described(stubs):
    """``ros2 launch ... --show-args`` showed "no description given" for each argument."""
    module, _share = stubs
    args = [a for a in module.generate_launch_description() if 'default_value' in a.kwargs]
    assert {a.args[0] for a in args} >= {'config_dir', 'scenario', 'mode', 'run_params',
                                         'record', 'runs_dir', 'dds_profile'}
    for a in args:
        assert len(a.kwargs.get('description', '')) > 20, a.args[0]


def test_launch_sets_the_loopback_dds_profile_and_exits_with_the_time_source_s_status(
        stubs, monkeypatch):
    module, share = stubs
    monkeypatch.delenv('FASTRTPS_DEFAULT_PROFILES_FILE', raising=False)
    monkeypatch.delenv('UNICYCLE_DDS_PROFILE', raising=False)
    actions = module.generate_launch_description()
    defaults = {a.args[0]: a.kwargs['default_value'] for a in actions
                if isinstance(a, _Recorded) and 'default_value' in a.kwargs}
    context = {**defaults, 'runs_dir': str(share.parent / 'runs')}
    out = [a for a in actions if 'function' in a.kwargs][0].kwargs['function'](context)
    env = {a.args[0]: a.args[1] for a in out if len(a.args) == 2 and isinstance(a.args[0], str)}
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(
        share / 'config' / 'dds' / 'fastdds_localhost.xml')
    # the profile's transports only: UDP on 127.0.0.1, no shared memory (rmw_fastrtps's
    # LOCALHOST range would add a shared-memory transport to the profile's)
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SYSTEM_DEFAULT'
    profile = ET.parse(env['FASTRTPS_DEFAULT_PROFILES_FILE']).getroot()
    kinds = [e.text for e in profile.iter() if e.tag.endswith('}type')]
    addresses = [e.text for e in profile.iter() if e.tag.endswith('}address')]
    assert kinds == ['UDPv4'] and addresses and set(addresses) == {'127.0.0.1'}
    assert not [e for e in profile.iter() if e.tag.endswith('}metatrafficMulticastLocatorList')]
    # the time source's status is the launch's: pass, fail, stalled; killed -> 3
    assert [module.exit_status(c) for c in (0, 1, 2, 3, 130, 143, -9, None)] == \
        [0, 1, 2, 3, 130, 3, 3, 3]


def test_a_bad_parameter_stops_the_launch_before_any_node_starts(stubs, tmp_path, capsys):
    """As the runner: refused with status 2, the file, key, value and range named, and no
    run directory left behind."""
    module, share = stubs
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**/plant:\n  ros__parameters:\n    plant:\n      fall_angle: 100.0\n')
    actions = module.generate_launch_description()
    defaults = {a.args[0]: a.kwargs['default_value'] for a in actions
                if isinstance(a, _Recorded) and 'default_value' in a.kwargs}
    runs = share.parent / 'runs'
    context = {**defaults, 'runs_dir': str(runs), 'run_params': str(bad)}
    out = [a for a in actions if 'function' in a.kwargs][0].kwargs['function'](context)
    assert not [a for a in out if 'executable' in a.kwargs]          # no node
    (shutdown,) = out
    assert 'refused' in shutdown.kwargs['event'].kwargs['reason']
    assert re.search(r'bad\.yaml.*plant\.fall_angle = 100\.0.*range', capsys.readouterr().err)
    assert not runs.exists() or not any(runs.iterdir())               # no run directory
    assert module._END[0]() == 2 and len(module.hooks) == 1           # the runner's status
    assert 'exit status 2' in capsys.readouterr().err


def _refused(module, share, capsys, **args) -> str:
    """The launch refused before any node and any run directory, with the runner's status
    2; what it printed."""
    actions = module.generate_launch_description()
    defaults = {a.args[0]: a.kwargs['default_value'] for a in actions
                if isinstance(a, _Recorded) and 'default_value' in a.kwargs}
    runs = share.parent / 'runs'
    context = {**defaults, 'runs_dir': str(runs), **args}
    out = [a for a in actions if 'function' in a.kwargs][0].kwargs['function'](context)
    assert not [a for a in out if 'executable' in a.kwargs]          # no node
    (shutdown,) = out
    assert 'refused' in shutdown.kwargs['event'].kwargs['reason']
    assert not runs.exists() or not any(runs.iterdir())               # no run directory
    assert module._END[0]() == 2                                      # the runner's status
    return capsys.readouterr().err


@pytest.mark.parametrize(('args', 'env', 'named'), [
    ({'record': 'yes'}, {}, "record = 'yes'"),
    ({'run_params': '/nonexistent/extra.yaml'}, {}, 'run_params'),
    ({'config_dir': '/nonexistent'}, {}, 'config_dir'),
    ({'mode': 'fast'}, {}, "mode: node commander: graph.mode = 'fast' is not allowed"),
    ({}, {'ROS_DOMAIN_ID': '300'}, '$ROS_DOMAIN_ID = 300 is out of range [0, 232]'),
    ({'viewer': 'true', 'viewer_port': 'abc'}, {}, "viewer_port = 'abc': expected a TCP port"),
    ({'viewer': 'true', 'viewer_port': '70000'}, {}, "viewer_port = '70000'"),
    ({'viewer': 'yes'}, {}, "viewer = 'yes': expected true or false"),
    ({'scenario': 'SCENARIO_FILE'}, {}, 'node plant: plant.fall_angle = 100.0'),
])
def test_launch_refuses_a_bad_argument_before_making_a_run_directory(stubs, monkeypatch, capsys,
                                                                     args, env, named):
    """The runner's checks (:mod:`unicycle_bringup.arguments`, the node parameters) at the
    launch, before the run directory exists, with the runner's status."""
    module, share = stubs
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    if args.get('scenario') == 'SCENARIO_FILE':
        text = (CONFIG / 'scenarios' / 'straight.yaml').read_text()
        bad = share.parent / 'bad.yaml'
        bad.write_text(text + '\nparameters:\n  plant:\n    plant.fall_angle: 100.0\n')
        args = {'scenario': str(bad)}
        named = f'scenario {bad}: {named}'
    assert named in _refused(module, share, capsys, **args)


def _ended(module, share, monkeypatch, returncode, **args):
    """The time source exited ``returncode``: what the launch then does, and the exit
    status its exit hook computes once every node has exited (the verdict recorded)."""
    verdicts = []
    monkeypatch.setattr(module, 'print_verdict',
                        lambda scenario, run_dir, mode, rtf, report=None: verdicts.append(
                            (scenario.name, run_dir.name, mode)) or 1)
    actions = module.generate_launch_description()
    defaults = {a.args[0]: a.kwargs['default_value'] for a in actions
                if isinstance(a, _Recorded) and 'default_value' in a.kwargs}
    context = {**defaults, 'runs_dir': str(share.parent / 'runs'), **args}
    out = [a for a in actions if 'function' in a.kwargs][0].kwargs['function'](context)
    (handler,) = [a for a in out if a.args and isinstance(a.args[0], _Recorded)
                  and 'target_action' in a.args[0].kwargs]
    then = handler.args[0].kwargs['on_exit'](types.SimpleNamespace(returncode=returncode), None)
    assert any('event' in a.kwargs for a in then)                    # launch shuts down
    return module._END[0](), verdicts


@pytest.mark.parametrize(('returncode', 'status', 'judged'),
                         [(0, 1, True), (1, 1, True), (3, 3, False), (130, 130, False),
                          (-9, 3, False)])
def test_the_launch_prints_the_verdict_of_a_completed_run_and_exits_with_its_status(
        stubs, monkeypatch, capsys, returncode, status, judged):
    """A run that ended by itself (0, 1) gets make run's verdict block (here a recorded
    stand-in that says "fail": the launch's status is the verdict's); a stall, a kill or
    Ctrl-C gets none and keeps the time source's status."""
    module, share = stubs
    code, verdicts = _ended(module, share, monkeypatch, returncode, scenario='straight')
    assert code == status
    assert bool(verdicts) == judged
    if judged:
        assert verdicts[0][0] == 'straight' and verdicts[0][1].startswith('launch-')
    assert f'run: exit status {status} ' in capsys.readouterr().err


def _holder(domain: int) -> subprocess.Popen:
    """Another process (a run) that holds ``domain``'s lock until killed."""
    proc = subprocess.Popen(
        [sys.executable, '-c', 'import sys, time\n'
         'from unicycle_bringup.graph_runner import DomainLock\n'
         'DomainLock(int(sys.argv[1])); print("held", flush=True); time.sleep(120)',
         str(domain)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == 'held'
    return proc


def test_launch_refuses_a_domain_another_run_holds(stubs, capsys):
    """As the runner: a launch on a domain whose lock another run holds refuses before any
    node joins (status 2, no run directory), naming the holder."""
    module, share = stubs
    holder = _holder(DOMAIN)
    try:
        err = _refused(module, share, capsys)
    finally:
        holder.kill()
        holder.wait()
    assert f'ROS_DOMAIN_ID {DOMAIN} is in use by another run on this host (runner PID ' \
           f'{holder.pid})' in err, err


def test_launch_holds_its_domain_while_it_lives(stubs):
    """A launch that starts its nodes holds the domain's lock: a runner on the same domain
    refuses (the lock file is taken)."""
    module, share = stubs
    _nodes(module, share)
    probe = subprocess.run(
        [sys.executable, '-c', 'import sys\n'
         'from unicycle_bringup.graph_runner import DomainLock\n'
         'try:\n    DomainLock(int(sys.argv[1]))\nexcept OSError:\n    sys.exit(7)',
         str(DOMAIN)], check=False)
    assert probe.returncode == 7


def test_launch_runs_each_node_in_its_enclave_as_the_runner_does(stubs, monkeypatch):
    """``ROS_SECURITY_ENABLE=true``: each node gets the runner's ``--enclave`` arguments
    (:func:`~unicycle_bringup.graph_runner.security_args`, one source); off: none."""
    module, share = stubs
    monkeypatch.setenv('ROS_SECURITY_ENABLE', 'true')
    nodes, _ = _nodes(module, share)
    for n in nodes:
        spec = next(s for s in GRAPH if s.name == n.kwargs['name'])
        assert n.kwargs['ros_arguments'] == security_args(spec, os.environ) == \
            ['--enclave', f'{NAMESPACE}/{spec.name}']
    for lock in module._DOMAIN_LOCKS:
        lock.release()
    module._DOMAIN_LOCKS.clear()
    monkeypatch.delenv('ROS_SECURITY_ENABLE')
    nodes, _ = _nodes(module, share)
    assert all(not n.kwargs['ros_arguments'] for n in nodes)
