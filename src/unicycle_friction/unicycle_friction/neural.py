"""Neural-network friction estimator (thesis eq 3.23-3.27, fig 3.8-3.9): the pure numpy core.

A three-layer network (fig 3.9): normalized inputs, one hidden layer and one output
neuron, each neuron with a bias and the scaled logistic activation

    f(x) = 2/(1 + e^-x) - 1 = 2 f1 - 1,  f1 = 1/(1 + e^-x)          (eq 3.24, 3.25)
    x_i = sum_j w_ij o_j + theta_i                                   (eq 3.26)
    f'(x) = 2 f1 (1 - f1) = (1 - f^2)/2                              (eq 3.27)

The inputs (named, see :data:`INPUT_NAMES`) are normalized as ``(u - offset)/scale``
before the hidden layer; the output neuron's value in (-1, 1) is scaled by
``output_scale`` [N*m about the yaw axis] to the friction estimate F_hat, which the law
adds to the linear command as F_hat/n_t (eq 3.23).  Training is the standard delta rule
(error back-propagation, [Rumelhart and McClelland]) on E = (y - t)^2/2 in normalized output
units, y = F_hat/output_scale and t = F/output_scale the teacher (the friction estimate of
eq 3.12 from the yaw-rate residual), one step per sample.  The teacher is clipped to
+-output_scale (the network cannot reach beyond it).

Pruning (fig 3.9): weights whose magnitude is below a fraction of the largest weight of
their layer are removed (set to zero and masked, so training never revives them); a
hidden unit left without input weights or without its output weight is folded into the
output bias / dropped.  The weights live in a small YAML file (:func:`save_weights`,
:func:`load_weights`; format in ``src/unicycle_friction/README.md``), validated on load.

No ROS import; numpy only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from unicycle_model.config import ConfigError

__all__ = ['INPUT_NAMES', 'WEIGHTS_FORMAT', 'WEIGHTS_VERSION', 'WeightsFileError',
           'NetworkWeights', 'FrictionNetwork', 'activation', 'activation_derivative',
           'init_weights', 'save_weights', 'load_weights']

Array = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

#: Inputs a network may use, with their unit: yaw rate gyro [rad/s], wheel speed
#: tachometer [rad/s], the linear (gain-scheduled) command Gamma_gs [N*m, yaw motor shaft],
#: roll rate gyro [rad/s].
INPUT_NAMES: dict[str, str] = {
    'yaw_rate': 'rad/s',
    'wheel_speed': 'rad/s',
    'torque_gs': 'N*m (yaw motor shaft)',
    'roll_rate': 'rad/s',
}
#: ``format`` key of a weights file.
WEIGHTS_FORMAT = 'unicycle_friction.neural'
#: ``version`` of the weights file format written by :func:`save_weights`.
WEIGHTS_VERSION = 1


class WeightsFileError(ConfigError):
    """A weights file is missing, unreadable or inconsistent (the message names the file
    and the problem).  A :class:`~unicycle_model.config.ConfigError`, so a node refuses to
    start with it (exit status 2) like with a malformed params file."""


def activation(x: Array | float) -> Any:
    """Scaled logistic 2/(1 + e^-x) - 1 (eq 3.24), in (-1, 1); equals tanh(x/2).

    :param x: net input(s) of a neuron (eq 3.26).
    """
    return np.tanh(0.5 * np.asarray(x, dtype=float))


def activation_derivative(x: Array | float) -> Any:
    """f'(x) = 2 f1 (1 - f1) (eq 3.27) = (1 - f(x)^2)/2."""
    y = activation(x)
    return 0.5 * (1.0 - y * y)


def _f64(values: Any) -> Array:
    return np.array(values, dtype=np.float64)


