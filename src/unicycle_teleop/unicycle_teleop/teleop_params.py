"""Parameter sets of the operator commander (``teleop.*``, values in ``config/teleop.yaml``).

Live setpoint sources (twist_mux semantics: each has a priority and a timeout), the R/C
stick mapping of ``sensor_msgs/Joy`` (like ``teleop_twist_joy``), the shaping every live
command passes (limits, slew limits) and the failsafe.  The values live in the YAML file
only; these classes hold their units, ranges and sources.
"""

from __future__ import annotations

from dataclasses import dataclass

from unicycle_model.paramset import ParameterError, ParamSet, param

from .station_keeping import StationKeepingParams

__all__ = ['JoyParams', 'SourceParams', 'ShapingParams', 'FailsafeParams', 'TeleopParams',
           'KeyboardParams', 'HEADING_MODES', 'CommanderParams']

#: ``teleop.joy.heading_mode``: the heading stick commands a heading rate (integrated into
#: the heading setpoint, like an R/C rudder) or an absolute heading.
HEADING_MODES = ('rate', 'absolute')

_BUTTON = 'index into sensor_msgs/Joy.buttons, -1 = none'
_AXIS = 'index into sensor_msgs/Joy.axes'


@dataclass(frozen=True)
class JoyParams(ParamSet):
    """R/C mapping of ``joy`` (``teleop.joy.*``).

    Stick value a in [-1, 1] (``sensor_msgs/Joy`` convention): first the trim offset is
    removed, then the dead zone d and the expo e shape it:
    ``x = sgn(a)(|a| - d)/(1 - d)`` beyond the dead zone, ``y = (1 - e) x + e x^3``.
    """

    wheel_speed_axis: int = param('', 0, 63, doc='axis of the wheel-speed stick', source=_AXIS)
    wheel_speed_center: float = param('rad/s', 0.0, 20.0, doc='wheel speed with the stick centred',
                                      source='a cruise speed inside the 0.5-5.7 rad/s range (ch 5)')
    wheel_speed_scale: float = param('rad/s', -20.0, 20.0,
                                     doc='wheel speed change at full stick (sign: direction)',
                                     source='assumption: full stick reaches the range ends')
    heading_axis: int = param('', 0, 63, doc='axis of the heading stick', source=_AXIS)
    heading_mode: str = param('', doc='heading stick commands a rate or an absolute heading',
                              source='R/C rudder: rate', choices=HEADING_MODES)
    heading_scale: float = param('rad/s or rad', -10.0, 10.0,
                                 doc='heading rate (rate mode) or heading (absolute) at full '
                                     'stick; positive = left (CCW, REP 103)',
                                 source='assumption')
    dead_zone: float = param('', 0.0, 0.5, doc='stick dead zone (fraction of full stick)',
                             source='teleop_twist_joy-style shaping')
    expo: float = param('', 0.0, 1.0, doc='R/C expo: 0 linear, 1 cubic',
                        source='R/C transmitter convention')
    enable_button: int = param('', -1, 63, doc='dead-man button (held = joy active)',
                               source=_BUTTON)
    trim_button: int = param('', -1, 63, doc='trim: the sticks as they are now become neutral',
                             source=_BUTTON)
    hold_button: int = param('', -1, 63, doc='hold here: a press enters station keeping at '
                             'the estimated position, the next leaves it', source=_BUTTON)

    def validate(self) -> None:
        """The two sticks must be different axes, the buttons different buttons."""
        if self.wheel_speed_axis == self.heading_axis:
            raise ParameterError(f'teleop.joy.heading_axis = {self.heading_axis} is also the '
                                 f'wheel_speed_axis; use two different axes')
        buttons = {'enable_button': self.enable_button, 'trim_button': self.trim_button,
                   'hold_button': self.hold_button}
        used = [b for b in buttons.values() if b >= 0]
        if len(set(used)) != len(used):
            raise ParameterError(f'teleop.joy buttons must differ, got {buttons}')


