"""Launch the unicycle graph with ``ros2 launch unicycle_bringup unicycle.launch.py``.

For machines with ROS 2 Jazzy installed (launch, launch_ros).  Everything is derived
from the same data as the project's graph runner (:mod:`unicycle_bringup.graph_runner`,
which ``make run`` uses where ``launch`` is not available): the processes, their names
and order from :func:`unicycle_scenario.graph.build_graph` (``start_order``), the params
files from :data:`unicycle_scenario.locate.PARAMS_FILES`, and every node's per-run
parameters from :func:`unicycle_scenario.run_params.graph_node_params` — the scenario's
duration, seed, initial condition, surfaces, disturbances and ``parameters`` section, the
participants, the time source's report file, the recorder's output and metadata.  Like
the runner, it creates a run directory ``<runs_dir>/launch-<timestamp>/`` and writes the
per-run parameters to ``run_params.yaml`` there, which every node gets after the params
files, as with the runner.  Every node's parameters are checked before any process starts
(:func:`unicycle_bringup.run_cli.check_run`, as ``make run``: a bad value stops the launch
naming file, key, value and range, status 2, before a run directory exists); as the
runner, the run's ROS domain is locked for the launch's life
(:func:`unicycle_bringup.graph_runner.hold_domain`: a domain another run holds refuses the
launch, status 2, before any node joins), and each node runs in its SROS2 enclave when
``ROS_SECURITY_ENABLE=true`` (:func:`unicycle_bringup.graph_runner.security_args`).  When the
time source exits (end of the run, a fall, a stall, Ctrl-C) the launch shuts the other
nodes down; once they have exited it prints ``make run``'s verdict block for a completed
run (:func:`unicycle_bringup.run_cli.print_verdict`: the bag read back) and the status
line, and ``ros2 launch`` exits with the runner's statuses (0 pass, 1 fail, 2 refused,
3 stalled or a node died, 130 Ctrl-C; launch itself only knows 0 and 1, so the status is
set when the launch process exits).  Every node stops when the launch process is gone,
however it ended (SIGTERM, SIGKILL; upstream launch leaves its nodes running then):
:func:`unicycle_lockstep.parent_death.die_with_parent`.  The nodes get the loopback-only
DDS profile (``dds_profile``; :func:`unicycle_scenario.locate.dds_environment`).

Arguments: see :data:`ARGUMENTS` (``ros2 launch unicycle_bringup unicycle.launch.py
--show-args``).
"""

import atexit
import logging
import os
import sys
from collections.abc import Callable
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    LogInfo,
    OpaqueFunction,
    RegisterEventHandler,
    SetEnvironmentVariable,
)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription
from unicycle_bag.viewer_config import ViewerParams
from unicycle_bringup.arguments import check_launch_arguments
from unicycle_bringup.graph_runner import DomainBusy, hold_domain, run_domain, security_args
from unicycle_bringup.param_check import check_run_params
from unicycle_bringup.run_cli import EXIT_MEANING, print_verdict
from unicycle_model.config import ConfigError
from unicycle_scenario.graph import build_graph
from unicycle_scenario.locate import (
    dds_environment,
    default_params_files,
    find_scenario,
    node_environment,
)
from unicycle_scenario.report import read_run_report
from unicycle_scenario.run_params import (
    check_params_files,
    graph_node_params,
    new_run_dir,
    write_run_params,
)
from unicycle_scenario.spec import load_scenario
from unicycle_scenario.topics import NAMESPACE


def _nodes(context):
    try:    # every argument and node parameter, before any process and any run directory
        check_launch_arguments({arg: LaunchConfiguration(arg).perform(context)
                                for arg, _, _ in ARGUMENTS})
        config_dir = LaunchConfiguration('config_dir').perform(context)
        files = default_params_files(config_dir)
        mode = LaunchConfiguration('mode').perform(context)
        record = LaunchConfiguration('record').perform(context).lower() == 'true'
        name = LaunchConfiguration('scenario').perform(context)
        scenario_dir = (os.environ.get('UNICYCLE_SCENARIO_DIR')
                        or os.path.join(config_dir, 'scenarios'))
        user = LaunchConfiguration('run_params').perform(context)
        view = LaunchConfiguration('viewer').perform(context).lower() == 'true'
        graph = build_graph(record=record, view=view)
        scenario = load_scenario(find_scenario(name, scenario_dir))
        check_params_files(files, graph)
        check_run_params(scenario, files, graph, mode, after=[Path(user)] if user else [],
                         mode_source='mode')
        _hold(hold_domain(run_domain()))    # as the runner: a domain another run holds
    except (ConfigError, FileNotFoundError, ValueError, DomainBusy) as err:
        print(f'run: {"ROS_DOMAIN_ID: " if isinstance(err, DomainBusy) else ""}{err}',
              file=sys.stderr, flush=True)
        _at_exit(lambda: _end(2))       # the runner's status for it
        return [EmitEvent(event=Shutdown(reason='refused: a malformed scenario, params file '
                                                'or argument'))]
    # absolute: the nodes get run_params.yaml and their output paths from it
    runs_dir = os.path.abspath(LaunchConfiguration('runs_dir').perform(context))
    run_dir = new_run_dir(runs_dir, 'launch')
    node_params = graph_node_params(scenario, run_dir, record=record, mode=mode, graph=graph,
                                    files=files)
    if view:        # checked above (check_launch_arguments)
        node_params['viewer'] = {'viewer': {
            'port': int(LaunchConfiguration('viewer_port').perform(context))}}
    # the nodes get the run's parameters as the runner gives them: a params file (a launch
    # parameter dict would reach rcl through launch_ros's own YAML dump, which writes
    # lists as !!python/tuple)
    run_params = write_run_params(run_dir / 'run_params.yaml', node_params)
    params = [*(str(f) for f in files), str(run_params), *([user] if user else [])]
    dds = dds_environment(LaunchConfiguration('dds_profile').perform(context) or 'none',
                          config_dir)
    # SROS2 as the runner: each node in its own enclave when ROS_SECURITY_ENABLE=true
    nodes = {spec.name: Node(package=spec.package, executable=spec.executable, name=spec.name,
                             namespace=NAMESPACE.strip('/'), parameters=params, output='screen',
                             ros_arguments=security_args(spec, os.environ))
             for spec in graph.start_order}
    # the run ends when the time source ends it (duration, fall, stall): stop the others,
    # and exit with its status, after the verdict block when it completed
    source = graph.time_source.name

    def ended(event, _context):
        code = exit_status(event.returncode)
        _at_exit(lambda: _end(code, scenario, run_dir, mode) if record else _end(code))
        return [LogInfo(msg=f'{source} ended the run: exit {event.returncode}'),
                EmitEvent(event=Shutdown(reason=f'{source} ended the run (exit '
                                                f'{event.returncode})'))]
    watch = RegisterEventHandler(OnProcessExit(target_action=nodes[source], on_exit=ended))
    env = [SetEnvironmentVariable(k, v) for k, v in sorted({**dds, **node_environment()}.items())]
    return [*env, LogInfo(msg=f'run directory {run_dir}; DDS: {dds}'), *nodes.values(), watch]