@dataclass(frozen=True)
class NetworkWeights:
    """Weights, normalization and metadata of a network (one weights file).

    :param inputs: input names, each a key of :data:`INPUT_NAMES` (n_in of them).
    :param input_offset: subtracted from each input [input units], shape (n_in,).
    :param input_scale: each input is divided by it after the offset [input units], > 0.
    :param output_scale: the output neuron's value times this is F_hat [N*m, yaw axis], > 0.
    :param w_hidden: hidden weights w_ij, shape (n_hidden, n_in).
    :param b_hidden: hidden biases theta_i, shape (n_hidden,).
    :param w_output: output weights, shape (n_hidden,).
    :param b_output: output bias.
    :param mask_hidden: ``True`` where a hidden weight is kept (``False``: pruned), shape
        of ``w_hidden``; default all kept.
    :param mask_output: the same for ``w_output``.
    :param metadata: free text facts (how it was made, training error, ...).
    :raises ValueError: when shapes disagree, a value is not finite, a scale is not
        positive, an input name is unknown or a pruned weight is not zero.
    """

    inputs: tuple[str, ...]
    input_offset: Array
    input_scale: Array
    output_scale: float
    w_hidden: Array
    b_hidden: Array
    w_output: Array
    b_output: float
    mask_hidden: BoolArray | None = None
    mask_output: BoolArray | None = None
    metadata: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, 'inputs', tuple(self.inputs))
        for name in ('input_offset', 'input_scale', 'w_hidden', 'b_hidden', 'w_output'):
            set_(self, name, _f64(getattr(self, name)))
        set_(self, 'output_scale', float(self.output_scale))
        set_(self, 'b_output', float(self.b_output))
        mh = np.ones(self.w_hidden.shape, bool) if self.mask_hidden is None \
            else np.array(self.mask_hidden, dtype=bool)
        mo = np.ones(self.w_output.shape, bool) if self.mask_output is None \
            else np.array(self.mask_output, dtype=bool)
        set_(self, 'mask_hidden', mh)
        set_(self, 'mask_output', mo)
        set_(self, 'metadata', {str(k): str(v) for k, v in self.metadata.items()})
        self._check()

    def _check(self) -> None:
        n_in = len(self.inputs)
        if n_in == 0:
            raise ValueError('inputs: the network needs at least one input')
        unknown = [n for n in self.inputs if n not in INPUT_NAMES]
        if unknown or len(set(self.inputs)) != n_in:
            raise ValueError(f'inputs = {list(self.inputs)}: each must be one of '
                             f'{", ".join(INPUT_NAMES)}, without repeats')
        if self.w_hidden.ndim != 2 or self.w_hidden.shape[0] < 1 \
                or self.w_hidden.shape[1] != n_in:
            raise ValueError(f'w_hidden has shape {self.w_hidden.shape}; expected '
                             f'(n_hidden >= 1, {n_in}) for {n_in} inputs')
        n_h = self.w_hidden.shape[0]
        shapes = {'input_offset': (n_in,), 'input_scale': (n_in,), 'b_hidden': (n_h,),
                  'w_output': (n_h,), 'mask_hidden': (n_h, n_in), 'mask_output': (n_h,)}
        for name, shape in shapes.items():
            got = np.shape(getattr(self, name))
            if got != shape:
                raise ValueError(f'{name} has shape {got}; expected {shape}')
        for name in ('input_offset', 'input_scale', 'w_hidden', 'b_hidden', 'w_output',
                     'output_scale', 'b_output'):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(f'{name} has a non-finite value')
        if np.any(self.input_scale <= 0.0) or self.output_scale <= 0.0:
            raise ValueError(f'input_scale = {self.input_scale.tolist()} and output_scale '
                             f'= {self.output_scale}: every scale must be > 0')
        assert self.mask_hidden is not None and self.mask_output is not None
        if np.any(self.w_hidden[~self.mask_hidden] != 0.0) or \
                np.any(self.w_output[~self.mask_output] != 0.0):
            raise ValueError('a pruned weight (mask false) is not zero')

    @property
    def n_hidden(self) -> int:
        """Number of hidden units."""
        return int(self.w_hidden.shape[0])

    @property
    def kept_weights(self) -> int:
        """Number of weights not pruned (biases not counted)."""
        assert self.mask_hidden is not None and self.mask_output is not None
        return int(self.mask_hidden.sum() + self.mask_output.sum())

    def structure(self) -> str:
        """One line: inputs in use, hidden units, kept weights (e.g. after pruning)."""
        assert self.mask_hidden is not None
        used = [n for j, n in enumerate(self.inputs) if self.mask_hidden[:, j].any()]
        return (f'{len(used)} of {len(self.inputs)} inputs in use ({", ".join(used)}), '
                f'{self.n_hidden} hidden, {self.kept_weights} weights kept of '
                f'{self.w_hidden.size + self.w_output.size}')


