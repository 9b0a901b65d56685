"""The parameters of one run: what every node gets beyond the params files.

One function, :func:`graph_node_params`, serves the graph runner, the launch file and (via
:func:`scenario_plant_params` and :func:`scenario_node_overrides`) the in-process runner,
so that the three give every node the same values.  Precedence (later wins): the params
files < the scenario's sections (initial condition, surface, ...) < its ``parameters``
section < the run's mode.  No ROS import.
"""

from __future__ import annotations

import os
import secrets
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from unicycle_model.config import ConfigError, load_robot_params, node_parameters
from unicycle_model.paramset import unflatten

from .graph import DEFAULT_GRAPH, Graph
from .locate import default_params_files
from .report import REPORT_FILE
from .spec import Scenario
from .topics import NAMESPACE

__all__ = ['RUN_ID_MAX', 'new_run_id', 'new_run_dir', 'graph_node_params', 'scenario_plant_params',
           'scenario_view_params', 'scenario_node_overrides', 'write_run_params',
           'check_params_files']

#: largest run id (``graph.run_id``): a ROS integer parameter is an int64; the messages'
#: ``run_id`` field is a uint64
RUN_ID_MAX = 2**63 - 1


def new_run_id() -> int:
    """A fresh run id: random in ``[1, RUN_ID_MAX]`` (0 means "no run"), from the OS's
    random source -- two runs (on one domain, or started in the same second) never share
    one but by a 2⁻⁶³ chance.  Made once per run by :func:`graph_node_params`: every node
    of the run gets it as ``graph.run_id``, stamps it into the ``run_id`` field of every
    message of ours the lockstep moves, and refuses a message carrying another."""
    return 1 + secrets.randbelow(RUN_ID_MAX)


def new_run_dir(runs_dir: str | Path, stem: str) -> Path:
    """Create and return a fresh run directory ``<runs_dir>/<stem>-<YYYYmmdd-HHMMSS>``
    (``-<pid>``, then ``-<pid>-<n>``, appended when that exists already): the runner's and
    the launch file's run directories.  Created with an exclusive ``mkdir``: two runs
    started in the same second (or by one process) never share one."""
    base = Path(runs_dir) / f'{stem}-{time.strftime("%Y%m%d-%H%M%S")}'
    base.parent.mkdir(parents=True, exist_ok=True)
    names = [base.name, f'{base.name}-{os.getpid()}']
    n = 2
    while True:
        name = names.pop(0) if names else f'{base.name}-{os.getpid()}-{n}'
        try:
            (base.parent / name).mkdir()
            return base.parent / name
        except FileExistsError:
            if not names:
                n += 1


def scenario_plant_params(scenario: Scenario) -> dict[str, Any]:
    """The plant's ``plant.*`` values of a scenario (names without the prefix):
    ``initial_*`` from its initial condition, ``surface`` and ``tire_pressure`` from its
    ``surface`` section, and ``environment_file`` (the scenario file itself, absolute) when
    it has a ground map, surface switches or events: the plant reads those lists from the
    file (:func:`unicycle_model.environment.load_environment`), never from a string
    parameter.

    :raises ValueError: naming the scenario when it has environment lists but no file
        (parsed from text).
    """
    ini = scenario.initial
    out: dict[str, Any] = {'initial_wheel_speed': float(ini.wheel_speed),
                           'initial_heading': float(ini.heading),
                           'initial_roll': float(ini.roll), 'initial_pitch': float(ini.pitch)}
    out.update(scenario.plant_params)
    if scenario.environment.has_lists:
        if scenario.source_path is None:
            raise ValueError(f'scenario {scenario.name!r} has a ground map, surface switches '
                             'or disturbances but no file to give the plant '
                             '(plant.environment_file); load it from a file')
        out['environment_file'] = str(Path(scenario.source_path).resolve())
    return out


def scenario_view_params(scenario: Scenario) -> dict[str, Any]:
    """The robot view's ``view.*`` values of a scenario (``robot_state``; names without the
    prefix): the initial heading (dead reckoning's start) and, when the scenario has
    environment lists, its file (floor regions and pushes are drawn from it), as the plant
    gets them (:func:`scenario_plant_params`)."""
    plant = scenario_plant_params(scenario)
    out: dict[str, Any] = {'initial_heading': plant['initial_heading']}
    if 'environment_file' in plant:
        out['environment_file'] = plant['environment_file']
    return out


