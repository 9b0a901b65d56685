"""Reading ROS 2 params YAML files without ROS, the way rcl applies them to a node.

The in-process runner, the design tools and the tests read ``config/*.yaml`` through
this module; the nodes get the same files through ``--ros-args --params-file``.  Errors
name the file, the key and the problem (:class:`ConfigError`).
"""

from __future__ import annotations

import copy
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import yaml

from .paramset import ParameterError, ParamSet, flatten, unflatten

if TYPE_CHECKING:
    from .params import RobotParams

__all__ = ['ConfigError', 'read_yaml', 'node_parameters', 'load_paramset', 'load_robot_params']


class ConfigError(ValueError):
    """A params or scenario file is malformed; the message names file, key and problem."""


#: libyaml's parser when PyYAML has it (the same safe constructors; parsing ~10x faster:
#: params files are read for every node of every in-process run and campaign run)
_SafeLoader: Any = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


class _ParamsLoader(_SafeLoader):  # type: ignore[misc]
    """Safe YAML, plus the ``!!python/tuple`` tag that launch_ros writes for a list given
    in a launch file's parameter dict (read as a list, as rcl reads it)."""


_ParamsLoader.add_constructor(
    'tag:yaml.org,2002:python/tuple',
    lambda loader, node: loader.construct_sequence(node))


#: parsed files by their text: a file is parsed again whenever its text changed
_PARSED: dict[str, Any] = {}
_PARSED_MAX = 256


def read_yaml(path: str | Path) -> Any:
    """Parse one YAML file; raise :class:`ConfigError` naming the file on any problem.

    The file is read every time; a text already parsed is not parsed again (each call
    returns its own copy).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as err:
        raise ConfigError(f'{path}: cannot read: {err.strerror or err}') from None
    key = text
    if key in _PARSED:
        return copy.deepcopy(_PARSED[key])
    try:
        doc = yaml.load(text, Loader=_ParamsLoader)  # noqa: S506 - a SafeLoader subclass
        if len(_PARSED) >= _PARSED_MAX:
            _PARSED.clear()
        _PARSED[key] = doc
        return copy.deepcopy(doc)
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' line {mark.line + 1} column {mark.column + 1}' if mark else ''
        problem = getattr(err, 'problem', None) or str(err)
        raise ConfigError(f'{path}:{where}: not valid YAML: {problem}') from None


def _pattern_to_regex(pattern: str) -> re.Pattern[str]:
    """rcl node-name wildcards: ``/**`` any number of tokens, ``*`` one token."""
    if not pattern.startswith('/'):
        pattern = '/' + pattern
    out = ''
    for token in pattern.strip('/').split('/'):
        if token == '**':
            out += '(/[^/]+)*'
        elif token == '*':
            out += '/[^/]+'
        else:
            out += '/' + re.escape(token)
    return re.compile(out + '$')


def node_parameters(files: Iterable[str | Path], node_fqn: str) -> dict[str, Any]:
    """Flat ``{name: value}`` that rcl would give node ``node_fqn`` from these files.

    Later files and later matching entries override earlier ones, as with several
    ``--params-file`` arguments.

    :param files: params YAML files, in command-line order.
    :param node_fqn: fully qualified node name, e.g. ``'/unicycle/plant'``.
    :raises ConfigError: when a file is not a params file.
    """
    result: dict[str, Any] = {}
    for path in files:
        doc = read_yaml(path)
        if not isinstance(doc, Mapping):
            raise ConfigError(f'{path}: expected a mapping of node names at the top level')
        for node_key, body in doc.items():
            if not isinstance(body, Mapping) or 'ros__parameters' not in body:
                raise ConfigError(f'{path}: key {node_key!r}: expected a mapping with '
                                  "'ros__parameters'")
            params = body['ros__parameters']
            if not isinstance(params, Mapping):
                raise ConfigError(f'{path}: key {node_key}.ros__parameters: expected a mapping')
            if _pattern_to_regex(str(node_key)).match(node_fqn):
                result.update(flatten(params))
    return result


P = TypeVar('P', bound=ParamSet)


def load_paramset(files: Iterable[str | Path], node_fqn: str, cls: type[P], prefix: str,
                  overrides: Mapping[str, Any] | None = None) -> P:
    """The parameter set ``prefix.*`` that node ``node_fqn`` gets from these params files:
    the one loader of parameter sets outside ROS (the nodes get the same values from rcl).

    :param files: params YAML files, in command-line order.
    :param node_fqn: fully qualified node name, e.g. ``'/unicycle/plant'``.
    :param cls: the :class:`~unicycle_model.paramset.ParamSet` subclass to build.
    :param prefix: its dotted parameter prefix, e.g. ``'robot'``.
    :param overrides: flat ``{name: value}`` (full dotted names) applied last, as a run's
        own parameters are.
    :raises ConfigError: naming the file(s) and the problem when a value is missing or bad.
    """
    files = [Path(f) for f in files]
    flat = node_parameters(files, node_fqn)
    flat.update(overrides or {})
    mine = {k[len(prefix) + 1:]: v for k, v in flat.items() if k.startswith(prefix + '.')}
    try:
        return cls.from_mapping(unflatten(mine), prefix)
    except ParameterError as err:
        names = ', '.join(str(f) for f in files)
        raise ConfigError(f'{names}: node {node_fqn}: {err}') from None


def load_robot_params(files: Iterable[str | Path],
                      node_fqn: str = '/unicycle/plant') -> RobotParams:
    """The :class:`~unicycle_model.params.RobotParams` in these params files.

    :raises ConfigError: naming the file(s) and the problem when a value is missing or bad.
    """
    from .params import RobotParams
    return load_paramset(files, node_fqn, RobotParams, 'robot')
