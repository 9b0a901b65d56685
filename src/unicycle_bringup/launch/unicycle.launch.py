"""Launch the unicycle graph with ``ros2 launch unicycle_bringup unicycle.launch.py``.

For machines with ROS 2 Jazzy installed (launch, launch_ros).  It starts the same
processes, with the same names, namespace and params files, as the project's graph
runner (``unicycle_bringup.graph_runner.GRAPH``), which is what ``make run`` uses where
``launch`` is not available.  The scenario's per-run values (duration, seed, initial
condition) come from ``run_params:=<file>`` — e.g. the ``run_params.yaml`` the runner
writes into every run directory — or default to config/graph.yaml and plant.yaml.

Arguments: ``config_dir`` (default: the installed share/unicycle_bringup/config),
``scenario`` (name or path), ``mode`` (lockstep | realtime), ``run_params`` (extra params
file, optional), ``record`` (true | false).
"""

import os
import time

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from unicycle_bringup.graph_runner import DEFAULT_PARAMS_FILES, GRAPH, NAMESPACE


def _nodes(context):
    config_dir = LaunchConfiguration('config_dir').perform(context)
    files = [os.path.join(config_dir, f) for f in DEFAULT_PARAMS_FILES]
    run_params = LaunchConfiguration('run_params').perform(context)
    if run_params:
        files.append(run_params)
    mode = LaunchConfiguration('mode').perform(context)
    record = LaunchConfiguration('record').perform(context).lower() == 'true'
    overrides = {'graph.mode': mode}
    participants = [n.name for n in GRAPH if n.name != 'plant' and (record or n.name != 'recorder')]
    actions = []
    for spec in GRAPH:
        if spec.name == 'recorder' and not record:
            continue
        extra = dict(overrides)
        if spec.name == 'commander':
            extra['commander.scenario'] = LaunchConfiguration('scenario').perform(context)
        if spec.name == 'recorder':
            extra['recorder.output_dir'] = os.path.join(
                'runs', f'launch-{time.strftime("%Y%m%d-%H%M%S")}', 'bag')
        if spec.name == 'plant':
            extra['run.participants'] = ','.join(participants)
        if mode == 'realtime':
            extra['use_sim_time'] = False
        actions.append(Node(package=spec.package, executable=spec.executable, name=spec.name,
                            namespace=NAMESPACE.strip('/'), parameters=[*files, extra],
                            output='screen'))
    return actions


def generate_launch_description():
    share = get_package_share_directory('unicycle_bringup')
    return LaunchDescription([
        DeclareLaunchArgument('config_dir', default_value=os.path.join(share, 'config')),
        DeclareLaunchArgument('scenario', default_value='default'),
        DeclareLaunchArgument('mode', default_value='lockstep'),
        DeclareLaunchArgument('run_params', default_value=''),
        DeclareLaunchArgument('record', default_value='true'),
        OpaqueFunction(function=_nodes),
    ])
