"""A recorded run, rebuilt from its bag alone: params files, scenario, mode, overrides.

The recorder stores the exact text of every params file and of the scenario in the bag's
run metadata record (:data:`~unicycle_scenario.bag_format.RUN_METADATA_NAME`, keys
``file:<path>`` in the order of ``files``) and ``key=value`` facts (``scenario``,
``seed``, ``mode``).  :func:`recorded_run` writes those files into a directory of their
own and parses the scenario from its copy there (so that ``plant.environment_file``
points at a file that exists), giving the tools that re-drive cores (``redrive``) or
re-simulate a run (``rerun``) exactly the inputs the recorded nodes had.  A bag without
that record (not recorded by our recorder) is refused by name (:class:`NotOurBagError`).

Overrides (``--set key=value``): ``key`` is a full dotted parameter name (``lateral.law``,
``friction.method``, ``robot.sensors.sample_rate`` ...), applied to every node of the graph
that has that parameter, or ``node:key=value`` for one node; values are YAML scalars.  They
go after the scenario's own ``parameters`` section (they win), as a ``parameters`` section
of the re-run's scenario.  No ROS import.
"""

from __future__ import annotations

import dataclasses
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from unicycle_bag.bag_reader import (
    BagReadError,
    embedded_scenario_text,
    read_raw,
    read_run_metadata,
)
from unicycle_model.config import ConfigError, node_parameters
from unicycle_model.setpoints import SetpointLimits
from unicycle_scenario.bag_format import FILE_KEY_PREFIX, RUN_METADATA_NAME
from unicycle_scenario.graph import DEFAULT_GRAPH, Graph
from unicycle_scenario.spec import Scenario, load_scenario
from unicycle_scenario.topics import NAMESPACE

from .inprocess import node_paramset

__all__ = ['NotOurBagError', 'RecordedRun', 'recorded_run', 'run_from_files', 'fill_files',
           'compensator_estimates',
           'missing_hint', 'parse_overrides',
           'apply_overrides']


class NotOurBagError(BagReadError):
    """The bag has no ``unicycle_run`` metadata record: the feature named needs it."""


@dataclass(frozen=True)
class RecordedRun:
    """The inputs of a recorded run, as files on disk.

    :param bag: the bag directory
    :param files: the params files, in the order the nodes got them (copies)
    :param scenario: the scenario, parsed from its copy (``source_path`` in ``directory``)
    :param scenario_file: that copy
    :param mode: ``lockstep`` or ``realtime`` (``run_info``; ``lockstep`` when absent)
    :param info: the record's non-file entries (``scenario``, ``seed``, ``mode``,
        ``created_utc``, ``git_describe`` ...)
    :param overrides: ``{node: {name: value}}`` applied on top (see :func:`apply_overrides`)
    """

    bag: Path
    files: tuple[Path, ...]
    scenario: Scenario
    scenario_file: Path
    mode: str
    info: Mapping[str, str]
    overrides: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    def params(self, node: str, cls: type, prefix: str) -> Any:
        """Node ``node``'s parameter set ``prefix.*``: params files < the scenario's
        ``parameters`` section < the overrides
        (:func:`unicycle_sim.inprocess.node_paramset`)."""
        return node_paramset(self.files, node, cls, prefix,
                             dict(self.scenario.node_params.get(node, {})))


def _embedded_files(meta: Mapping[str, str]) -> list[tuple[str, str]]:
    """``(path, text)`` of the embedded files, in the order of the ``files`` entry."""
    order = [p for p in meta.get('files', '').splitlines() if p]
    keys = [k[len(FILE_KEY_PREFIX):] for k in meta if k.startswith(FILE_KEY_PREFIX)]
    ordered = [p for p in order if p in keys] + [p for p in keys if p not in order]
    return [(p, meta[FILE_KEY_PREFIX + p]) for p in ordered]


def recorded_run(bag: str | Path, directory: str | Path | None = None,
                 feature: str = 'this feature',
                 fill_from: Sequence[str | Path] = ()) -> RecordedRun:
    """The run recorded in ``bag``, its files written to ``directory`` (default: a fresh
    temporary directory, left for the caller).

    :param feature: the feature's name, for the refusal of a foreign bag
    :param fill_from: params files given *before* the bag's (the bag's values win): the
        values of parameters that the code has gained since the bag was recorded (an old
        bag's files lack them and the parameter sets refuse to build); e.g. the current
        ``config/`` files
    :raises NotOurBagError: when the bag has no run metadata record, or no params files
        or no scenario in it
    :raises BagReadError: when the bag cannot be read
    :raises ConfigError: when an embedded file is malformed
    """
    bag = Path(bag)
    meta = read_run_metadata(bag)
    if not meta:
        read_raw(bag)           # an empty bag is named as one (BagReadError)
        raise NotOurBagError(f'{bag}: {feature} needs the bag\'s {RUN_METADATA_NAME!r} '
                             'metadata record (params files and scenario of the run); this '
                             'bag has none (not recorded by the unicycle recorder)')
    scen = embedded_scenario_text(meta)
    if scen is None:
        raise NotOurBagError(f'{bag}: {feature}: the {RUN_METADATA_NAME!r} record holds no '
                             'scenario file')
    out = Path(tempfile.mkdtemp(prefix='unicycle_bag_run_')) if directory is None \
        else Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    scenario_file: Path | None = None
    used: set[str] = set()
    for path, text in _embedded_files(meta):
        name = Path(path).name
        while name in used:
            name = '_' + name
        used.add(name)
        copy = out / name
        copy.write_text(text, encoding='utf-8')
        if FILE_KEY_PREFIX + path == scen[0]:
            scenario_file = copy
        else:
            files.append(copy)
    if not files or scenario_file is None:
        raise NotOurBagError(f'{bag}: {feature}: the {RUN_METADATA_NAME!r} record holds no '
                             'params files')
    files = [Path(f) for f in fill_from] + files
    limits = node_paramset(files, 'lateral_controller', SetpointLimits, 'setpoint_limits')
    scenario = load_scenario(scenario_file, limits)
    info = {k: v for k, v in meta.items() if not k.startswith(FILE_KEY_PREFIX)}
    return RecordedRun(bag, tuple(files), scenario, scenario_file,
                       info.get('mode', 'lockstep') or 'lockstep', info)


