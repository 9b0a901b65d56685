"""R/C-style mapping of a joystick (``sensor_msgs/Joy`` axes and buttons) to a demand.

One stick sets the wheel speed around a centre (cruise) speed, the other the heading rate
(an R/C rudder, integrated by the commander) or an absolute heading; a dead-man button
enables the stick and a trim button makes the sticks' present position neutral, in the
manner of ``teleop_twist_joy``; a hold button toggles the commander's "hold here" mode
(a press, the button's 0 -> 1 edge, whether or not the dead-man is held).  Axes are floats
in [-1, 1] (the ``joy`` driver's range), buttons 0/1.  A message with too few axes or
buttons, a non-finite axis or one outside [-1, 1] is refused with the reason; nothing of
it is passed on.  No ROS dependency.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from .operator_command import OperatorCommand, Refusal
from .teleop_params import JoyParams

__all__ = ['JoyMapper', 'JoyReading', 'shape_axis', 'AXIS_TOLERANCE', 'MAX_TRIM']

#: How far past +-1 an axis may read before it is refused (drivers round) [1].
AXIS_TOLERANCE = 1e-3
#: Largest trim offset accepted [1] (a stick held far off centre is not a trim).
MAX_TRIM = 0.25


def shape_axis(value: float, dead_zone: float, expo: float) -> float:
    """Dead zone then expo of one stick value.

    :param value: stick value in [-1, 1] (trim already removed).
    :param dead_zone: d in [0, 0.5): ``|value| <= d`` gives 0, the rest is rescaled to
        [0, 1] so full stick stays full.
    :param expo: e in [0, 1]: ``(1 - e) x + e x^3``.
    :returns: shaped value in [-1, 1].
    """
    mag = abs(value)
    if mag <= dead_zone:
        return 0.0
    x = math.copysign(min(1.0, (mag - dead_zone) / (1.0 - dead_zone)), value)
    return (1.0 - expo) * x + expo * x ** 3


@dataclass(frozen=True, slots=True)
class JoyReading:
    """One Joy message, mapped.

    :param command: the demand, ``None`` while the dead-man is released.
    :param enabled: the dead-man button is held (or there is none).
    :param trimmed: this message set a new trim.
    :param hold_pressed: the hold button went down in this message.
    """

    command: OperatorCommand | None
    enabled: bool
    trimmed: bool
    hold_pressed: bool = False


class JoyMapper:
    """Maps Joy messages to demands; holds the trim and the trim button's last state.

    :param params: ``teleop.joy.*``.
    """

    def __init__(self, params: JoyParams) -> None:
        self.params = params
        self._trim = [0.0, 0.0]   # wheel-speed axis, heading axis
        self._trim_was_down = False
        self._hold_was_down = False

    @property
    def trim(self) -> tuple[float, float]:
        """Neutral offsets of the (wheel-speed, heading) sticks [1]."""
        return self._trim[0], self._trim[1]

    def _check(self, axes: Sequence[float], buttons: Sequence[int]) -> str:
        p = self.params
        need_axes = max(p.wheel_speed_axis, p.heading_axis) + 1
        if len(axes) < need_axes:
            return (f'joy refused: {len(axes)} axes, the mapping reads axis '
                    f'{need_axes - 1} (teleop.joy.*_axis)')
        need_buttons = max(p.enable_button, p.trim_button, p.hold_button) + 1
        if len(buttons) < need_buttons:
            return (f'joy refused: {len(buttons)} buttons, the mapping reads button '
                    f'{need_buttons - 1} (teleop.joy.*_button)')
        for name, index in (('wheel_speed_axis', p.wheel_speed_axis),
                            ('heading_axis', p.heading_axis)):
            a = axes[index]
            if not math.isfinite(a) or abs(a) > 1.0 + AXIS_TOLERANCE:
                return (f'joy refused: axis {index} ({name}) = {a!r}, allowed a finite '
                        f'value in [-1, 1]')
        return ''

    def map(self, axes: Sequence[float], buttons: Sequence[int]) -> JoyReading | Refusal:
        """Map one Joy message.

        :param axes: ``Joy.axes`` [1], each in [-1, 1].
        :param buttons: ``Joy.buttons``, 0 or 1.
        :returns: the reading, or a :class:`Refusal` (the trim is unchanged then).
        """
        reason = self._check(axes, buttons)
        if reason:
            return Refusal(reason)
        p = self.params
        raw = (float(axes[p.wheel_speed_axis]), float(axes[p.heading_axis]))
        trimmed = False
        if p.trim_button >= 0:
            down = bool(buttons[p.trim_button])
            if down and not self._trim_was_down:
                if max(abs(raw[0]), abs(raw[1])) > MAX_TRIM:
                    self._trim_was_down = down
                    return Refusal(f'joy trim refused: sticks at {raw[0]:.3g}, {raw[1]:.3g}, '
                                   f'allowed within +-{MAX_TRIM} of centre')
                self._trim = list(raw)
                trimmed = True
            self._trim_was_down = down
        hold_pressed = False
        if p.hold_button >= 0:
            down = bool(buttons[p.hold_button])
            hold_pressed = down and not self._hold_was_down
            self._hold_was_down = down
        enabled = p.enable_button < 0 or bool(buttons[p.enable_button])
        if not enabled:
            return JoyReading(None, False, trimmed, hold_pressed)
        speed = shape_axis(max(-1.0, min(1.0, raw[0] - self._trim[0])), p.dead_zone, p.expo)
        turn = shape_axis(max(-1.0, min(1.0, raw[1] - self._trim[1])), p.dead_zone, p.expo)
        wheel_speed = p.wheel_speed_center + p.wheel_speed_scale * speed
        if p.heading_mode == 'absolute':
            cmd = OperatorCommand(wheel_speed, heading=p.heading_scale * turn)
        else:
            cmd = OperatorCommand(wheel_speed, heading_rate=p.heading_scale * turn)
        return JoyReading(cmd, True, trimmed, hold_pressed)