@dataclass(frozen=True)
class SourceParams(ParamSet):
    """Priorities [1] (higher wins) and timeouts [s] of the live sources (``teleop.sources.*``).

    The scenario timeline is the lowest priority (0) and never times out.
    """

    joy_priority: int = param('', 1, 255, doc='priority of joy', source='twist_mux semantics')
    joy_timeout: float = param('s', 0.05, 10.0, doc='joy is stale after this long',
                               source='R/C link: joy publishes at >= 10 Hz (autorepeat)')
    cmd_vel_priority: int = param('', 1, 255, doc='priority of cmd_vel',
                                  source='twist_mux semantics')
    cmd_vel_timeout: float = param('s', 0.05, 10.0, doc='cmd_vel is stale after this long',
                                   source='twist_mux default 0.5 s')
    setpoint_in_priority: int = param('', 1, 255, doc='priority of setpoint_in',
                                      source='twist_mux semantics')
    setpoint_in_timeout: float = param('s', 0.05, 3600.0, doc='setpoint_in is stale after this '
                                       'long', source='programs republish; keyboard at 10 Hz')

    def validate(self) -> None:
        """Priorities must differ (a tie would make the active source ambiguous)."""
        prio = {'joy_priority': self.joy_priority, 'cmd_vel_priority': self.cmd_vel_priority,
                'setpoint_in_priority': self.setpoint_in_priority}
        if len(set(prio.values())) != len(prio):
            raise ParameterError(f'teleop.sources priorities must differ, got {prio}')


@dataclass(frozen=True)
class ShapingParams(ParamSet):
    """Limits every live command passes (``teleop.shaping.*``).

    The wheel-speed slew limit is relative: ``-down <= Omegadot/Omega <= up``, the form of
    chapter 4's bound on the scheduling rate (eq 4.116-4.120: the circle criterion gives
    -4.09 <= Omegadot/Omega <= 5.18 [1/s] for the z-space design of eq 4.105 on our model;
    the thesis prints the mirrored sector -5.67 .. 3.85; ``design`` prints both).
    ``config/teleop.yaml`` uses half of it (a test checks it against the computed sector):
    the bound is sufficient for the linear model only, and the measured wheel speed lags
    its setpoint.
    """

    speed_rate_up: float = param('1/s', 0.01, 20.0, doc='largest Omegadot/Omega of a live command',
                                 source='eq 4.120 sector upper bound (ours 5.18 1/s) x 0.5')
    speed_rate_down: float = param('1/s', 0.01, 20.0,
                                   doc='largest -Omegadot/Omega of a live command',
                                   source='eq 4.120 sector lower bound (ours -4.09 1/s) x 0.5')
    min_live_speed: float = param('rad/s', 0.1, 5.7,
                                  doc='lowest |wheel speed| of a live command; a live '
                                      'command keeps the sign of the setpoint it starts from',
                                  source='0.5 rad/s, lowest stable speed (ch 5); the relative '
                                         'slew bound cannot cross zero')
    heading_rate_limit: float = param('rad/s', 0.01, 5.0, doc='largest heading setpoint rate',
                                      source='assumption: the 20 deg step of `default` '
                                             'settles in about 2 s')
    heading_limit: float = param('rad', 1.0, 1.0e4,
                                 doc='largest |heading setpoint|; an absolute demand beyond '
                                     'is refused',
                                 source='assumption: 16 turns; a bounded integral')


@dataclass(frozen=True)
class FailsafeParams(ParamSet):
    """What happens when the live source is lost (``teleop.failsafe.*``).

    The robot cannot stop (roll is uncontrollable at zero wheel speed, ch 2): the heading
    is held and the wheel speed ramps (at the shaping slew limits) to a cruise speed.
    """

    cruise_speed: float = param('rad/s', 0.5, 5.7, doc='wheel speed the failsafe ramps to',
                                source='inside the stable 0.5-5.7 rad/s range (ch 5)')
    resume_timeline: bool = param('', doc='after a lost live source return to the scenario '
                                  'timeline (true) or stay in failsafe until a live source '
                                  'is back (false)', source='design choice')


@dataclass(frozen=True)
class TeleopParams(ParamSet):
    """``teleop.*``: live sources, stick mapping, shaping, failsafe, the hold mode."""

    joy: JoyParams
    sources: SourceParams
    shaping: ShapingParams
    failsafe: FailsafeParams
    station_keeping: StationKeepingParams


@dataclass(frozen=True)
class KeyboardParams(ParamSet):
    """``keyboard.*`` of the ``teleop_keyboard`` driver."""

    speed_step: float = param('rad/s', 0.01, 2.0, doc='wheel-speed change per key press',
                              source='assumption: about 10 presses across 0.5-5.7 rad/s')
    heading_step: float = param('rad', 0.001, 1.6, doc='heading change per key press',
                                source='assumption: 5 deg')
    publish_rate: float = param('Hz', 1.0, 100.0, doc='setpoint_in republished this often',
                                source='above 1/teleop.sources.setpoint_in_timeout')


@dataclass(frozen=True)
class CommanderParams(ParamSet):
    """Parameters ``commander.*`` of the scenario commander node (here, not in the node
    module, so that checking a run's parameters does not import rclpy: start-up time)."""

    scenario: str = param('', doc='scenario file path, or name in config/scenarios',
                          source='config/scenarios/*.yaml', default='default')
