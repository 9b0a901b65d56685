"""Where the configuration lives: the one locator of params files and scenarios.

The config directory holds ``robot.yaml``, ``graph.yaml``, ``plant.yaml``,
``control.yaml``, ``friction.yaml``, ``teleop.yaml`` and ``scenarios/``.  It is found, in order:

1. ``$UNICYCLE_CONFIG_DIR``;
2. ``config/`` in the current directory or one of its parents (a workspace checkout);
3. ``config/`` above this source file (running from the source tree);
4. ``share/unicycle_bringup/config`` in a prefix of ``$AMENT_PREFIX_PATH`` (installed,
   where ``ros2 launch`` and ``ros2 run`` find it).

Scenarios are ``<config>/scenarios/*.yaml`` unless ``$UNICYCLE_SCENARIO_DIR`` says otherwise.
No ROS import (the installed location is read from ``AMENT_PREFIX_PATH`` directly).
"""

from __future__ import annotations

import os
from pathlib import Path

from unicycle_model.config import ConfigError

__all__ = ['PARAMS_FILES', 'INSTALL_PACKAGE', 'config_dir', 'default_params_files',
           'DDS_PROFILE', 'LOCALHOST_RANGE', 'dds_environment',
           'scenario_dir', 'scenario_names', 'find_scenario']

#: The params files every node gets, in ``--params-file`` order (later ones override).
PARAMS_FILES = ('robot.yaml', 'graph.yaml', 'plant.yaml', 'control.yaml', 'friction.yaml',
                'teleop.yaml')
#: The package whose share directory holds the installed config.
INSTALL_PACKAGE = 'unicycle_bringup'
_MARKER = 'robot.yaml'


def _candidates() -> list[Path]:
    out: list[Path] = []
    for start in (Path.cwd(), Path(__file__).resolve().parent):
        out += [p / 'config' for p in (start, *start.parents)]
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            out.append(Path(prefix) / 'share' / INSTALL_PACKAGE / 'config')
    return out


def config_dir() -> Path:
    """The config directory (see the module docstring for the search order).

    :raises ConfigError: when ``$UNICYCLE_CONFIG_DIR`` is not a config directory, or none
        is found.
    """
    env = os.environ.get('UNICYCLE_CONFIG_DIR')
    if env:
        if not (Path(env) / _MARKER).is_file():
            raise ConfigError(f'UNICYCLE_CONFIG_DIR={env}: no {_MARKER} there')
        return Path(env)
    for candidate in _candidates():
        if (candidate / _MARKER).is_file():
            return candidate
    raise ConfigError('no config directory found: set UNICYCLE_CONFIG_DIR, run from the '
                      'workspace (config/), or source an install space')


def default_params_files(directory: str | Path | None = None) -> list[Path]:
    """The params files every node gets, in order (:data:`PARAMS_FILES`)."""
    base = Path(directory) if directory is not None else config_dir()
    return [base / f for f in PARAMS_FILES]


def scenario_dir() -> Path:
    """The directory of the named scenarios: ``$UNICYCLE_SCENARIO_DIR``, else
    ``<config>/scenarios``.

    :raises ConfigError: when it does not exist
    """
    env = os.environ.get('UNICYCLE_SCENARIO_DIR')
    path = Path(env) if env else config_dir() / 'scenarios'
    if not path.is_dir():
        raise ConfigError(f'{"UNICYCLE_SCENARIO_DIR=" if env else ""}{path}: '
                          'not a scenario directory')
    return path


def scenario_names(directory: str | Path | None = None) -> list[str]:
    """Names (file stems) of the scenarios in ``directory`` (default :func:`scenario_dir`)."""
    directory = Path(directory) if directory is not None else scenario_dir()
    return sorted(p.stem for p in directory.glob('*.yaml'))


