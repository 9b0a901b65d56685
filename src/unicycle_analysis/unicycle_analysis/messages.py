"""Deserialized messages as flat ``(field path, value)`` rows (CSV columns, run comparison).

Works on the message objects rosbags deserializes (dataclasses) and, by attribute, on any
object with ``__dataclass_fields__`` or ``get_fields_and_field_types``.  Nested messages give
dotted paths (``header.stamp.sec``, ``angular_velocity.x``), arrays one column per element
(``velocity[0]``); the units of each column are those of the message definition's comments
(:data:`UNITS` for our topics' fields).  No ROS dependency.
"""

from __future__ import annotations

import re
import struct
from collections.abc import Iterator
from typing import Any

__all__ = ['flatten', 'same_value', 'field_unit', 'definition_units', 'UNITS']

#: SI unit of a flattened field by its last path element, per message type (the
#: definitions' comments: unicycle_msgs, sensor_msgs/Imu and JointState as our plant fills
#: them, REP 103).  Missing: no unit ('' = dimensionless, flag or text).
UNITS: dict[str, dict[str, str]] = {
    'sensor_msgs/msg/Imu': {'orientation': '', 'angular_velocity': 'rad/s',
                            'linear_acceleration': 'm/s^2', 'orientation_covariance': 'rad^2',
                            'angular_velocity_covariance': '(rad/s)^2',
                            'linear_acceleration_covariance': '(m/s^2)^2'},
    'sensor_msgs/msg/JointState': {'position': 'rad', 'velocity': 'rad/s', 'effort': 'N*m'},
    'unicycle_msgs/msg/TorqueCommand': {'torque': 'N*m'},
    'unicycle_msgs/msg/Setpoint': {'wheel_speed': 'rad/s', 'heading': 'rad'},
    'unicycle_msgs/msg/FrictionState': {'gamma_gs': 'N*m', 'gamma_out': 'N*m',
                                        'friction_estimate': 'N*m',
                                        'reference_yaw_rate': 'rad/s',
                                        'tracking_error': 'rad/s'},
}
_STAMP_UNITS = {'sec': 's', 'nanosec': 'ns'}
#: ``type name [# ... [unit, ...]]``; constants (``NAME=value``) are not fields
_FIELD_UNIT = re.compile(r'^\s*[\w/]+(?:\[[^\]]*\])?\s+(\w+)(?![\w=])\s*(?:[^#\s]+)?'
                         r'\s*#[^\[]*\[([^\]]+)\]')


def _fields(msg: Any) -> list[str] | None:
    if hasattr(msg, '__dataclass_fields__'):
        return [f for f in msg.__dataclass_fields__ if not f.startswith('__')]
    get = getattr(msg, 'get_fields_and_field_types', None)
    return list(get()) if get is not None else None


def flatten(msg: Any, prefix: str = '') -> Iterator[tuple[str, Any]]:
    """``(path, scalar)`` of every leaf field of ``msg``, in definition order."""
    names = _fields(msg)
    if names is None:
        if isinstance(msg, (str, bytes)) or not hasattr(msg, '__len__'):
            yield prefix, msg.item() if hasattr(msg, 'item') else msg
            return
        for i, item in enumerate(msg):
            yield from flatten(item, f'{prefix}[{i}]')
        return
    for name in names:
        yield from flatten(getattr(msg, name), f'{prefix}.{name}' if prefix else name)


def same_value(a: Any, b: Any) -> bool:
    """Bit-identical floats (NaN equals a NaN of the same bits), equal otherwise."""
    if isinstance(a, float) and isinstance(b, float):
        return struct.pack('<d', a) == struct.pack('<d', b)
    return bool(a == b)


def definition_units(definition: str) -> dict[str, str]:
    """``{field: unit}`` from the comments of a ``ros2msg`` definition's own part (the text
    before the first ``===`` separator): the first bracketed term, ``[N*m, motor shaft]`` →
    ``N*m``."""
    own = definition.split('\n===')[0]
    out: dict[str, str] = {}
    for line in own.splitlines():
        m = _FIELD_UNIT.match(line)
        if m:
            out[m.group(1)] = m.group(2).split(',')[0].strip()
    return out


def field_unit(msgtype: str, path: str, definition: str | None = None) -> str:
    """SI unit of a flattened field of ``msgtype`` ('' when none applies): the stamp's
    ``s``/``ns``, the definition's comment (:func:`definition_units`), else :data:`UNITS`."""
    parts = path.replace('[', '.[').split('.')
    if parts[0] in ('header', 'clock'):
        return _STAMP_UNITS.get(parts[-1], '')
    if definition:
        unit = definition_units(definition).get(parts[0])
        if unit:
            return unit
    return UNITS.get(msgtype, {}).get(parts[0], '')
