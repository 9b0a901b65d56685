"""Keyboard driving, the pure part: key decoding, the operator's setpoint, the status line.

The terminal driver (:mod:`unicycle_teleop.teleop_keyboard_node`) reads raw bytes from the
tty and hands them here.  Keys: arrows or ``w``/``s`` speed up/down by ``speed_step``,
arrows or ``a``/``d`` turn left/right by ``heading_step`` (left = CCW = positive heading,
REP 103), space holds (the target becomes the setpoint in effect now, stopping any
ramp), ``c`` releases control: the driver stops publishing, so the commander's failsafe
holds the heading and ramps the wheel speed to its cruise speed (one cruise value, in
``teleop.failsafe``); the next steering key takes over again from the setpoint in effect.
``q`` or Ctrl-C quits.  While in control the driver publishes the target as an absolute
setpoint on ``setpoint_in``.  No ROS dependency.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from unicycle_model.signals import Setpoint

__all__ = ['KEYMAP', 'HELP', 'decode_keys', 'KeyboardTeleop', 'status_line']

#: byte sequence -> action
KEYMAP: dict[bytes, str] = {
    b'\x1b[A': 'faster', b'w': 'faster', b'W': 'faster',
    b'\x1b[B': 'slower', b's': 'slower', b'S': 'slower',
    b'\x1b[D': 'left', b'a': 'left', b'A': 'left',
    b'\x1b[C': 'right', b'd': 'right', b'D': 'right',
    b' ': 'hold', b'c': 'cruise', b'C': 'cruise',
    b'q': 'quit', b'Q': 'quit', b'\x03': 'quit', b'\x04': 'quit',
}

HELP = ('up/w faster  down/s slower  left/a right/d turn  space hold  c cruise  q quit')


def decode_keys(data: bytes) -> tuple[list[str], bytes]:
    """Actions in a chunk of tty input, and the incomplete tail to prepend to the next.

    Unknown bytes and escape sequences are skipped.

    :param data: raw bytes (the tail of the previous chunk first).
    """
    actions: list[str] = []
    i = 0
    while i < len(data):
        if data[i:i + 1] == b'\x1b':
            if len(data) - i < 3:
                return actions, data[i:]
            seq = data[i:i + 3]
            if seq in KEYMAP:
                actions.append(KEYMAP[seq])
            i += 3
            continue
        key = data[i:i + 1]
        if key in KEYMAP:
            actions.append(KEYMAP[key])
        i += 1
    return actions, b''


@dataclass
class KeyboardTeleop:
    """The operator's target setpoint, moved by key actions.

    :param speed_step: wheel-speed change per key press [rad/s].
    :param heading_step: heading change per key press [rad].
    :param min_speed: lowest target [rad/s] (``setpoint_limits.min_wheel_speed``).
    :param max_speed: highest target [rad/s].
    """

    speed_step: float
    heading_step: float
    min_speed: float
    max_speed: float
    target: Setpoint | None = None

    @property
    def in_control(self) -> bool:
        """The driver should publish :attr:`target` (``False`` after ``cruise``)."""
        return self.target is not None

    def apply(self, action: str, current: Setpoint | None) -> bool:
        """Apply one action; ``False`` for ``quit``.

        Taking over (the first key, or the first after ``cruise``) starts from ``current``,
        the setpoint in effect, so there is no jump.

        :param action: a value of :data:`KEYMAP`.
        :param current: the setpoint in effect now, if known (nothing moves before it is).
        """
        if action == 'quit':
            return False
        if action == 'cruise':
            self.target = None
            return True
        if self.target is None:
            if current is None:
                return True          # nothing known yet to move from
            self.target = current
        w, psi = self.target.wheel_speed, self.target.heading
        if action == 'faster':
            w += self.speed_step
        elif action == 'slower':
            w -= self.speed_step
        elif action == 'left':
            psi += self.heading_step
        elif action == 'right':
            psi -= self.heading_step
        elif action == 'hold' and current is not None:
            w, psi = current.wheel_speed, current.heading
        self.target = Setpoint(min(self.max_speed, max(self.min_speed, w)), psi)
        return True


def status_line(target: Setpoint | None, setpoint: Setpoint | None, roll: float,
                source: str) -> str:
    """One line of live status (no newline).

    :param target: the keyboard's target.
    :param setpoint: the commander's setpoint in effect.
    :param roll: measured roll [rad] (NaN if unknown).
    :param source: the commander's active source (``''`` if unknown).
    """
    def sp(s: Setpoint | None) -> str:
        if s is None:
            return '   --- rad/s    --- deg'
        return f'{s.wheel_speed:6.2f} rad/s {math.degrees(s.heading):6.1f} deg'
    r = '  ---' if not math.isfinite(roll) else f'{math.degrees(roll):5.1f}'
    return f'target {sp(target)} | setpoint {sp(setpoint)} | roll {r} deg | {source or "?"}'
