"""Every node's parameters checked before any process starts: the nodes' own parameter sets.

Each executable of the graph declares its parameters from :class:`~unicycle_model.paramset.ParamSet`
dataclasses (:func:`unicycle_ros.params.declare_params`); :data:`NODE_PARAM_SETS` names
them per executable, and :func:`check_graph_params` builds each set from what rcl would give
the node (:func:`unicycle_model.config.node_parameters` over the params files, the run's
``run_params.yaml`` last), so that a value a node would refuse at start-up (a string for
``plant.fall_angle``, ``design_points: -5``, a truncated file) stops the run before anything
starts, with the file, the key, the value and the allowed range (exit status 2).  It also
refuses a key that no node the params-file section reaches declares (a misspelt name would
otherwise be ignored by rcl and the node would run on its default).

``test_node_param_sets_match_what_the_nodes_declare`` keeps :data:`NODE_PARAM_SETS` true:
it starts each node in-process and compares its declared parameters with this table.
"""

from __future__ import annotations

import importlib
import re
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from unicycle_model.config import ConfigError, node_parameters, read_yaml
from unicycle_model.paramset import ParameterError, ParamSet, flatten
from unicycle_scenario.graph import DEFAULT_GRAPH, Graph, NodeSpec
from unicycle_scenario.run_params import graph_node_params, write_run_params
from unicycle_scenario.spec import Scenario
from unicycle_scenario.topics import NAMESPACE

__all__ = ['NODE_PARAM_SETS', 'EXTRA_PARAMETERS', 'declared_names', 'check_graph_params',
           'check_run_params']

_GRAPH = ('unicycle_lockstep.graph_params:GraphParams', 'graph')
_ROBOT = ('unicycle_model.params:RobotParams', 'robot')
_LIMITS = ('unicycle_model.setpoints:SetpointLimits', 'setpoint_limits')

#: ``(package, executable) -> ((module:Class, prefix), ...)``: the parameter sets each
#: executable declares (``GraphNode`` declares ``graph.*``; the step nodes that take a
#: setpoint ``setpoint_limits.*``)
NODE_PARAM_SETS: dict[tuple[str, str], tuple[tuple[str, str], ...]] = {
    ('unicycle_plant', 'plant'): (
        _GRAPH, _ROBOT, ('unicycle_plant.params:PlantParams', 'plant'),
        ('unicycle_lockstep.lockstep_master:RunParams', 'run')),
    ('unicycle_teleop', 'commander'): (
        _GRAPH, _ROBOT, ('unicycle_teleop.teleop_params:CommanderParams', 'commander'),
        ('unicycle_teleop.teleop_params:TeleopParams', 'teleop'), _LIMITS),
    ('unicycle_control', 'longitudinal_controller'): (
        _GRAPH, _LIMITS, _ROBOT, ('unicycle_control.params:LongitudinalParams', 'longitudinal')),
    ('unicycle_control', 'lateral_controller'): (
        _GRAPH, _LIMITS, _ROBOT, ('unicycle_control.params:LateralParams', 'lateral')),
    ('unicycle_friction', 'friction_compensator'): (
        _GRAPH, _ROBOT, ('unicycle_friction.compensator:CompensatorParams', 'friction')),
    ('unicycle_bag', 'recorder'): (
        ('unicycle_bag.recorder_config:RecorderParams', 'recorder'),),
    ('unicycle_bag', 'viewer'): (('unicycle_bag.viewer_config:ViewerParams', 'viewer'),),
    ('unicycle_viz', 'robot_state'): (
        _GRAPH, _LIMITS, _ROBOT, ('unicycle_viz.view_params:ViewParams', 'view')),
}

#: parameters declared outside a parameter set (every rclpy node: ``use_sim_time``; the
#: recorder's string arrays)
EXTRA_PARAMETERS: dict[tuple[str, str], frozenset[str]] = {
    ('unicycle_bag', 'recorder'): frozenset(
        {'recorder.topics', 'recorder.metadata_files', 'recorder.run_info'}),
}
_EVERY_NODE = frozenset({'use_sim_time', 'start_type_description_service'})


def _rcl_names(flat: dict[str, Any]) -> dict[str, Any]:
    """Keys as rcl reads them: YAML's ``null``/``true``/``false`` keys are names to rcl
    (a key ``null:`` names the parameter ``null``), not ``None``/``True``/``False``."""
    words = {'None': 'null', 'True': 'true', 'False': 'false'}
    return {'.'.join(words.get(w, w) for w in k.split('.')): v for k, v in flat.items()}


def _params(files: Sequence[Path], fqn: str) -> dict[str, Any]:
    return _rcl_names(node_parameters(files, fqn))


def _param_sets(spec: NodeSpec) -> list[tuple[type[ParamSet], str]]:
    try:
        entries = NODE_PARAM_SETS[(spec.package, spec.executable)]
    except KeyError:
        raise ConfigError(f'node {spec.name}: {spec.package}/{spec.executable} has no entry in '
                          'unicycle_bringup.param_check.NODE_PARAM_SETS') from None
    out = []
    for target, prefix in entries:
        module, _, cls = target.partition(':')
        out.append((getattr(importlib.import_module(module), cls), prefix))
    return out


def declared_names(spec: NodeSpec) -> frozenset[str]:
    """Every parameter name the node ``spec`` declares."""
    names = {name for cls, prefix in _param_sets(spec) for name, *_ in cls.specs(prefix)}
    return frozenset(names) | _EVERY_NODE | EXTRA_PARAMETERS.get(
        (spec.package, spec.executable), frozenset())


