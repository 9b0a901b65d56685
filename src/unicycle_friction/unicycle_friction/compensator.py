"""Yaw friction compensator: the selected law between the lateral controller and the yaw motor.

:class:`FrictionCompensator` takes the linear (gain-scheduled) command Gamma_gs and the
measurement and returns the turntable command Gamma [N*m, yaw motor shaft], using the law
named by ``friction.method`` (:mod:`unicycle_friction.law`: the protocol and registry).
Laws:

* ``none`` (:class:`NoCompensation`): Gamma = Gamma_gs;
* ``baseline`` (:class:`BaselineCompensation`, eq 2.14): Gamma = Gamma_gs + (C/n_t)
  sgn(Gamma_gs), C [N*m about the yaw axis] (1.25 N*m, tuned at Omega = 4 rad/s on the
  tiled floor at 55 psi, ch 2); dividing by n_t = 25 gives the yaw-motor shaft torque;
* ``mrac_yaw``, ``mrac_lateral``, ``mrac_turntable`` (:mod:`unicycle_friction.mrac`,
  eq 3.37-3.124, with the five fixes under ``friction.mrac.*``);
* ``nn`` (:mod:`unicycle_friction.neural_law`, eq 3.23-3.27): a neural network trained on
  the eq 3.12 teacher, gains ``friction.nn_*``.

Under every law the compensator applies the fixed turntable drive-train cancellation of
fig 3.7 when ``friction.turntable_model`` is true (:mod:`unicycle_friction.turntable`;
``Gamma = Gamma_a + F_t/n_t`` on the law's command Gamma_a, clamped again to the motor
limit); a law that models the drive train itself (``turntable_inside``, the MRAC with
turntable dynamics) gets no second one.

Non-finite input (Gamma_gs or any measured value) is refused: the last command is held,
the law is not stepped (its estimates stay frozen) and the output says why.  The method
and gains may change while running; the change applies at the next step; a new method
starts its law from its initial state (the MRAC laws: from the nominal model).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from unicycle_model.friction_laws import baseline_command
from unicycle_model.params import RobotParams
from unicycle_model.paramset import ParamSet, param
from unicycle_model.signals import Measurement, all_finite

from .law import CompensationLaw, CompensatorOutput, YawDrive, law_names, make_law, register
from .neural import INPUT_NAMES
from .turntable import TurntableModel

__all__ = ['CompensatorParams', 'FrictionCompensator', 'METHODS', 'NoCompensation',
           'BaselineCompensation']


@register('none')
class NoCompensation:
    """No compensation: Gamma = Gamma_gs (clamped to the motor limit).

    :param params: ``friction.*``.
    :param drive: gear ratio and motor limit.
    """

    def __init__(self, params: CompensatorParams, drive: YawDrive) -> None:
        self.parameters = params
        self._drive = drive

    def step(self, measurement: Measurement, gamma_gs: float) -> CompensatorOutput:
        """Pass ``gamma_gs`` [N*m, shaft] through; the friction estimate is 0."""
        gamma, saturated = self._drive.saturate(gamma_gs)
        return CompensatorOutput(gamma, 0.0, math.nan, math.nan, saturated, '')

    def reset(self) -> None:
        """Nothing to forget."""

    @property
    def estimate_names(self) -> list[str]:
        """No parameters."""
        return []

    def estimates(self) -> list[float]:
        """No parameters."""
        return []

    @property
    def fixes(self) -> tuple[str, ...]:
        """No fixes."""
        return ()


@register('baseline')
class BaselineCompensation:
    """Fixed Coulomb cancellation of the linear command's sign (eq 2.14).

    Gamma = Gamma_gs + (C/n_t) sgn(Gamma_gs), C = ``friction.baseline_c`` [N*m, yaw axis];
    a zero command stays zero.

    :param params: ``friction.*``.
    :param drive: gear ratio n_t and motor limit.
    """

    def __init__(self, params: CompensatorParams, drive: YawDrive) -> None:
        self.parameters = params
        self._drive = drive

    def step(self, measurement: Measurement, gamma_gs: float) -> CompensatorOutput:
        """Eq 2.14 (``measurement`` unused).

        :param gamma_gs: linear command [N*m, shaft].
        """
        gamma, estimate = baseline_command(gamma_gs, self.parameters.baseline_c,
                                           self._drive.gear_ratio)
        gamma, saturated = self._drive.saturate(gamma)
        return CompensatorOutput(gamma, estimate, math.nan, math.nan, saturated, '',
                                 (self.parameters.baseline_c,))

    def reset(self) -> None:
        """Nothing to forget (C is fixed)."""

    @property
    def estimate_names(self) -> list[str]:
        """``['C [N*m yaw axis]']``."""
        return ['C [N*m yaw axis]']

    def estimates(self) -> list[float]:
        """``[C]`` [N*m, yaw axis]."""
        return [self.parameters.baseline_c]

    @property
    def fixes(self) -> tuple[str, ...]:
        """No fixes (a fixed level)."""
        return ()


# the laws of their own modules register here, after none and baseline, before METHODS
from . import neural_law as _neural_law  # noqa: E402,F401  (registers nn)
from .mrac import MracParams  # noqa: E402  (registers the MRAC laws after none, baseline)

#: The ``friction.method`` names (the registered laws).
METHODS = law_names()


@dataclass(frozen=True)
class CompensatorParams(ParamSet):
    """Parameters ``friction.*`` of the compensator node."""

    method: str = param('', doc='compensation law', source='eq 2.14 (baseline)',
                        choices=METHODS, read_only=False)
    baseline_c: float = param('N*m (yaw axis)', 0.0, 20.0,
                              doc='baseline Coulomb compensation level C',
                              source='C = 1.25 N*m, eq 2.14', read_only=False)
    turntable_model: bool = param('', doc='fixed drive-train cancellation under every law',
                                  source='fig 3.6-3.7, eq 3.70', read_only=False)
    turntable_stick_speed: float = param(
        'rad/s', 0.0, 5.0, doc='|turntable speed| at or below which it is taken as stuck',
        source='above the tachometer noise (robot.sensors.tachometer_noise)',
        read_only=False)
    mrac: MracParams = None  # type: ignore[assignment]
    # -- neural network law 'nn' (eq 3.23-3.27; unicycle_friction.neural_law) ---------
    # Defaults keep CompensatorParams(method=..., baseline_c=...) constructible; the
    # values in effect are config/friction.yaml's nn block.
    nn_weights_file: str = param('', doc='weights file of the network (YAML, see the '
                                 'unicycle_friction README, "Weights file"); '
                                 "relative to the config directory; '' = a fresh network "
                                 'made from the nn_* fields below',
                                 source='off-line pre-training on baseline runs (ch 3)',
                                 default='')
    nn_online_learning: bool = param('', doc='one back-propagation step per sample on the '
                                     'eq 3.12 teacher', source='ch 3, fig 3.10',
                                     read_only=False, default=True)
    nn_learning_rate: float = param('1 (normalized units)', 0.0, 10.0,
                                    doc='back-propagation learning rate eta',
                                    source='tuned on the plant (docs/results/chapter3.md'
                                           '#neural-network-fig-38310)', read_only=False,
                                    default=0.05)
    nn_prune_threshold: float = param('1 (of the largest weight of a layer)', 0.0, 0.99,
                                      doc='prune weights smaller than this fraction at '
                                      'start (0: none)', source='fig 3.9', default=0.0)
    nn_hidden: int = param('', 1, 64, doc='hidden units of a fresh network',
                           source='fig 3.9', default=4)
    nn_inputs: tuple[str, ...] = param('', doc='inputs of a fresh network',
                                       source='fig 3.9: yaw rate and wheel speed',
                                       choices=tuple(INPUT_NAMES),
                                       default=('yaw_rate', 'wheel_speed'))
    nn_yaw_rate_scale: float = param('rad/s', 1e-3, 100.0, doc='yaw rate normalization '
                                     '(fresh network)', source='ch 3: inputs normalized',
                                     default=0.3)
    nn_wheel_speed_offset: float = param('rad/s', -20.0, 20.0, doc='wheel speed '
                                         'normalization offset (fresh network)',
                                         source='ch 3: inputs normalized', default=3.0)
    nn_wheel_speed_scale: float = param('rad/s', 1e-3, 100.0, doc='wheel speed '
                                        'normalization (fresh network)',
                                        source='ch 3: inputs normalized', default=1.5)
    nn_torque_gs_scale: float = param('N*m (yaw motor shaft)', 1e-3, 100.0,
                                      doc='Gamma_gs normalization (fresh network)',
                                      source='ch 3: inputs normalized', default=0.3)
    nn_roll_rate_scale: float = param('rad/s', 1e-3, 100.0, doc='roll rate normalization '
                                      '(fresh network)', source='ch 3: inputs normalized',
                                      default=0.3)
    nn_output_scale: float = param('N*m (yaw axis)', 0.1, 100.0,
                                   doc='friction estimate of a saturated output neuron '
                                   '(fresh network)', source='ch 3: outputs scaled',
                                   default=5.0)
    nn_seed: int = param('', 0, 2**31 - 1, doc='random seed of a fresh network',
                         source='-', default=0)
    # -- end neural network law ---------------------------------------------------------


class FrictionCompensator:
    """Selectable yaw friction compensation law.

    :param params: method and gains.
    :param yaw_gear_ratio: n_t, yaw motor to turntable (eq 4.100: 25).
    :param torque_limit: yaw motor torque limit [N*m, motor shaft].
    :param robot: the robot's physical parameters (the MRAC reference models and the
        turntable model need them; ``none`` and ``baseline`` do not).
    """

    def __init__(self, params: CompensatorParams, yaw_gear_ratio: float,
                 torque_limit: float, robot: RobotParams | None = None) -> None:
        self._drive = YawDrive(yaw_gear_ratio, torque_limit, robot)
        self._law = make_law(params, self._drive)
        self._last = 0.0
        self._turntable = self._turntable_model(params)

    def _turntable_model(self, params: CompensatorParams) -> TurntableModel | None:
        if not params.turntable_model:
            return None
        robot = self._drive.require_robot('friction.turntable_model')
        return TurntableModel.from_robot(robot, params.turntable_stick_speed)

    @property
    def params(self) -> CompensatorParams:
        """The ``friction.*`` set in effect."""
        return self._law.parameters

    @property
    def law(self) -> CompensationLaw:
        """The law in use (``friction.method``)."""
        return self._law

    def set_params(self, params: CompensatorParams) -> None:
        """Switch method or gains; applies at the next :meth:`step`.

        A new method starts its law in the initial state; new gains of the same method
        keep the law's adapted state.  The held last command is kept either way.
        """
        turntable = self._turntable_model(params)
        if params.method != self._law.parameters.method:
            self._law = make_law(params, self._drive)
        else:
            self._law.parameters = params
        self._turntable = turntable

    def reset(self) -> None:
        """Forget the last output and reset the law (adaptive laws: their estimates)."""
        self._last = 0.0
        self._law.reset()

    @property
    def estimate_names(self) -> list[str]:
        """Names (with units) of :meth:`estimates` (``friction/state.parameter_names``)."""
        return self._law.estimate_names

    def estimates(self) -> list[float]:
        """The law's current (adapted) parameters (``friction/state.parameters``)."""
        return self._law.estimates()

    @property
    def fixes(self) -> tuple[str, ...]:
        """The fixes in effect: the law's and the turntable layer (``friction/state.fixes``)."""
        fixes = self._law.fixes
        if self._turntable is not None and not getattr(self._law, 'turntable_inside', False):
            fixes = fixes + ('turntable_model',)
        return fixes

    def step(self, meas: Measurement, gamma_gs: float) -> CompensatorOutput:
        """Turntable command for this sample.

        A non-finite ``gamma_gs`` (or a non-finite command from the law) is refused: the
        last command is held and the output says why.

        :param meas: sensors at t_k.
        :param gamma_gs: linear command [N*m, yaw motor shaft].
        """
        if not math.isfinite(gamma_gs):
            return self._refuse(f'non-finite lateral/torque_gs {gamma_gs!r}')
        if not all_finite(meas):
            bad = ', '.join(f'{k}={v!r}' for k, v in _fields(meas) if not math.isfinite(v))
            return self._refuse(f'non-finite measurement ({bad})')
        out = self._law.step(meas, gamma_gs)
        if self._turntable is not None and not getattr(self._law, 'turntable_inside', False):
            f_t = self._turntable.torque(out.gamma, meas.turntable_speed)   # fig 3.7
            gamma, saturated = self._drive.saturate(out.gamma + f_t / self._drive.gear_ratio)
            out = replace(out, gamma=gamma, friction_estimate=out.friction_estimate + f_t,
                          saturated=saturated or out.saturated)
        if not math.isfinite(out.gamma):
            return CompensatorOutput(self._last, out.friction_estimate,
                                     out.reference_yaw_rate, out.tracking_error, False,
                                     f'friction.method {self.params.method!r} gave a '
                                     f'non-finite command {out.gamma!r}; holding '
                                     f'{self._last:g} N*m', out.estimates, out.status)
        self._last = out.gamma
        return out

    def _refuse(self, what: str) -> CompensatorOutput:
        """Hold the last command, leave the law's estimates frozen, say why."""
        hook = getattr(self._law, 'on_refused', None)
        if hook is not None:
            hook()
        return CompensatorOutput(self._last, math.nan, math.nan, math.nan, False,
                                 f'{what}; holding {self._last:g} N*m, estimates frozen',
                                 tuple(self._law.estimates()))


def _fields(meas: Measurement) -> list[tuple[str, float]]:
    return [(f.name, getattr(meas, f.name)) for f in fields(meas)]