def init_weights(inputs: Sequence[str], n_hidden: int, input_offset: Sequence[float] | Array,
                 input_scale: Sequence[float] | Array, output_scale: float, seed: int = 0,
                 spread: float = 0.5) -> NetworkWeights:
    """A fresh network: weights uniform in +-``spread``, biases zero (output zero at the
    offsets).

    :param inputs: input names (:data:`INPUT_NAMES`).
    :param n_hidden: hidden units, >= 1.
    :param input_offset: per input [input units].
    :param input_scale: per input [input units], > 0.
    :param output_scale: F_hat at a saturated output [N*m, yaw axis], > 0.
    :param seed: random seed (the same seed gives the same network).
    :param spread: half-width of the initial weight distribution [1].
    """
    rng = np.random.default_rng(seed)
    n_in = len(inputs)
    return NetworkWeights(tuple(inputs), _f64(input_offset), _f64(input_scale), output_scale,
                          rng.uniform(-spread, spread, (n_hidden, n_in)), np.zeros(n_hidden),
                          rng.uniform(-spread, spread, n_hidden), 0.0)


class FrictionNetwork:
    """The network with its (mutable) weights: forward pass, back-propagation, pruning.

    :param weights: initial weights (copied).
    """

    def __init__(self, weights: NetworkWeights) -> None:
        assert weights.mask_hidden is not None and weights.mask_output is not None
        self.inputs = weights.inputs
        self._offset = weights.input_offset.copy()
        self._inv_scale = 1.0 / weights.input_scale
        self._scale = weights.input_scale.copy()
        self.output_scale = weights.output_scale
        self.w1 = weights.w_hidden.copy()
        self.b1 = weights.b_hidden.copy()
        self.w2 = weights.w_output.copy()
        self.b2 = float(weights.b_output)
        self.m1 = weights.mask_hidden.astype(np.float64)
        self.m2 = weights.mask_output.astype(np.float64)
        self.metadata = dict(weights.metadata)

    # ------------------------------------------------------------------ passes
    def normalize(self, u: Array) -> Array:
        """Normalized inputs (u - offset)/scale, shape (n_in,) or (n, n_in)."""
        return (np.asarray(u, dtype=np.float64) - self._offset) * self._inv_scale

    def forward_normalized(self, x: Array) -> tuple[Array, float]:
        """Hidden outputs and output neuron value for one normalized input vector.

        :param x: normalized inputs, shape (n_in,).
        :returns: ``(h, y)``: hidden outputs, shape (n_hidden,), and the output in (-1, 1).
        """
        h = np.tanh(0.5 * (self.w1 @ x + self.b1))
        y = math.tanh(0.5 * (float(self.w2 @ h) + self.b2))
        return h, y

    def estimate(self, u: Array) -> float:
        """Friction estimate F_hat [N*m, yaw axis] for raw inputs ``u`` (order ``inputs``)."""
        return self.forward_normalized(self.normalize(u))[1] * self.output_scale

    def estimate_batch(self, u: Array) -> Array:
        """F_hat [N*m, yaw axis] for raw inputs of shape (n, n_in)."""
        x = self.normalize(u)
        h = np.tanh(0.5 * (x @ self.w1.T + self.b1))
        out: Array = np.tanh(0.5 * (h @ self.w2 + self.b2)) * self.output_scale
        return out

    def gradients(self, x: Array, target: float, h: Array | None = None,
                  y: float | None = None) -> tuple[Array, Array, Array, float, float]:
        """Gradients of E = (y - t)^2/2 (t = ``target``/output_scale, clipped to +-1) with
        respect to w1, b1, w2, b2, by back-propagation (delta rule, eq 3.27).

        :param x: normalized inputs, shape (n_in,).
        :param target: teacher F [N*m, yaw axis].
        :param h: hidden outputs of the forward pass of ``x`` (computed when omitted).
        :param y: output of that forward pass.
        :returns: ``(dw1, db1, dw2, db2, E)``; pruned weights have zero gradient.
        """
        if h is None or y is None:
            h, y = self.forward_normalized(x)
        t = min(1.0, max(-1.0, target / self.output_scale))
        err = y - t
        delta_o = err * 0.5 * (1.0 - y * y)                    # f'(net_o), eq 3.27
        dw2 = delta_o * h * self.m2
        delta_h = (delta_o * self.w2) * 0.5 * (1.0 - h * h)   # f'(net_h)
        dw1 = np.outer(delta_h, x) * self.m1
        return dw1, delta_h, dw2, delta_o, 0.5 * err * err

    def train_step(self, u: Array, target: float, rate: float) -> float:
        """One back-propagation step on one sample (raw inputs, teacher F [N*m]).

        :param u: raw inputs, shape (n_in,), finite.
        :param target: teacher F [N*m, yaw axis], finite.
        :param rate: learning rate eta [1] (on normalized units), >= 0.
        :returns: the error F_hat - F [N*m] before the step.
        :raises ValueError: for a non-finite input or teacher (weights untouched).
        """
        x = self.normalize(u)
        if not (np.all(np.isfinite(x)) and math.isfinite(target)):
            raise ValueError(f'non-finite network input {np.asarray(u).tolist()} or teacher '
                             f'{target!r}; weights untouched')
        h, y = self.forward_normalized(x)
        return self.train_on_forward(x, h, y, target, rate)

    def train_on_forward(self, x: Array, h: Array, y: float, target: float,
                         rate: float) -> float:
        """The back-propagation step of :meth:`train_step` on a cached forward pass of
        ``x`` (``h``, ``y`` made with the current weights).

        :returns: the error F_hat - F [N*m] before the step.
        """
        dw1, db1, dw2, db2, _ = self.gradients(x, target, h, y)
        self.w1 -= rate * dw1
        self.b1 -= rate * db1
        self.w2 -= rate * dw2
        self.b2 -= rate * db2
        return y * self.output_scale - target

    def train_epoch(self, u: Array, targets: Array, rate: float,
                    order: npt.NDArray[np.int64] | None = None) -> float:
        """One pass of per-sample steps over a data set.

        :param u: raw inputs, shape (n, n_in).
        :param targets: teacher F [N*m], shape (n,).
        :param rate: learning rate [1].
        :param order: sample order (default as given).
        :returns: RMS of F_hat - F [N*m] over the data after the pass.
        """
        x = self.normalize(u)
        idx = range(len(targets)) if order is None else order
        for i in idx:
            h, y = self.forward_normalized(x[i])
            self.train_on_forward(x[i], h, y, float(targets[i]), rate)
        return self.rms_error(u, targets)

    def rms_error(self, u: Array, targets: Array) -> float:
        """RMS of F_hat - F [N*m] over raw inputs (n, n_in) and teachers (n,)."""
        t = np.clip(targets, -self.output_scale, self.output_scale)
        return float(np.sqrt(np.mean((self.estimate_batch(u) - t) ** 2)))

    # ----------------------------------------------------------------- pruning
    def prune(self, threshold: float) -> int:
        """Remove weights smaller than ``threshold`` times the largest weight of their
        layer (fig 3.9); then hidden units without inputs become constants folded into
        the output bias, and units without an output weight lose their input weights.

        :param threshold: relative magnitude [1], in [0, 1); 0 prunes nothing.
        :returns: the number of weights removed.
        :raises ValueError: for a threshold outside [0, 1).
        """
        if not 0.0 <= threshold < 1.0:
            raise ValueError(f'pruning threshold = {threshold!r}: expected [0, 1)')
        before = int(self.m1.sum() + self.m2.sum())
        for w, m in ((self.w1, self.m1), (self.w2, self.m2)):
            big = float(np.max(np.abs(w * m), initial=0.0))
            m[np.abs(w) < threshold * big] = 0.0
            w *= m
        dead_in = self.m1.sum(axis=1) == 0          # unit output is the constant f(b1)
        if np.any(dead_in & (self.m2 > 0)):
            self.b2 += float(self.w2[dead_in] @ np.tanh(0.5 * self.b1[dead_in]))
        self.m2[dead_in] = 0.0
        self.w2[dead_in] = 0.0
        dead_out = self.m2 == 0                     # unit reaches nothing
        self.m1[dead_out] = 0.0
        self.w1[dead_out] = 0.0
        return before - int(self.m1.sum() + self.m2.sum())

    def weights(self, metadata: Mapping[str, str] | None = None) -> NetworkWeights:
        """The current weights as a :class:`NetworkWeights` (a copy).

        :param metadata: replaces the metadata when given.
        """
        return NetworkWeights(self.inputs, self._offset.copy(), self._scale.copy(),
                              self.output_scale, self.w1.copy(), self.b1.copy(),
                              self.w2.copy(), self.b2, self.m1 > 0, self.m2 > 0,
                              dict(self.metadata if metadata is None else metadata))