def _fqn(spec: NodeSpec) -> str:
    return f'{NAMESPACE}/{spec.name}'


def _section_regex(pattern: str) -> re.Pattern[str]:
    # the node-name patterns of rcl params files: ``/**`` any namespaces, ``*`` one token
    out = re.escape(pattern).replace(r'/\*\*', '(/[^/]+)*').replace(r'\*', '[^/]*')
    return re.compile(out + r'\Z')


def _unknown_keys(files: Sequence[Path], nodes: Sequence[NodeSpec],
                  names: dict[str, frozenset[str]], labels: Mapping[Path, str]) -> None:
    for path in files:
        doc = read_yaml(path)
        if not isinstance(doc, dict):
            continue                              # node_parameters reports it
        for section, body in doc.items():
            if not isinstance(body, dict) or not isinstance(body.get('ros__parameters'), dict):
                continue
            matched = [n for n in nodes if _section_regex(str(section)).match(_fqn(n))]
            if not matched:
                continue
            allowed = frozenset().union(*(names[n.name] for n in matched))
            bad = sorted(k for k in _rcl_names(flatten(body['ros__parameters']))
                         if k not in allowed)
            if bad:
                who = ', '.join(n.name for n in matched)
                raise ConfigError(f'{labels.get(path, path)}: {section}: unknown parameter(s) '
                                  f'{", ".join(bad)}: '
                                  f'declared by none of the nodes this section reaches ({who})')


def _where(files: Sequence[Path], fqn: str, message: str, labels: Mapping[Path, str]) -> str:
    """The last file giving node ``fqn`` a parameter that ``message`` names (as
    ``labels`` names it)."""
    hits = []
    for path in files:
        for key in _params([path], fqn):
            if re.search(rf'(?<![\w.]){re.escape(key)}(?![\w])', message):
                hits.append(labels.get(path, str(path)))
    return hits[-1] if hits else ', '.join(labels.get(f, str(f)) for f in files)


def check_graph_params(files: Iterable[str | Path], graph: Graph = DEFAULT_GRAPH,
                       labels: Mapping[Path, str] | None = None) -> None:
    """Build every node's parameter sets from ``files`` as the node would.

    :param files: the params files every node gets, in order (``run_params.yaml`` last)
    :param graph: the graph whose nodes are checked
    :param labels: how an error names a file (a generated one: what the user wrote that
        it holds); default its path
    :raises ConfigError: naming the file, the node, the key, the value and the allowed
        range; or an unknown key with its file and section
    """
    paths = [Path(f) for f in files]
    labels = {Path(k): v for k, v in (labels or {}).items()}
    nodes = list(graph.all_nodes)
    names = {n.name: declared_names(n) for n in nodes}
    _unknown_keys(paths, nodes, names, labels)
    for node in nodes:
        flat = _params(paths, _fqn(node))
        extra = EXTRA_PARAMETERS.get((node.package, node.executable), frozenset())
        for cls, prefix in _param_sets(node):
            mine = {k[len(prefix) + 1:]: v for k, v in flat.items()
                    if k.startswith(prefix + '.') and k not in extra}
            try:
                cls.from_mapping(mine, prefix)
            except ParameterError as err:
                raise ConfigError(f'{_where(paths, _fqn(node), str(err), labels)}: node '
                                  f'{node.name}: {err}') from None


def check_run_params(scenario: Scenario, files: Sequence[Path], graph: Graph = DEFAULT_GRAPH,
                     mode: str | None = None, source: str | None = None,
                     overrides: Sequence[tuple[str, Mapping[str, Mapping[str, object]]]] = (),
                     after: Sequence[Path] = (), mode_source: str = '--mode') -> None:
    """Every node's parameters for a run of ``scenario`` -- the params files, the scenario's
    sections and its ``parameters``, then ``overrides`` -- checked as the nodes will build
    them, before anything starts.  The run's parameters are written to a temporary
    directory; an error names what the user wrote instead: ``source`` (default the
    scenario's file) for the scenario's values, each override's label for its own.

    :param overrides: ``(label, {node: nested parameters})`` given after the scenario's
        (e.g. ``('--pace', {'plant': {'graph': {'pace': 2.0}}})``)
    :param mode: ``lockstep`` or ``realtime`` (``graph.mode``; ``None``: the params files')
    :param after: params files given last (the launch file's ``run_params``)
    :param mode_source: how the user gave ``mode``, for the message
    :raises ConfigError: naming the file or argument, the node, the key, the value and
        the range
    """
    where = source or (f'scenario {scenario.source_path}' if scenario.source_path is not None
                       else f'scenario {scenario.name!r}')
    with tempfile.TemporaryDirectory(prefix='unicycle-check-') as tmp:
        probe = Path(tmp)
        params = graph_node_params(scenario, probe, graph=graph, files=files)
        generated = [write_run_params(probe / 'run_params.yaml', params)]
        labels = {generated[0]: where}
        if mode is not None:
            overrides = [(mode_source, {'_all': {'graph': {'mode': mode}}}), *overrides]
        for i, (label, values) in enumerate(overrides):
            generated.append(write_run_params(probe / f'override_{i}.yaml', values))
            labels[generated[-1]] = label
        check_graph_params([*files, *generated, *after], graph, labels)
