"""``friction.method: nn`` -- the neural-network friction compensator (eq 3.23, fig 3.8).

At sample k the law

1. forms the eq 3.12 teacher for the previous sample, F_{k-1} = (I3f + I3w)
   ((psidot_k)_des - psidot_k)/dT with (psidot_k)_des from eq 3.11 (the command applied
   over sample k-1, compensation included: :func:`unicycle_friction.yaw_model.friction_teacher`),
2. when online learning is on, makes one back-propagation step on (x_{k-1}, F_{k-1})
   (:class:`unicycle_friction.neural.FrictionNetwork`; the teacher is known only at k, so
   it cannot be used for the command of k-1, ch 3),
3. estimates F_hat_k from the normalized inputs x_k and commands
   Gamma_k = Gamma_gs + F_hat_k/n_t (eq 3.23) [N*m, yaw motor shaft], clamped to the limit.

A non-finite measurement is refused: the weights are left untouched, the previous estimate
is held (Gamma = Gamma_gs + F_hat_{k-1}/n_t) and the next sample is not trained on (its
predecessor is unknown).  A non-finite teacher is not trained on.  Units: F [N*m about the
yaw axis], Gamma [N*m at the yaw motor shaft], rates [rad/s].
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from unicycle_model.signals import Measurement

from .law import CompensatorOutput, YawDrive, register
from .neural import FrictionNetwork, NetworkWeights, init_weights, load_weights
from .yaw_model import YawModel, friction_teacher

if TYPE_CHECKING:  # pragma: no cover
    from .compensator import CompensatorParams

__all__ = ['NeuralCompensation', 'resolve_weights_file', 'network_inputs',
           'fresh_weights', 'READ_ONLY_FIELDS', 'ERROR_AVERAGING']

#: ``friction.nn_*`` fields fixed for the life of a law (a change needs a new law).
READ_ONLY_FIELDS = ('nn_weights_file', 'nn_prune_threshold', 'nn_hidden', 'nn_inputs',
                    'nn_yaw_rate_scale', 'nn_wheel_speed_offset', 'nn_wheel_speed_scale',
                    'nn_torque_gs_scale', 'nn_roll_rate_scale', 'nn_output_scale', 'nn_seed')
#: Samples of the exponential average of the squared training error (about 2.7 s).
ERROR_AVERAGING = 50


def resolve_weights_file(name: str, base: Path | None = None) -> Path:
    """The weights file ``friction.nn_weights_file`` names: absolute, or relative to the
    config directory (:func:`unicycle_scenario.locate.config_dir`) or ``base``."""
    path = Path(name).expanduser()
    if path.is_absolute():
        return path
    if base is None:
        from unicycle_scenario.locate import config_dir
        base = config_dir()
    return base / path


def network_inputs(names: tuple[str, ...], m: Measurement, gamma_gs: float) -> np.ndarray:
    """The raw input vector of a network with inputs ``names`` (see
    :data:`unicycle_friction.neural.INPUT_NAMES`)."""
    values = {'yaw_rate': m.yaw_rate, 'wheel_speed': m.wheel_speed, 'torque_gs': gamma_gs,
              'roll_rate': m.roll_rate}
    return np.array([values[n] for n in names], dtype=np.float64)


def fresh_weights(p: CompensatorParams) -> NetworkWeights:
    """A fresh network from the ``friction.nn_*`` fields (no weights file)."""
    offsets = {'wheel_speed': p.nn_wheel_speed_offset}
    scales = {'yaw_rate': p.nn_yaw_rate_scale, 'wheel_speed': p.nn_wheel_speed_scale,
              'torque_gs': p.nn_torque_gs_scale, 'roll_rate': p.nn_roll_rate_scale}
    return init_weights(p.nn_inputs, p.nn_hidden, [offsets.get(n, 0.0) for n in p.nn_inputs],
                        [scales[n] for n in p.nn_inputs], p.nn_output_scale, p.nn_seed)


@register('nn')
class NeuralCompensation:
    """Neural-network friction compensation trained on the eq 3.12 teacher (fig 3.8).

    :param params: ``friction.*`` (the ``nn_*`` fields).
    :param drive: gear ratio n_t, motor limit and the robot (the eq 3.8 model of the
        teacher, :meth:`~unicycle_friction.yaw_model.YawModel.from_robot`).
    :raises WeightsFileError: when the weights file is missing or corrupt (file and
        problem named).
    :raises ValueError: when the drive carries no robot parameters.
    """

    def __init__(self, params: CompensatorParams, drive: YawDrive) -> None:
        self._params = params
        self._drive = drive
        self.yaw_model = YawModel.from_robot(drive.require_robot('nn'))
        if params.nn_weights_file:
            self.weights_path: Path | None = resolve_weights_file(params.nn_weights_file)
            self._initial = load_weights(self.weights_path)
        else:
            self.weights_path = None
            self._initial = fresh_weights(params)
        self.pruned = 0
        self.reset()

    # ------------------------------------------------------------------ protocol
    @property
    def parameters(self) -> CompensatorParams:
        """The ``friction.*`` set in effect."""
        return self._params

    @parameters.setter
    def parameters(self, params: CompensatorParams) -> None:
        changed = [f for f in READ_ONLY_FIELDS if getattr(params, f) != getattr(self._params, f)]
        if changed:
            raise ValueError(f'friction.{changed[0]} cannot change while the nn law runs '
                             f'(it defines the network); switch method to rebuild')
        self._params = params

    def reset(self) -> None:
        """Back to the initial (loaded or fresh, pruned) weights; forget the samples."""
        self.net = FrictionNetwork(self._initial)
        if self._params.nn_prune_threshold > 0.0:
            self.pruned = self.net.prune(self._params.nn_prune_threshold)
        self._prev_u: np.ndarray | None = None
        self._prev_x: np.ndarray | None = None
        self._prev_h: np.ndarray | None = None
        self._prev_y = 0.0
        self._prev = (math.nan, math.nan, math.nan, math.nan)   # yaw, roll, wheel, gamma
        self._estimate = 0.0
        self.teacher = math.nan
        self.last_error = math.nan
        self._mean_sq = math.nan
        self.trained = 0
        self.refused = 0

    def on_refused(self) -> None:
        """The compensator refused this sample (non-finite input): the weights stay as
        they are and the next sample, whose predecessor is unknown, is not trained on."""
        self._prev_x = None
        self._prev = (math.nan,) * 4
        self.refused += 1

    def step(self, measurement: Measurement, gamma_gs: float) -> CompensatorOutput:
        """Train on the previous sample (eq 3.12 teacher), estimate, command (eq 3.23).

        :param measurement: sensors at t_k.
        :param gamma_gs: linear command [N*m, yaw motor shaft], finite.
        """
        m = measurement
        model = self.yaw_model
        reference = math.nan
        if all(math.isfinite(v) for v in self._prev):
            reference = model.predict(*self._prev)
        u = network_inputs(self.net.inputs, m, gamma_gs)
        finite = (math.isfinite(m.yaw_rate) and math.isfinite(m.roll_rate)
                  and math.isfinite(m.wheel_speed) and bool(np.all(np.isfinite(u))))
        if not finite:
            self.on_refused()
            gamma, saturated = self._drive.saturate(
                gamma_gs + self._estimate / self._drive.gear_ratio)
            return CompensatorOutput(
                gamma, self._estimate, math.nan, math.nan, saturated,
                f'friction.method nn: non-finite measurement (yaw rate {m.yaw_rate!r}, roll '
                f'rate {m.roll_rate!r}, wheel speed {m.wheel_speed!r}); weights untouched, '
                f'estimate {self._estimate:g} N*m held', tuple(self.estimates()))
        refused = ''
        self.teacher = math.nan
        if math.isfinite(reference):
            self.teacher = friction_teacher(model, *self._prev, m.yaw_rate)
            if not math.isfinite(self.teacher):
                refused = 'friction.method nn: non-finite teacher; not trained on'
        if self._prev_x is not None and self._prev_h is not None \
                and math.isfinite(self.teacher):
            if self._params.nn_online_learning:
                self.last_error = self.net.train_on_forward(
                    self._prev_x, self._prev_h, self._prev_y, self.teacher,
                    self._params.nn_learning_rate)
                self.trained += 1
            else:
                self.last_error = self._prev_y * self.net.output_scale - self.teacher
            sq = self.last_error ** 2
            a = 1.0 / ERROR_AVERAGING
            self._mean_sq = sq if math.isnan(self._mean_sq) else (1 - a) * self._mean_sq + a * sq
        x = self.net.normalize(u)
        h, y = self.net.forward_normalized(x)
        self._prev_x, self._prev_h, self._prev_y = x, h, y
        self._estimate = y * self.net.output_scale
        gamma, saturated = self._drive.saturate(gamma_gs + self._estimate
                                                / self._drive.gear_ratio)
        self._prev = (m.yaw_rate, m.roll_rate, m.wheel_speed, gamma)
        tracking = m.yaw_rate - reference if math.isfinite(reference) else math.nan
        return CompensatorOutput(gamma, self._estimate, reference, tracking, saturated,
                                 refused, tuple(self.estimates()))

    @property
    def estimate_names(self) -> list[str]:
        """The teacher, the training error and its running RMS, the samples trained on."""
        return ['teacher F eq 3.12 [N*m yaw axis]', 'NN error F_hat - F [N*m yaw axis]',
                f'NN error RMS ({ERROR_AVERAGING} samples) [N*m yaw axis]',
                'samples trained [1]']

    @property
    def fixes(self) -> tuple[str, ...]:
        """None of the MRAC fixes apply; ``()``."""
        return ()

    def estimates(self) -> list[float]:
        """Values of :attr:`estimate_names` (NaN until the first teacher)."""
        rms = math.sqrt(self._mean_sq) if math.isfinite(self._mean_sq) else math.nan
        return [self.teacher, self.last_error, rms, float(self.trained)]