# ------------------------------------------------------------------ weights file
def save_weights(path: str | Path, weights: NetworkWeights) -> Path:
    """Write ``weights`` as a YAML weights file (format: package README).

    :returns: the path written.
    """
    assert weights.mask_hidden is not None and weights.mask_output is not None
    doc = {
        'format': WEIGHTS_FORMAT,
        'version': WEIGHTS_VERSION,
        'inputs': list(weights.inputs),
        'input_units': [INPUT_NAMES[n] for n in weights.inputs],
        'input_offset': weights.input_offset.tolist(),
        'input_scale': weights.input_scale.tolist(),
        'output_scale': weights.output_scale,
        'output_unit': 'N*m (yaw axis)',
        'n_hidden': weights.n_hidden,
        'w_hidden': weights.w_hidden.tolist(),
        'b_hidden': weights.b_hidden.tolist(),
        'w_output': weights.w_output.tolist(),
        'b_output': weights.b_output,
        'mask_hidden': weights.mask_hidden.astype(int).tolist(),
        'mask_output': weights.mask_output.astype(int).tolist(),
        'metadata': dict(weights.metadata),
    }
    path = Path(path)
    header = ('# Neural-network friction estimator weights (unicycle_friction.neural, '
              'eq 3.23-3.27).\n# Format: src/unicycle_friction/README.md '
              '"Weights file".\n')
    path.write_text(header + yaml.safe_dump(doc, sort_keys=False, width=100,
                                                    default_flow_style=None))
    return path