def find_scenario(name_or_path: str | Path, directory: str | Path | None = None) -> Path:
    """The file of a scenario given by name (``'default'``) or by path.

    :raises ConfigError: when there is no such scenario (the message lists the known ones)
    """
    candidate = Path(name_or_path)
    if candidate.suffix in ('.yaml', '.yml') or candidate.parent != Path('.'):
        if not candidate.is_file():
            raise ConfigError(f'{candidate}: scenario file does not exist')
        return candidate
    directory = Path(directory) if directory is not None else scenario_dir()
    path = directory / f'{name_or_path}.yaml'
    if not path.is_file():
        known = ', '.join(scenario_names(directory)) or 'none'
        raise ConfigError(f'{path}: no scenario named {str(name_or_path)!r}; known in '
                          f'{directory}: {known}')
    return path


#: the Fast DDS profile that keeps the graph on loopback, relative to the config directory
DDS_PROFILE = Path('dds') / 'fastdds_localhost.xml'
#: ``ROS_AUTOMATIC_DISCOVERY_RANGE`` of the graph's nodes with a profile of ours: the
#: profile's own transports, UDP on 127.0.0.1 only.  rmw_fastrtps's ``LOCALHOST`` adds a
#: shared-memory transport to any profile; through it, the step thread of a realtime
#: time source pushed each sample into the shared-memory port of every reader -- a ``ros2
#: topic echo`` too -- under that port's inter-process mutex, and waited 0.2-1 s for a
#: tool's process, descheduled while holding it, to let go
#: (docs/performance.md#realtime-with-tools-joining)
LOCALHOST_RANGE = 'SYSTEM_DEFAULT'


def node_environment() -> dict[str, str]:
    """Process environment of the graph's nodes besides DDS (the runner and the launch
    file): ``OPENBLAS_NUM_THREADS=1`` unless set -- the nodes' matrices are tiny (2x2 to
    5x5 Riccati equations at start-up), and BLAS threads only contend on a loaded 2-core
    machine: the lateral controller's construction took 0.93 s with them, 0.31 s without
    (measured under load 6).  It must be set before numpy is imported,
    hence in the environment."""
    return {'OPENBLAS_NUM_THREADS': os.environ.get('OPENBLAS_NUM_THREADS') or '1'}


def dds_environment(profile: str | None = None,
                    directory: str | Path | None = None,
                    discovery_range: str | None = None) -> dict[str, str]:
    """The DDS environment the graph's processes get (the runner and the launch file).

    :param profile: ``None``: ``$UNICYCLE_DDS_PROFILE``, else the shipped
        :data:`DDS_PROFILE` (every socket on 127.0.0.1); ``'none'`` or ``''``: no profile
        (go off-host; then also set ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``); a path: that
        Fast DDS profile
    :param directory: the config directory (default :func:`config_dir`)
    :param discovery_range: the ``ROS_AUTOMATIC_DISCOVERY_RANGE`` asked for (``None``: the
        environment's; unset: ``LOCALHOST``)
    :returns: ``FASTRTPS_DEFAULT_PROFILES_FILE`` (unless the profile is off or the
        environment names one already) and ``ROS_AUTOMATIC_DISCOVERY_RANGE``: with a
        profile of ours, ``LOCALHOST`` becomes ``SYSTEM_DEFAULT`` -- the profile itself
        keeps every socket on 127.0.0.1, and rmw_fastrtps's ``LOCALHOST`` would add a
        shared-memory transport whatever the profile says (:data:`LOCALHOST_RANGE`)
    :raises ConfigError: when the profile file does not exist
    """
    choice = os.environ.get('UNICYCLE_DDS_PROFILE') if profile is None else profile
    asked = (os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') if discovery_range is None
             else discovery_range) or 'LOCALHOST'
    out = {'ROS_AUTOMATIC_DISCOVERY_RANGE': asked}
    if choice is not None and choice.strip().lower() in ('', 'none'):
        return out
    if choice:
        path = Path(choice)
    elif os.environ.get('FASTRTPS_DEFAULT_PROFILES_FILE'):
        return out                                   # the user's own profile
    else:
        path = Path(directory) if directory is not None else config_dir()
        path = path / DDS_PROFILE
    if not path.is_file():
        raise ConfigError(f'DDS profile {path}: no such file (UNICYCLE_DDS_PROFILE=none runs '
                          'without one)')
    out['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(path.resolve())
    if asked == 'LOCALHOST':
        out['ROS_AUTOMATIC_DISCOVERY_RANGE'] = LOCALHOST_RANGE
    return out
