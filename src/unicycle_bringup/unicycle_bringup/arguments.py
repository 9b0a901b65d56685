"""The runner's and the launch file's arguments, checked before anything starts.

``make run`` (:mod:`unicycle_bringup.run_cli`) and ``ros2 launch unicycle_bringup
unicycle.launch.py`` check their arguments here, with the node parameters
(:func:`unicycle_bringup.param_check.check_run_params`), before a run directory is made or
a process starts: a bad one is refused at once (exit status 2) naming the argument, the
value and what is allowed.  A value that ends up as a node parameter (``--pace`` is
``graph.pace``) is checked against that parameter's own range, not a copy of it.
No ROS import.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from unicycle_model.config import ConfigError

from .graph_runner import DOMAIN_GAIN, PORT_BASE

__all__ = ['DOMAIN_ID_MAX', 'domain_id', 'tcp_port', 'runs_dir', 'existing_file',
           'existing_dir', 'check_launch_arguments']

#: the largest ROS_DOMAIN_ID: the RTPS port mapping puts domain d's user unicast port of
#: participant 0 at ``PORT_BASE + DOMAIN_GAIN * d + 11`` (d3 = 11), which must be a UDP port
#: (<= 65535): 232 (Fast DDS refuses 233 and above at start-up, "Calculated port number is
#: too high"; the ROS 2 documentation gives the same 0-232)
DOMAIN_ID_MAX = (65535 - PORT_BASE - 11) // DOMAIN_GAIN


def domain_id(value: str | int, source: str) -> int:
    """A ``ROS_DOMAIN_ID`` checked: an integer in ``[0, DOMAIN_ID_MAX]``.

    :param value: as given (``--domain-id``, ``$ROS_DOMAIN_ID``)
    :param source: how the user gave it, for the message
    :raises ConfigError: naming ``source``, the value and the range
    """
    try:
        number = int(str(value).strip(), 10)
    except ValueError:
        raise ConfigError(f'{source} = {value!r}: expected an integer in '
                          f'[0, {DOMAIN_ID_MAX}]') from None
    if not 0 <= number <= DOMAIN_ID_MAX:
        raise ConfigError(f'{source} = {number} is out of range [0, {DOMAIN_ID_MAX}] (the '
                          'RTPS port of a higher domain is beyond 65535)')
    return number


def tcp_port(value: str | int, source: str) -> int:
    """A TCP port checked: an integer in ``[0, 65535]`` (0: any free port).

    :param source: how the user gave it, for the message
    :raises ConfigError: naming ``source``, the value and the range
    """
    try:
        port = int(str(value).strip(), 10)
    except ValueError:
        port = -1
    if not 0 <= port <= 65535:
        raise ConfigError(f'{source} = {value!r}: expected a TCP port in [0, 65535] '
                          '(0: any free port)')
    return port


def _writable_dir(path: Path) -> Path | None:
    """The nearest existing ancestor of ``path`` (itself included), when it is a writable
    directory, else ``None``."""
    for p in (path, *path.parents):
        if p.exists():
            return p if p.is_dir() and os.access(p, os.W_OK | os.X_OK) else None
    return None


def runs_dir(path: str | Path, source: str) -> Path:
    """A directory runs can be made in: an existing writable directory, or a path that can
    be created (its nearest existing ancestor a writable directory).

    :raises ConfigError: naming ``source`` and the path
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ConfigError(f'{source} = {str(path)!r}: exists and is not a directory')
    if _writable_dir(p) is None:
        raise ConfigError(f'{source} = {str(path)!r}: cannot create a run directory there '
                          '(not writable)')
    return p


def existing_file(path: str | Path, source: str) -> Path:
    """A readable file.

    :raises ConfigError: naming ``source`` and the path
    """
    p = Path(path)
    if not (p.is_file() and os.access(p, os.R_OK)):
        raise ConfigError(f'{source} = {str(path)!r}: no such readable file')
    return p


def existing_dir(path: str | Path, source: str) -> Path:
    """An existing directory.

    :raises ConfigError: naming ``source`` and the path
    """
    if not Path(path).is_dir():
        raise ConfigError(f'{source} = {str(path)!r}: no such directory')
    return Path(path)


def check_launch_arguments(values: Mapping[str, str],
                           environ: Mapping[str, str] = os.environ) -> None:
    """The launch file's arguments (``name:=value``) and ``$ROS_DOMAIN_ID``, checked before
    a run directory is made: the directories and files exist, ``record`` and ``viewer``
    are ``true`` or ``false``, ``viewer_port`` is a TCP port, the domain is in range
    (``mode`` is ``graph.mode``: checked with the node parameters,
    :func:`unicycle_bringup.param_check.check_run_params`).

    :param values: the launch arguments by name, as performed
    :raises ConfigError: naming the argument, the value and what is allowed
    """
    existing_dir(values['config_dir'], 'config_dir')
    for flag in ('record', 'viewer'):
        if flag in values and values[flag].lower() not in ('true', 'false'):
            raise ConfigError(f'{flag} = {values[flag]!r}: expected true or false')
    if 'viewer_port' in values:
        tcp_port(values['viewer_port'], 'viewer_port')
    if values.get('run_params'):
        existing_file(values['run_params'], 'run_params')
    if values.get('dds_profile'):
        existing_file(values['dds_profile'], 'dds_profile')
    runs_dir(values['runs_dir'], 'runs_dir')
    env = environ.get('ROS_DOMAIN_ID', '').strip()
    if env:
        domain_id(env, '$ROS_DOMAIN_ID')
