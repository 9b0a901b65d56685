"""The compensation-law seam: what a yaw friction compensation law is, and the registry.

A compensation law sits between the lateral controller and the yaw motor (fig 3.3): from
the gain-scheduled command Gamma_gs [N*m, yaw motor shaft] and the sensors it makes the
turntable command ``Gamma = Gamma_gs + F_hat/n_t`` [N*m, yaw motor shaft], F_hat its
friction estimate [N*m about the yaw axis] (eq 2.14, 3.40, 3.70, 3.114).  Each law is a
class implementing :class:`CompensationLaw`, registered under its ``friction.method``
name with :func:`register`; :class:`~unicycle_friction.compensator.FrictionCompensator`
builds the selected one and handles what is common to all (non-finite input refused, the
last command held).  The friction formulas come from :mod:`unicycle_model.friction_laws`.

Adding a law (as :mod:`unicycle_friction.mrac` does): write the class, decorate it with
``@register('name')`` in a module that :mod:`unicycle_friction.compensator` imports
before it builds ``CompensatorParams`` (the method's allowed values are the registered
names), and add its gains as ``friction.*`` fields of ``CompensatorParams`` (a nested
parameter set such as ``friction.mrac.*``, values in config/friction.yaml).  A law that
needs the robot's physical parameters (a reference model) takes them from
``drive.require_robot(method)``.  Optional members the compensator looks for:
``turntable_inside = True`` (the law models the drive train itself; the compensator then
skips its fixed turntable layer) and ``on_refused()`` (called when a sample was refused:
e.g. restart a reference model so that the next error does not span two samples).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Protocol, TypeVar, runtime_checkable

from unicycle_model.params import RobotParams
from unicycle_model.signals import Measurement

if TYPE_CHECKING:  # pragma: no cover
    from .compensator import CompensatorParams

__all__ = ['CompensationLaw', 'CompensatorOutput', 'LawFactory', 'YawDrive', 'LAWS',
           'register', 'unregister', 'law_names', 'make_law']


@dataclass(frozen=True, slots=True)
class CompensatorOutput:
    """One compensator step.

    :param gamma: turntable command [N*m, yaw motor shaft], finite and within the limit.
    :param friction_estimate: friction torque the law cancels [N*m, yaw axis].
    :param reference_yaw_rate: reference-model yaw rate [rad/s] (NaN: the law has none).
    :param tracking_error: measured minus reference yaw rate [rad/s] (NaN: none).
    :param saturated: the command was clamped to the yaw motor limit.
    :param refused: reason when a non-finite input was refused this step, else ``''``.
    :param estimates: the law's adapted parameters after this step (names:
        :attr:`CompensationLaw.estimate_names`).
    :param status: health note of the adaptation, e.g. an estimate pinned at its bound
        or diverging (reported on ``/diagnostics``), else ``''``.
    """

    gamma: float
    friction_estimate: float
    reference_yaw_rate: float
    tracking_error: float
    saturated: bool
    refused: str
    estimates: tuple[float, ...] = ()
    status: str = ''


@dataclass(frozen=True, slots=True)
class YawDrive:
    """The yaw drive a law commands.

    :param gear_ratio: n_t, yaw motor to turntable [1] (eq 4.100: 25).
    :param torque_limit: yaw motor torque limit [N*m, motor shaft].
    :param robot: the robot's physical parameters (reference models, the turntable
        model); ``None`` for laws that need none (``none``, ``baseline``).
    """

    gear_ratio: float
    torque_limit: float
    robot: RobotParams | None = None

    def require_robot(self, method: str) -> RobotParams:
        """The robot parameters, which law ``method`` needs.

        :raises ValueError: when the drive was built without them.
        """
        if self.robot is None:
            raise ValueError(f'friction.method {method!r} needs the robot parameters '
                             '(robot.*) for its reference model; build the compensator '
                             'with robot=...')
        return self.robot

    def saturate(self, gamma: float) -> tuple[float, bool]:
        """Clamp a command to the motor limit.

        :param gamma: command [N*m, motor shaft].
        :returns: ``(clamped command [N*m, motor shaft], whether it was clamped)``.
        """
        saturated = abs(gamma) > self.torque_limit
        if saturated:
            gamma = math.copysign(self.torque_limit, gamma)
        return gamma, saturated


@runtime_checkable
class CompensationLaw(Protocol):
    """A yaw friction compensation law (one ``friction.method``).

    Units: ``gamma_gs`` and the output's ``gamma`` [N*m, yaw motor shaft]; the output's
    ``friction_estimate`` [N*m about the yaw axis] (the shaft torque times n_t); yaw rates
    [rad/s].  A law is built as ``cls(params, drive)`` (:data:`LawFactory`) and starts in
    its initial state.
    """

    @property
    def parameters(self) -> CompensatorParams:
        """The ``friction.*`` parameter set in effect (method and gains)."""

    @parameters.setter
    def parameters(self, params: CompensatorParams) -> None:
        """New gains of the same method; apply at the next :meth:`step` and keep the
        adapted state."""

    def step(self, measurement: Measurement, gamma_gs: float) -> CompensatorOutput:
        """Turntable command for this sample.

        :param measurement: sensors at t_k.
        :param gamma_gs: gain-scheduled command [N*m, yaw motor shaft], finite (the
            compensator refuses non-finite values before calling the law).
        :returns: the command, clamped to the drive's limit, and the law's signals.
        """

    def reset(self) -> None:
        """Return to the initial state (estimates, reference model, histories)."""

    @property
    def estimate_names(self) -> list[str]:
        """Names with units of :meth:`estimates` (``friction/state.parameter_names``)."""

    def estimates(self) -> list[float]:
        """The law's current (adapted) parameters, e.g. C of eq 2.14 or c-hat of eq 3.112."""

    @property
    def fixes(self) -> tuple[str, ...]:
        """The practical fixes of ch 3 in effect (``friction/state.fixes``), e.g.
        ``'error_reset(z=1)'``, ``'bound'``, ``'dither(a=0,beta=1)'``; ``()`` for none.
        The turntable layer (``friction.turntable_model``) is added by the compensator."""


