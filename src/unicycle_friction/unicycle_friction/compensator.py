"""Yaw friction compensators: the law between the lateral controller and the yaw motor.

The compensator takes the linear (gain-scheduled) command Γ_gs and the measurement and
returns the turntable command Γ [N*m, yaw motor shaft].  This first version implements

* ``none``: Γ = Γ_gs;
* ``baseline`` (eq 2.14): Γ = Γ_gs + (C/n_t)·sgn(Γ_gs), C = 1.25 N·m tuned for Ω = 4 rad/s,
  tiled floor, 55 psi (ch 2).  C is a torque about the yaw axis; dividing by n_t = 25
  gives the yaw-motor shaft torque.

The adaptive laws of chapter 3 (MRAC family, neural network) come later behind the same
:class:`FrictionCompensator` interface.  The method and gains may change while running;
the change applies at the next step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from unicycle_model.paramset import ParamSet, param
from unicycle_model.signals import Measurement

__all__ = ['CompensatorParams', 'CompensatorOutput', 'FrictionCompensator', 'METHODS']

METHODS = ('none', 'baseline')


@dataclass(frozen=True)
class CompensatorParams(ParamSet):
    """Parameters ``friction.*`` of the compensator node."""

    method: str = param('', doc='compensation law', source='eq 2.14 (baseline)',
                        choices=METHODS, read_only=False)
    baseline_c: float = param('N*m (yaw axis)', 0.0, 20.0,
                              doc='baseline Coulomb compensation level C',
                              source='C = 1.25 N*m, eq 2.14', read_only=False)


@dataclass(frozen=True, slots=True)
class CompensatorOutput:
    """One compensator step.

    :param gamma: turntable command [N*m, yaw motor shaft], finite and within the limit.
    :param friction_estimate: friction torque the law cancels [N*m, yaw axis].
    :param reference_yaw_rate: reference-model yaw rate [rad/s] (NaN: the law has none).
    :param tracking_error: measured minus reference yaw rate [rad/s] (NaN: none).
    :param saturated: the command was clamped to the yaw motor limit.
    :param refused: reason when a non-finite input was refused this step, else ``''``.
    """

    gamma: float
    friction_estimate: float
    reference_yaw_rate: float
    tracking_error: float
    saturated: bool
    refused: str


class FrictionCompensator:
    """Selectable yaw friction compensation law.

    :param params: method and gains.
    :param yaw_gear_ratio: n_t, yaw motor to turntable (eq 4.100: 25).
    :param torque_limit: yaw motor torque limit [N*m, motor shaft].
    """

    def __init__(self, params: CompensatorParams, yaw_gear_ratio: float,
                 torque_limit: float) -> None:
        self.params = params
        self._n_t = yaw_gear_ratio
        self._limit = torque_limit
        self._last = 0.0

    def set_params(self, params: CompensatorParams) -> None:
        """Switch method or gains; applies at the next :meth:`step`."""
        self.params = params

    def reset(self) -> None:
        """Forget the last output (adaptive laws also reset their estimates)."""
        self._last = 0.0

    @property
    def parameter_names(self) -> list[str]:
        """Names (with units) of :meth:`parameters`."""
        return ['C [N*m yaw axis]'] if self.params.method == 'baseline' else []

    def parameters(self) -> list[float]:
        """The law's current (adapted) parameters."""
        return [self.params.baseline_c] if self.params.method == 'baseline' else []

    def step(self, meas: Measurement, gamma_gs: float) -> CompensatorOutput:
        """Turntable command for this sample.

        :param meas: sensors at t_k (unused by ``none`` and ``baseline``).
        :param gamma_gs: linear command [N*m, yaw motor shaft].
        """
        if not math.isfinite(gamma_gs):
            return CompensatorOutput(self._last, math.nan, math.nan, math.nan, False,
                                     f'non-finite lateral/torque_gs {gamma_gs!r}; holding '
                                     f'{self._last:g} N*m')
        if self.params.method == 'baseline':
            # eq 2.14: sgn(0) = 0, so a zero command stays zero.
            c = self.params.baseline_c
            estimate = math.copysign(c, gamma_gs) if gamma_gs != 0.0 else 0.0
            gamma = gamma_gs + estimate / self._n_t
        else:
            estimate = 0.0
            gamma = gamma_gs
        saturated = abs(gamma) > self._limit
        if saturated:
            gamma = math.copysign(self._limit, gamma)
        self._last = gamma
        return CompensatorOutput(gamma, estimate, math.nan, math.nan, saturated, '')