#: the domain lock of this launch (:func:`unicycle_bringup.graph_runner.hold_domain`): held
#: while the launch process lives, released by the kernel when it exits
_DOMAIN_LOCKS: list = []


def _hold(lock) -> None:
    if lock is not None:
        _DOMAIN_LOCKS.append(lock)


def exit_status(returncode: int | None) -> int:
    """The launch's exit status for the time source's: 0 pass, 1 fail, 2 refused
    parameters, 3 stalled or a node died; 130 when a SIGINT (Ctrl-C) stopped it; 3 when
    anything else ended it (SIGTERM, a kill: it died)."""
    if returncode in (0, 1, 2, 3, 130):
        return returncode
    return 3


def _end(code: int, scenario=None, run_dir: Path | None = None, mode: str = '') -> int:
    """Once every node has exited: the verdict block of ``make run`` for a completed run
    (its status: pass 0, fail 1; 3 when the bag cannot be judged), the status line; the
    launch's exit status."""
    if code in (0, 1) and scenario is not None and run_dir is not None:
        try:
            report = read_run_report(run_dir)
            code = print_verdict(scenario, run_dir, mode, report.real_time_factor
                                 if report is not None else float('nan'), report)
        except (OSError, ValueError) as err:
            print(f'run: the run cannot be judged: {err}', file=sys.stderr)
            code = 3
    print(f'run: exit status {code} ({EXIT_MEANING.get(code, "?")})',
          file=sys.stderr if code else sys.stdout)
    return code


_END: list[Callable[[], int]] = []


def _at_exit(end: Callable[[], int]) -> None:
    """Run ``end`` when the launch process exits -- after launch has stopped every node --
    and exit with its status (``ros2 launch`` returns only 0 or 1): an ``atexit`` hook, run
    first (last registered), that prints, flushes and ends the process.  Once."""
    if _END:
        return
    _END.append(end)

    def hook() -> None:
        code = end()
        logging.shutdown()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    atexit.register(hook)


#: the launch arguments: name, default (``None``: computed), description
ARGUMENTS = (
    ('config_dir', None, 'directory of the params files (robot, graph, plant, control, '
     'friction .yaml) and scenarios/; default: the installed share/unicycle_bringup/config '
     '(rebuilt by make setup after a config/ edit)'),
    ('scenario', 'default', 'scenario: a name in <config_dir>/scenarios (default, push, '
     'straight, ...) or a path to a scenario YAML file'),
    ('mode', 'lockstep', 'lockstep (the plant owns simulated time, deterministic, as fast '
     'as the graph goes) or realtime (18.2 Hz wall clock)'),
    ('run_params', '', 'an extra params file given to every node last (it overrides '
     'everything else, e.g. -p style changes: see README "Parameters"); empty: none'),
    ('record', 'true', 'true: start the recorder (bag in <runs_dir>/launch-<timestamp>/bag); '
     'false: no recorder'),
    ('runs_dir', 'runs', 'where the run directory launch-<timestamp>/ is created (run_params.'
     'yaml, run_report.yaml, bag/)'),
    ('viewer', 'false', 'true: the live viewer, every topic on a Foxglove WebSocket server '
     '(Foxglove app: Open connection -> ws://localhost:<viewer_port>), off the step path'),
    ('viewer_port', str(ViewerParams().port),
     'TCP port of the live viewer (0: any free port, logged)'),
    ('dds_profile', None, 'Fast DDS profile of the nodes: default the shipped loopback-only '
     'config/dds/fastdds_localhost.xml; empty: none (to go off-host, with '
     'ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET); or a path'),
)


def generate_launch_description():
    share = get_package_share_directory('unicycle_bringup')
    defaults = {'config_dir': os.path.join(share, 'config'),
                'dds_profile': os.path.join(share, 'config', 'dds', 'fastdds_localhost.xml')}
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=defaults.get(name, default) or '',
                                description=text)
          for name, default, text in ARGUMENTS),
        OpaqueFunction(function=_nodes),
    ])