#: Builds a law in its initial state: ``factory(params, drive)``.
LawFactory = Callable[['CompensatorParams', YawDrive], CompensationLaw]

_L = TypeVar('_L', bound=CompensationLaw)

_LAWS: dict[str, LawFactory] = {}
#: The registered laws by ``friction.method`` name (read-only view).
LAWS: Mapping[str, LawFactory] = MappingProxyType(_LAWS)


def register(method: str) -> Callable[[type[_L]], type[_L]]:
    """Class decorator: register a law under ``friction.method`` name ``method``.

    The class must implement :class:`CompensationLaw` and be built as ``cls(params,
    drive)`` (:data:`LawFactory`).

    :raises ValueError: when the name is empty or already taken.
    """
    def decorate(cls: type[_L]) -> type[_L]:
        if not method or method in _LAWS:
            raise ValueError(f'friction.method {method!r}: the name is empty or already '
                             f'registered (registered: {", ".join(_LAWS) or "none"})')
        _LAWS[method] = cls
        return cls
    return decorate


def unregister(method: str) -> None:
    """Remove a registered law (tests).

    :raises KeyError: when ``method`` is not registered.
    """
    del _LAWS[method]


def law_names() -> tuple[str, ...]:
    """The registered ``friction.method`` names, in registration order."""
    return tuple(_LAWS)


def make_law(params: CompensatorParams, drive: YawDrive) -> CompensationLaw:
    """Build the law selected by ``params.method`` in its initial state.

    :raises ValueError: when no law is registered under that name.
    """
    try:
        factory = _LAWS[params.method]
    except KeyError:
        raise ValueError(f'friction.method = {params.method!r} has no registered law; '
                         f'expected one of {", ".join(repr(m) for m in _LAWS)}') from None
    return factory(params, drive)
