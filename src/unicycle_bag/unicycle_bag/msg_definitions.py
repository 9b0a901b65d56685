"""ROS 2 message definitions from the ament index, for MCAP ``ros2msg`` schemas.

rosbag2 stores each topic's schema as the full ``.msg`` text of the type followed by the
text of every type it uses, recursively, each introduced by a separator line of 80 ``=``
and ``MSG: pkg/Type`` (the layout of rosbag2's ``LocalMessageDefinitionSource``, which
Foxglove, PlotJuggler, rosbags and mcap-ros2-support read).  The ``.msg`` files are found
under ``share/<pkg>/msg/<Type>.msg`` of the prefixes in ``AMENT_PREFIX_PATH``; the type
hash (``RIHS01_...``) comes from the ``.json`` type description rosidl installs beside it.
No ROS dependency.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Sequence
from functools import cache
from pathlib import Path

__all__ = ['MessageDefinitionError', 'normalize_type', 'msg_file', 'message_definition',
           'type_description_hash', 'field_types', 'starts_with_stamp',
           'starts_with_stamped_sequence']

#: Separator between the definitions of a ros2msg schema (rosbag2, 80 characters).
SEPARATOR = '=' * 80

PRIMITIVES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring',
})

#: Types whose first field makes the message start with a stamp (sec, nanosec).
STAMP_TYPES = frozenset({'std_msgs/msg/Header', 'builtin_interfaces/msg/Time'})

_TYPE_RE = re.compile(r'^([A-Za-z][A-Za-z0-9_]*)/(?:msg/)?([A-Za-z][A-Za-z0-9_]*)$')


class MessageDefinitionError(LookupError):
    """A message type or its definition cannot be found or parsed."""


def normalize_type(name: str) -> str:
    """``'sensor_msgs/Imu'`` or ``'sensor_msgs/msg/Imu'`` → ``'sensor_msgs/msg/Imu'``.

    :raises MessageDefinitionError: when ``name`` is not a message type name
    """
    match = _TYPE_RE.match(name.strip())
    if not match:
        raise MessageDefinitionError(f'{name!r} is not a message type (expected pkg/msg/Type)')
    return f'{match.group(1)}/msg/{match.group(2)}'


def _prefixes(prefixes: Sequence[str | Path] | None) -> tuple[Path, ...]:
    if prefixes is None:
        prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    return tuple(Path(p) for p in prefixes)


def msg_file(type_name: str, prefixes: Sequence[str | Path] | None = None) -> Path:
    """Path of the ``.msg`` file of a type (first prefix that has it).

    :raises MessageDefinitionError: when no prefix has it (the message lists the prefixes)
    """
    return _msg_file(normalize_type(type_name), _prefixes(prefixes))


@cache
def _msg_file(type_name: str, prefixes: tuple[Path, ...]) -> Path:
    pkg, _, name = type_name.split('/')
    for prefix in prefixes:
        path = prefix / 'share' / pkg / 'msg' / f'{name}.msg'
        if path.is_file():
            return path
    where = ', '.join(str(p) for p in prefixes) or '(AMENT_PREFIX_PATH is empty)'
    raise MessageDefinitionError(f'no definition of {type_name}: share/{pkg}/msg/{name}.msg '
                                 f'is in none of {where}')


def field_types(text: str, package: str) -> list[str]:
    """Types of the fields of one ``.msg`` text, in order, constants excluded.

    Primitive types are returned as written (``'float64'``, ``'string'``), message types
    normalized (``'std_msgs/msg/Header'``; a bare ``Point`` is taken from ``package``).
    """
    out: list[str] = []
    for raw in text.splitlines():
        line = raw.split('#', 1)[0].strip()
        if not line:
            continue
        parts = line.split(None, 1)
        if len(parts) < 2:
            raise MessageDefinitionError(f'cannot parse message field line {raw!r}')
        if '=' in parts[1].split(None, 1)[0] or re.match(r'^\S+\s*=', parts[1]):
            continue  # constant: TYPE NAME=VALUE
        base = re.sub(r'\[.*\]$', '', parts[0])
        base = re.sub(r'<=\d+$', '', base)          # bounded string<=N
        if base in PRIMITIVES:
            out.append(base)
        elif '/' in base:
            out.append(normalize_type(base))
        else:
            out.append(normalize_type(f'{package}/{base}'))
    return out


def message_definition(type_name: str, prefixes: Sequence[str | Path] | None = None) -> str:
    """The ``ros2msg`` schema text of a type: its ``.msg`` and those of all it uses.

    :raises MessageDefinitionError: when a definition is missing
    """
    return _message_definition(normalize_type(type_name), _prefixes(prefixes))


@cache
def _message_definition(type_name: str, prefixes: tuple[Path, ...]) -> str:
    root = _msg_file(type_name, prefixes).read_text(encoding='utf-8')
    text = root
    seen = {type_name}
    queue = [(type_name, root)]
    while queue:
        name, body = queue.pop(0)
        for dep in field_types(body, name.split('/')[0]):
            if dep in PRIMITIVES or dep in seen:
                continue
            seen.add(dep)
            dep_text = _msg_file(dep, prefixes).read_text(encoding='utf-8')
            pkg, _, short = dep.split('/')
            text += f'\n{SEPARATOR}\nMSG: {pkg}/{short}\n{dep_text}'
            queue.append((dep, dep_text))
    return text


def type_description_hash(type_name: str, prefixes: Sequence[str | Path] | None = None) -> str:
    """RIHS01 type hash of a type from its rosidl ``.json``; ``''`` when unavailable."""
    type_name = normalize_type(type_name)
    try:
        path = msg_file(type_name, prefixes).with_suffix('.json')
        doc = json.loads(path.read_text(encoding='utf-8'))
    except (MessageDefinitionError, OSError, ValueError):
        return ''
    for entry in doc.get('type_hashes', []):
        if entry.get('type_name') == type_name:
            return str(entry.get('hash_string', ''))
    return ''


def starts_with_stamp(type_name: str, prefixes: Sequence[str | Path] | None = None) -> bool:
    """``True`` when the type's first field is a ``std_msgs/Header`` or a
    ``builtin_interfaces/Time``, so its CDR starts with ``int32 sec, uint32 nanosec``."""
    type_name = normalize_type(type_name)
    if type_name in STAMP_TYPES:
        return True
    text = msg_file(type_name, prefixes).read_text(encoding='utf-8')
    fields = field_types(text, type_name.split('/')[0])
    return bool(fields) and fields[0] in STAMP_TYPES


def starts_with_stamped_sequence(type_name: str,
                                 prefixes: Sequence[str | Path] | None = None) -> bool:
    """``True`` when the type's first field is an unbounded sequence of a type that
    :func:`starts_with_stamp` (``tf2_msgs/TFMessage``, ``visualization_msgs/MarkerArray``):
    its CDR holds ``uint32`` count, then the first element's stamp."""
    type_name = normalize_type(type_name)
    if type_name in STAMP_TYPES:
        return False
    text = msg_file(type_name, prefixes).read_text(encoding='utf-8')
    package = type_name.split('/')[0]
    first = next((line.split('#', 1)[0].split() for line in text.splitlines()
                  if line.split('#', 1)[0].strip()), [])
    if len(first) < 2 or not first[0].endswith('[]'):
        return False
    (element,) = field_types(f'{first[0][:-2]} x', package)
    return element not in PRIMITIVES and starts_with_stamp(element, prefixes)