def run_from_files(files: Sequence[str | Path], scenario_file: str | Path) -> RecordedRun:
    """A run not yet recorded: these params files and this scenario file (e.g. to record
    it in process with :func:`unicycle_sim.rerun.record_inprocess`)."""
    paths = tuple(Path(f) for f in files)
    limits = node_paramset(paths, 'lateral_controller', SetpointLimits, 'setpoint_limits')
    scenario = load_scenario(scenario_file, limits)
    return RecordedRun(Path(scenario_file), paths, scenario, Path(scenario_file), 'lockstep',
                       {'scenario': scenario.name, 'seed': str(scenario.seed)})


def compensator_estimates(core: Any) -> tuple[list[str], list[float], list[str]]:
    """``(names, values, fixes)`` of a friction compensator core's adapted parameters, as
    the node puts them into ``friction/state`` (``parameter_names``, ``parameters``,
    ``fixes``).  Either API of :class:`unicycle_friction.compensator.FrictionCompensator`:
    ``estimates()`` / ``estimate_names`` / ``fixes`` (chapter 3), or the earlier
    ``parameters()`` / ``parameter_names`` (no fixes)."""
    if hasattr(core, 'estimates'):
        return list(core.estimate_names), list(core.estimates()), list(core.fixes)
    return list(core.parameter_names), list(core.parameters()), []


def fill_files(arg: str | None) -> list[Path]:
    """The ``--fill-missing [DIR]`` option's params files: none (``None``), the current
    config's (``'config'``) or those of ``DIR``."""
    from unicycle_scenario.locate import default_params_files
    if arg is None:
        return []
    return default_params_files(None if arg == 'config' else arg)


def missing_hint(err: Exception) -> str:
    """A hint for an error about a parameter an old bag's files lack."""
    return (' (a bag recorded before the code gained this parameter? --fill-missing takes '
            'it from the current config/)') if 'missing parameter' in str(err) else ''


def parse_overrides(items: Sequence[str], files: Sequence[str | Path],
                    graph: Graph = DEFAULT_GRAPH) -> dict[str, dict[str, Any]]:
    """``['lateral.law=feedback_lti', 'plant:plant.fidelity=nonlinear']`` →
    ``{node: {name: value}}``: each ``key`` for every node of ``graph`` that gets it from
    ``files`` (or for the one node named before ``:``); values parsed as YAML scalars.

    :raises ConfigError: naming the entry when it is malformed, the node is unknown or no
        node has the parameter
    """
    out: dict[str, dict[str, Any]] = {}
    known = {n: node_parameters(files, f'{NAMESPACE}/{n}') for n in graph.names()}
    for item in items:
        key, sep, text = item.partition('=')
        node, colon, name = key.strip().rpartition(':')
        name = name.strip()
        if not sep or not name:
            raise ConfigError(f'--set {item!r}: expected key=value or node:key=value')
        try:
            value = yaml.safe_load(text) if text.strip() else ''
        except yaml.YAMLError as err:
            raise ConfigError(f'--set {item!r}: value is not YAML: {err}') from None
        nodes = [node] if colon else [n for n, p in known.items() if name in p]
        if colon and node not in known:
            raise ConfigError(f'--set {item!r}: unknown node {node!r}; nodes: '
                              f'{", ".join(known)}')
        nodes = [n for n in nodes if name in known[n]]
        if not nodes:
            raise ConfigError(f'--set {item!r}: no node{" " + node if colon else ""} has '
                              f'parameter {name!r} in the recorded params files')
        for n in nodes:
            out.setdefault(n, {})[name] = value
    return out


def apply_overrides(run: RecordedRun, overrides: Mapping[str, Mapping[str, Any]]
                    ) -> RecordedRun:
    """``run`` with ``overrides`` after its scenario's ``parameters`` section; the
    scenario file copy is rewritten with the merged section, so that it describes the
    re-run (a re-run's bag embeds it)."""
    if not overrides:
        return run
    merged = {n: dict(p) for n, p in run.scenario.node_params.items()}
    for node, flat in overrides.items():
        merged.setdefault(node, {}).update(flat)
    doc = yaml.safe_load(run.scenario_file.read_text(encoding='utf-8'))
    doc['parameters'] = merged
    run.scenario_file.write_text(
        f'# {run.scenario.name}, re-run of {run.bag} with overrides '
        f'{dict(overrides)}\n' + yaml.safe_dump(doc, sort_keys=False), encoding='utf-8')
    scenario = dataclasses.replace(run.scenario, node_params=merged,
                                   raw_text=run.scenario_file.read_text(encoding='utf-8'))
    all_over = {n: dict(p) for n, p in run.overrides.items()}
    for node, flat in overrides.items():
        all_over.setdefault(node, {}).update(flat)
    return dataclasses.replace(run, scenario=scenario, overrides=all_over)
