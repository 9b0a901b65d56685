"""The neural-network core (eq 3.24-3.27, fig 3.9): activation, forward pass, gradient,
back-propagation, pruning, weights file."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from unicycle_friction.neural import (
    FrictionNetwork,
    NetworkWeights,
    WeightsFileError,
    activation,
    activation_derivative,
    init_weights,
    load_weights,
    save_weights,
)

INPUTS = ('yaw_rate', 'wheel_speed', 'torque_gs')


def net(seed: int = 1, hidden: int = 5, spread: float = 1.0) -> FrictionNetwork:
    w = init_weights(INPUTS, hidden, [0.0, 3.0, 0.0], [0.3, 1.5, 0.2], 4.0, seed, spread)
    n = FrictionNetwork(w)
    n.b1 += np.random.default_rng(seed + 100).uniform(-0.5, 0.5, hidden)
    n.b2 = 0.1
    return n


def test_eq_3_24_activation_is_the_scaled_logistic_and_eq_3_27_its_derivative():
    x = np.linspace(-8.0, 8.0, 33)
    f1 = 1.0 / (1.0 + np.exp(-x))
    np.testing.assert_allclose(activation(x), 2.0 / (1.0 + np.exp(-x)) - 1.0, atol=1e-14)
    np.testing.assert_allclose(activation_derivative(x), 2.0 * f1 * (1.0 - f1), atol=1e-14)
    h = 1e-6
    np.testing.assert_allclose(activation_derivative(x),
                               (activation(x + h) - activation(x - h)) / (2 * h), atol=1e-8)
    assert np.all(np.abs(activation(x)) < 1.0) and activation(0.0) == 0.0


def test_forward_pass_by_hand_eq_3_26():
    w = NetworkWeights(('yaw_rate', 'wheel_speed'), [0.0, 3.0], [0.5, 2.0], 5.0,
                       [[1.0, -2.0], [0.5, 0.25]], [0.1, -0.2], [1.5, -1.0], 0.3)
    n = FrictionNetwork(w)
    u = np.array([0.2, 4.0])
    x = np.array([0.4, 0.5])                        # (u - offset)/scale
    f = lambda v: 2.0 / (1.0 + math.exp(-v)) - 1.0  # noqa: E731
    h = [f(1.0 * x[0] - 2.0 * x[1] + 0.1), f(0.5 * x[0] + 0.25 * x[1] - 0.2)]
    expected = 5.0 * f(1.5 * h[0] - 1.0 * h[1] + 0.3)
    assert n.estimate(u) == pytest.approx(expected, rel=1e-12)
    assert n.estimate_batch(np.array([u, u]))[1] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize('seed', [1, 2, 3])
def test_backprop_gradient_matches_finite_differences(seed):
    n = net(seed)
    x = n.normalize(np.array([0.15, 2.5, -0.1]))
    target = 1.7                                      # N*m

    def loss() -> float:
        return n.gradients(x, target)[4]

    dw1, db1, dw2, db2, _ = n.gradients(x, target)
    eps = 1e-6
    for arr, grad in ((n.w1, dw1), (n.b1, db1), (n.w2, dw2)):
        num = np.zeros_like(arr)
        for idx in np.ndindex(arr.shape):
            old = arr[idx]
            arr[idx] = old + eps
            up = loss()
            arr[idx] = old - eps
            down = loss()
            arr[idx] = old
            num[idx] = (up - down) / (2 * eps)
        np.testing.assert_allclose(grad, num, rtol=1e-5, atol=1e-10)
    old = n.b2
    n.b2 = old + eps
    up = loss()
    n.b2 = old - eps
    down = loss()
    n.b2 = old
    assert db2 == pytest.approx((up - down) / (2 * eps), rel=1e-5, abs=1e-10)


@pytest.mark.parametrize('seed', range(6))
def test_one_backprop_step_lowers_the_error_on_that_sample(seed):
    rng = np.random.default_rng(seed)
    n = net(seed)
    u = np.array([rng.normal(0, 0.3), rng.uniform(1, 5.5), rng.normal(0, 0.2)])
    target = float(rng.uniform(-3.0, 3.0))
    before = abs(n.estimate(u) - target)
    err = n.train_step(u, target, rate=0.2)
    assert err == pytest.approx(n.estimate(u) - target, abs=abs(err))  # returned pre-step
    assert abs(n.estimate(u) - target) < before


def test_training_fits_a_coulomb_friction_over_wheel_speed():
    """c(Omega) sgn(psidot), c = 5.5/Omega (eq 3.124's nominal): the net learns it."""
    rng = np.random.default_rng(0)
    u = np.column_stack([rng.normal(0, 0.3, 1500), rng.uniform(1.5, 5.5, 1500),
                         np.zeros(1500)])
    t = 5.5 / u[:, 1] * np.tanh(u[:, 0] / 0.05)
    n = FrictionNetwork(init_weights(INPUTS, 6, [0, 3.5, 0], [0.3, 1.5, 0.2], 5.0, 0))
    start = n.rms_error(u, t)
    for _ in range(15):
        n.train_epoch(u, t, 0.1, rng.permutation(len(t)))
    assert n.rms_error(u, t) < 0.25 * start


def test_non_finite_input_or_teacher_is_refused_and_weights_untouched():
    n = net()
    before = n.weights()
    for u, t in ((np.array([math.nan, 3.0, 0.0]), 1.0), (np.array([0.1, 3.0, 0.0]), math.inf)):
        with pytest.raises(ValueError, match='non-finite'):
            n.train_step(u, t, 0.5)
    after = n.weights()
    for name in ('w_hidden', 'b_hidden', 'w_output'):
        np.testing.assert_array_equal(getattr(before, name), getattr(after, name))
    assert before.b_output == after.b_output


def test_pruning_removes_small_weights_keeps_outputs_close_and_they_stay_removed():
    n = net(4, hidden=6)
    n.w1[0, 1] = 1e-4
    n.w1[3, 2] = -2e-4
    n.w2[5] = 3e-4
    u = np.column_stack([np.linspace(-0.6, 0.6, 50), np.linspace(1, 5.5, 50),
                         np.linspace(-0.3, 0.3, 50)])
    before = n.estimate_batch(u)
    removed = n.prune(0.01)
    w = n.weights()
    assert removed >= 3
    assert not w.mask_hidden[0, 1] and not w.mask_hidden[3, 2] and not w.mask_output[5]
    assert w.w_hidden[0, 1] == 0.0 and w.w_output[5] == 0.0
    assert not w.mask_hidden[5].any()                 # unit 5 reaches nothing: inputs gone
    np.testing.assert_allclose(n.estimate_batch(u), before, atol=0.01 * n.output_scale)
    for _ in range(20):
        n.train_step(u[7], 2.0, 0.5)
    w = n.weights()
    assert w.w_hidden[0, 1] == 0.0 and w.w_output[5] == 0.0 and not w.w_hidden[5].any()


def test_pruning_a_unit_without_inputs_folds_it_into_the_output_bias_exactly():
    n = net(5, hidden=3)
    n.w1[1, :] = 1e-6                 # unit 1: its output is the constant f(b1)
    u = np.array([[0.1, 3.0, 0.05], [-0.4, 5.0, -0.1]])
    before = n.estimate_batch(u)
    n.prune(0.001)
    assert not n.weights().mask_output[1]
    np.testing.assert_allclose(n.estimate_batch(u), before, atol=1e-5)


def test_pruning_threshold_out_of_range_is_refused():
    with pytest.raises(ValueError, match=r'\[0, 1\)'):
        net().prune(1.0)


def test_weights_file_round_trip(tmp_path):
    n = net(6)
    n.prune(0.2)
    w = n.weights({'made_by': 'test'})
    path = save_weights(tmp_path / 'w.yaml', w)
    back = load_weights(path)
    assert back.inputs == w.inputs and back.metadata == {'made_by': 'test'}
    for name in ('input_offset', 'input_scale', 'w_hidden', 'b_hidden', 'w_output',
                 'mask_hidden', 'mask_output'):
        np.testing.assert_array_equal(getattr(back, name), getattr(w, name))
    u = np.array([0.2, 2.0, -0.1])
    assert FrictionNetwork(back).estimate(u) == n.estimate(u)


def _corrupt(tmp_path, change):
    path = save_weights(tmp_path / 'w.yaml', net().weights())
    doc = yaml.safe_load(path.read_text())
    change(doc)
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize('change, problem', [
    (lambda d: d.pop('w_output'), 'missing key.*w_output'),
    (lambda d: d.update(format='something'), 'format'),
    (lambda d: d.update(version=99), 'version'),
    (lambda d: d['w_hidden'].pop(), 'n_hidden'),
    (lambda d: d.update(b_hidden=[0.0]), 'b_hidden has shape'),
    (lambda d: d['w_output'].__setitem__(0, float('nan')), 'non-finite'),
    (lambda d: d.update(input_scale=[0.3, -1.0, 0.2]), 'scale must be > 0'),
    (lambda d: d.update(inputs=['yaw_rate', 'speed', 'torque_gs']), 'each must be one of'),
    (lambda d: d['mask_output'].__setitem__(0, 0), 'pruned weight'),
    (lambda d: d.update(w_hidden='abc'), 'w_hidden'),
])
def test_load_refuses_a_corrupt_weights_file_naming_file_and_problem(tmp_path, change, problem):
    path = _corrupt(tmp_path, change)
    with pytest.raises(WeightsFileError, match=problem) as info:
        load_weights(path)
    assert str(path) in str(info.value)


def test_load_refuses_missing_and_non_yaml_files(tmp_path):
    with pytest.raises(WeightsFileError, match='cannot read') as info:
        load_weights(tmp_path / 'nope.yaml')
    assert 'nope.yaml' in str(info.value)
    bad = tmp_path / 'bad.yaml'
    bad.write_text('w: [1, 2\n')
    with pytest.raises(WeightsFileError, match='not a YAML'):
        load_weights(bad)
    bad.write_text('- 1\n- 2\n')
    with pytest.raises(WeightsFileError, match='expected a mapping'):
        load_weights(bad)
