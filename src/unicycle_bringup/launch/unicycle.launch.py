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
files, as with the runner.  When the time source exits (end of the run, a fall, a stall)
the launch shuts the other nodes down.

Arguments: ``config_dir`` (default: the installed share/unicycle_bringup/config),
``scenario`` (name in ``<config_dir>/scenarios`` or a path), ``mode`` (lockstep |
realtime), ``run_params`` (extra params file given last, optional: it overrides),
``record`` (true | false), ``runs_dir`` (default ``runs``).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription
from unicycle_scenario.graph import build_graph
from unicycle_scenario.locate import default_params_files, find_scenario
from unicycle_scenario.run_params import graph_node_params, new_run_dir, write_run_params
from unicycle_scenario.spec import load_scenario
from unicycle_scenario.topics import NAMESPACE


def _nodes(context):
    config_dir = LaunchConfiguration('config_dir').perform(context)
    files = default_params_files(config_dir)
    mode = LaunchConfiguration('mode').perform(context)
    record = LaunchConfiguration('record').perform(context).lower() == 'true'
    name = LaunchConfiguration('scenario').perform(context)
    scenario_dir = os.environ.get('UNICYCLE_SCENARIO_DIR') or os.path.join(config_dir,
                                                                           'scenarios')
    scenario = load_scenario(find_scenario(name, scenario_dir))
    graph = build_graph(record=record)
    # absolute: the nodes get run_params.yaml and their output paths from it
    runs_dir = os.path.abspath(LaunchConfiguration('runs_dir').perform(context))
    run_dir = new_run_dir(runs_dir, 'launch')
    node_params = graph_node_params(scenario, run_dir, record=record, mode=mode, graph=graph,
                                    files=files)
    # the nodes get the run's parameters as the runner gives them: a params file (a launch
    # parameter dict would reach rcl through launch_ros's own YAML dump, which writes
    # lists as !!python/tuple)
    run_params = write_run_params(run_dir / 'run_params.yaml', node_params)
    user = LaunchConfiguration('run_params').perform(context)
    params = [*(str(f) for f in files), str(run_params), *([user] if user else [])]
    nodes = {spec.name: Node(package=spec.package, executable=spec.executable, name=spec.name,
                             namespace=NAMESPACE.strip('/'), parameters=params, output='screen')
             for spec in graph.start_order}
    # the run ends when the time source ends it (duration, fall, stall): stop the others
    ended = RegisterEventHandler(OnProcessExit(
        target_action=nodes[graph.time_source.name],
        on_exit=[EmitEvent(event=Shutdown(reason=f'{graph.time_source.name} ended the run'))]))
    return [*nodes.values(), ended]


def generate_launch_description():
    share = get_package_share_directory('unicycle_bringup')
    return LaunchDescription([
        DeclareLaunchArgument('config_dir', default_value=os.path.join(share, 'config')),
        DeclareLaunchArgument('scenario', default_value='default'),
        DeclareLaunchArgument('mode', default_value='lockstep'),
        DeclareLaunchArgument('run_params', default_value=''),
        DeclareLaunchArgument('record', default_value='true'),
        DeclareLaunchArgument('runs_dir', default_value='runs'),
        OpaqueFunction(function=_nodes),
    ])