_REQUIRED = ('format', 'version', 'inputs', 'input_offset', 'input_scale', 'output_scale',
             'w_hidden', 'b_hidden', 'w_output', 'b_output')


def load_weights(path: str | Path) -> NetworkWeights:
    """Read and validate a weights file written by :func:`save_weights`.

    :raises WeightsFileError: naming the file and the problem (missing, not YAML, wrong
        format or version, a key missing, shapes, non-finite values, scales).
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise WeightsFileError(f'{path}: cannot read the weights file ({err.strerror or err})'
                               ) from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise WeightsFileError(f'{path}: not a YAML weights file ({err})') from None
    if not isinstance(doc, dict):
        raise WeightsFileError(f'{path}: expected a mapping with keys {", ".join(_REQUIRED)}; '
                               f'got {type(doc).__name__}')
    missing = [k for k in _REQUIRED if k not in doc]
    if missing:
        raise WeightsFileError(f'{path}: missing key(s) {", ".join(missing)}')
    if doc['format'] != WEIGHTS_FORMAT or doc['version'] != WEIGHTS_VERSION:
        raise WeightsFileError(f'{path}: format {doc["format"]!r} version {doc["version"]!r};'
                               f' expected {WEIGHTS_FORMAT!r} version {WEIGHTS_VERSION}')
    if 'n_hidden' in doc and np.shape(doc['w_hidden'])[:1] != (doc['n_hidden'],):
        raise WeightsFileError(f'{path}: n_hidden = {doc["n_hidden"]!r} but w_hidden has '
                               f'{len(doc["w_hidden"])} rows')
    meta = doc.get('metadata') or {}
    if not isinstance(meta, dict):
        raise WeightsFileError(f'{path}: metadata must be a mapping')
    try:
        return NetworkWeights(
            tuple(doc['inputs']), _f64(doc['input_offset']), _f64(doc['input_scale']),
            float(doc['output_scale']), _f64(doc['w_hidden']), _f64(doc['b_hidden']),
            _f64(doc['w_output']), float(doc['b_output']),
            None if doc.get('mask_hidden') is None else np.array(doc['mask_hidden'], bool),
            None if doc.get('mask_output') is None else np.array(doc['mask_output'], bool),
            meta)
    except (ValueError, TypeError) as err:
        raise WeightsFileError(f'{path}: {err}') from None