def scenario_node_overrides(scenario: Scenario, files: Sequence[str | Path],
                            graph: Graph = DEFAULT_GRAPH) -> dict[str, dict[str, Any]]:
    """The scenario's ``parameters`` section, checked against the graph's node names and
    the parameters each node gets from ``files`` (a misspelt name is an error, not a
    silently ignored value; values are checked when the node builds its parameter sets).

    :raises ConfigError: for a node that is not in the graph or a parameter it does not have.
    """
    nodes = graph.names()
    unknown = sorted(set(scenario.node_params) - set(nodes))
    if unknown:
        raise ConfigError(f'scenario {scenario.name!r}: parameters for unknown node(s) '
                          f'{", ".join(unknown)}; nodes: {", ".join(nodes)}')
    for node, flat in scenario.node_params.items():
        known = node_parameters(files, f'{NAMESPACE}/{node}')
        bad = sorted(k for k in flat if k not in known)
        if bad:
            raise ConfigError(f'scenario {scenario.name!r}: parameters.{node}: unknown '
                              f'parameter(s) {", ".join(bad)} (not in '
                              f'{", ".join(Path(f).name for f in files)})')
    return {node: dict(p) for node, p in scenario.node_params.items()}


def graph_node_params(scenario: Scenario, run_dir: Path, record: bool = True,
                      mode: str | None = None, graph: Graph | None = None,
                      files: Sequence[Path] | None = None,
                      run_id: int | None = None) -> dict[str, dict[str, Any]]:
    """Per-run parameters of every node: the scenario's duration, seed, initial condition,
    environment (surface, ground map, disturbances: :func:`scenario_plant_params`, the same
    values the in-process runner applies), the participants (a list, from
    :meth:`~unicycle_scenario.graph.Graph.participants`), the run report's file
    (``run_dir/``:data:`~unicycle_scenario.report.REPORT_FILE`), the recorder's output.

    :param scenario: the scenario of the run
    :param run_dir: the run's directory (the bag goes to ``run_dir/bag``, the time
        source's report to ``run_dir/run_report.yaml``)
    :param record: include the recorder
    :param mode: ``lockstep`` or ``realtime`` (``None``: as the params files say)
    :param graph: the graph (default: :data:`~unicycle_scenario.graph.DEFAULT_GRAPH`,
        without the recorder when ``record`` is false)
    :param files: the params files (default: :func:`~unicycle_scenario.locate.default_params_files`)
    :param run_id: the run's id, given to every node as ``graph.run_id`` (``None``: a new
        one, :func:`new_run_id`; the recorder's run metadata records it)
    :returns: ``{node: nested parameters}``; node ``_all`` is every node (``/**``)
    """
    if graph is None:
        from .graph import build_graph
        graph = build_graph(record=record)
    files = list(files) if files is not None else default_params_files()
    run_id = new_run_id() if run_id is None else int(run_id)
    if not 0 <= run_id <= RUN_ID_MAX:
        raise ValueError(f'run_id = {run_id}: expected an integer in [0, {RUN_ID_MAX}]')
    params: dict[str, dict[str, Any]] = {
        graph.time_source.name: {
            'run': {'duration': float(scenario.duration), 'seed': int(scenario.seed),
                    'participants': list(graph.participants()),
                    'report_file': str(run_dir / REPORT_FILE)},
            'plant': scenario_plant_params(scenario),
        },
        graph.commander.name: {'commander': {'scenario': str(scenario.source_path)}},
    }
    for spec in graph.observers:
        if spec.name == 'robot_state':
            params[spec.name] = {'view': scenario_view_params(scenario)}
    if graph.record:
        meta = [str(f) for f in files]
        if scenario.source_path is not None:
            meta.append(str(scenario.source_path))
        params['recorder'] = {'recorder': {'output_dir': str(run_dir / 'bag'),
                                           'metadata_files': meta,
                                           'run_info': [f'scenario={scenario.name}',
                                                        f'seed={scenario.seed}',
                                                        f'mode={mode or "lockstep"}',
                                                        f'run_id={run_id}']}}
    for node, flat in scenario_node_overrides(scenario, files, graph).items():
        _merge(params.setdefault(node, {}), unflatten(flat))
    params['_all'] = {'graph': {'run_id': run_id}}
    if mode is not None:
        params['_all']['graph']['mode'] = mode
        if mode == 'realtime':
            params['_all']['use_sim_time'] = False
    return params


def _merge(into: dict[str, Any], new: Mapping[str, Any]) -> None:
    for key, value in new.items():
        if isinstance(value, Mapping) and isinstance(into.get(key), dict):
            _merge(into[key], value)
        else:
            into[key] = value


def write_run_params(path: Path, node_params: Mapping[str, Mapping[str, object]]) -> Path:
    """Write a params file ``{/**/<node>: {ros__parameters: ...}}``; node ``_all`` is ``/**``."""
    doc = {('/**' if node == '_all' else f'/**/{node}'): {'ros__parameters': dict(params)}
           for node, params in sorted(node_params.items(), key=lambda kv: kv[0] != '_all')}
    path.write_text('# generated by the graph runner for this run\n'
                    + yaml.safe_dump(doc, sort_keys=False), encoding='utf-8')
    return path


def check_params_files(files: Sequence[Path], graph: Graph = DEFAULT_GRAPH) -> None:
    """Fail early (ConfigError naming file, key, problem) on a malformed params file."""
    for node in graph.all_nodes:
        node_parameters(files, f'{NAMESPACE}/{node.name}')
    load_robot_params(files)
