"""``friction.method: nn`` (eq 3.23, fig 3.8): teacher, on-line learning, refusals, config."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from unicycle_friction.compensator import METHODS, CompensatorParams, FrictionCompensator
from unicycle_friction.neural import WeightsFileError, init_weights, load_weights, save_weights
from unicycle_friction.neural_law import NeuralCompensation, resolve_weights_file
from unicycle_friction.yaw_model import YawModel, friction_teacher
from unicycle_model.config import load_paramset, load_robot_params
from unicycle_model.signals import Measurement

CONFIG_DIR = Path(__file__).resolve().parents[3] / 'config'
FILES = [CONFIG_DIR / f for f in ('robot.yaml', 'graph.yaml', 'plant.yaml', 'control.yaml',
                                  'friction.yaml')]
LIMIT = 0.5                      # N*m, yaw motor shaft (only the clamp matters here)


def meas(yaw_rate: float, wheel_speed: float = 3.0, roll_rate: float = 0.0) -> Measurement:
    return Measurement(roll_rate, 0.0, yaw_rate, 0.0, 0.0, wheel_speed, 0.0)


BASE = load_paramset([CONFIG_DIR / 'friction.yaml'], '/unicycle/friction_compensator',
                     CompensatorParams, 'friction')
ROBOT = load_robot_params([CONFIG_DIR / 'robot.yaml'])


def params(**nn) -> CompensatorParams:
    """config/friction.yaml's ``friction.*`` with method nn, a fresh network (no weights
    file) and some ``nn_*`` fields changed."""
    changes = {'method': 'nn', 'nn_weights_file': '', **{f'nn_{k}': v for k, v in nn.items()}}
    return BASE.replace(**changes)


def compensator(p: CompensatorParams) -> FrictionCompensator:
    return FrictionCompensator(p, 25.0, LIMIT, ROBOT)


@pytest.fixture(scope='module')
def model(robot) -> YawModel:
    return YawModel.from_robot(robot)


def law(model: YawModel, **nn) -> NeuralCompensation:
    comp = compensator(params(**nn))
    assert isinstance(comp.law, NeuralCompensation)
    assert comp.law.yaw_model == model             # the robot's eq 3.8 model
    return comp.law


def weights_of(law_: NeuralCompensation) -> list[np.ndarray]:
    n = law_.net
    return [n.w1.copy(), n.b1.copy(), n.w2.copy(), np.array([n.b2])]


def test_nn_is_a_registered_method_and_the_shipped_config_loads_the_default_weights():
    assert 'nn' in METHODS
    p = load_paramset(FILES, '/unicycle/friction_compensator', CompensatorParams, 'friction',
                      {'friction.method': 'nn'})
    assert p.nn_weights_file
    path = resolve_weights_file(p.nn_weights_file, CONFIG_DIR)
    w = load_weights(path)                       # the shipped pre-trained network
    assert 'yaw_rate' in w.inputs and w.metadata.get('made_by', '').startswith('friction_train')
    comp = compensator(p)
    out = comp.step(meas(0.1), 0.02)
    assert math.isfinite(out.gamma) and out.refused == ''


def test_eq_3_23_command_is_gamma_gs_plus_estimate_over_n_t_clamped(model):
    law_ = law(model)
    out = law_.step(meas(0.2, 2.0), 0.05)
    assert out.gamma == pytest.approx(0.05 + out.friction_estimate / 25.0)
    big = law_.step(meas(0.2, 2.0), 3.0)
    assert big.gamma == LIMIT and big.saturated


def test_teacher_is_eq_3_12_of_the_previous_sample_and_applied_command(model):
    law_ = law(model)
    samples = [(0.10, 3.0, 0.02, 0.01), (0.13, 3.1, -0.01, -0.02), (0.08, 3.0, 0.03, 0.04)]
    prev = None
    for yaw, wheel, roll, gs in samples:
        out = law_.step(meas(yaw, wheel, roll), gs)
        if prev is None:
            assert math.isnan(law_.estimates()[0])
        else:
            expected = friction_teacher(model, *prev, yaw)
            assert law_.estimates()[0] == pytest.approx(expected, rel=1e-12)
            assert out.reference_yaw_rate == pytest.approx(model.predict(*prev))
            assert out.tracking_error == pytest.approx(yaw - model.predict(*prev))
        prev = (yaw, roll, wheel, out.gamma)


def _yaw_plant_run(model: YawModel, law_: NeuralCompensation, steps: int,
                   friction=lambda r, w: 1.2 * math.tanh(r / 0.02)) -> np.ndarray:
    """Eq 3.10 with a true Coulomb friction; the law compensates a sinusoidal Gamma_gs.
    Returns |F_hat - F| per step (F the true friction over the sample)."""
    yaw, errs = 0.0, []
    for k in range(steps):
        wheel = 3.0 + 1.5 * math.sin(2 * math.pi * k / 400)
        gs = 0.08 * math.sin(2 * math.pi * k / 23.0) + 0.03 * math.sin(2 * math.pi * k / 7.0)
        out = law_.step(meas(yaw, wheel), gs)
        f = friction(yaw, wheel)
        errs.append(abs(out.friction_estimate - f))
        yaw = model.predict(yaw, 0.0, wheel, out.gamma, f)
    return np.array(errs)


def test_fig_3_10_online_learning_tracks_its_teacher_error_falls(model):
    law_ = law(model, learning_rate=0.5, hidden=4)
    errs = _yaw_plant_run(model, law_, 1200)
    first, last = float(np.mean(errs[:100])), float(np.mean(errs[-300:]))
    assert last < 0.35 * first, (first, last)
    assert law_.estimates()[3] == 1199                        # one step per sample


def test_learning_off_leaves_the_weights_alone(model):
    law_ = law(model, online_learning=False)
    before = weights_of(law_)
    _yaw_plant_run(model, law_, 50)
    for a, b in zip(before, weights_of(law_)):
        np.testing.assert_array_equal(a, b)
    assert law_.estimates()[3] == 0 and math.isfinite(law_.estimates()[1])


@pytest.mark.parametrize('bad', [dict(yaw_rate=math.nan), dict(wheel_speed=math.inf),
                                 dict(roll_rate=-math.inf)])
def test_non_finite_measurement_is_refused_weights_untouched_estimate_held(model, bad):
    law_ = law(model, learning_rate=0.5)
    law_.step(meas(0.1), 0.02)
    good = law_.step(meas(0.12), 0.03)
    before = weights_of(law_)
    trained = law_.estimates()[3]
    kw = {'yaw_rate': 0.1, 'wheel_speed': 3.0, 'roll_rate': 0.0, **bad}
    out = law_.step(meas(**kw), 0.01)
    assert out.refused and 'non-finite' in out.refused
    assert math.isfinite(out.gamma)
    assert out.friction_estimate == good.friction_estimate
    assert out.gamma == pytest.approx(0.01 + good.friction_estimate / 25.0)
    for a, b in zip(before, weights_of(law_)):
        np.testing.assert_array_equal(a, b)
    law_.step(meas(0.1), 0.02)                     # predecessor unknown: not trained on
    assert law_.estimates()[3] == trained
    for a, b in zip(before, weights_of(law_)):
        np.testing.assert_array_equal(a, b)
    law_.step(meas(0.1), 0.02)                     # then it learns again
    assert law_.estimates()[3] == trained + 1


def test_compensator_refuses_nan_gamma_gs_before_the_law(model):
    comp = compensator(params(learning_rate=0.5))
    comp.step(meas(0.1), 0.02)
    comp.step(meas(0.11), 0.02)
    before = weights_of(comp.law)                  # type: ignore[arg-type]
    trained = comp.estimates()[3]
    out = comp.step(meas(0.1), math.nan)
    assert out.refused and math.isfinite(out.gamma)
    out = comp.step(meas(math.nan), 0.01)          # the compensator refuses it first
    assert out.refused and math.isfinite(out.gamma)
    comp.step(meas(0.1), 0.02)                     # predecessor refused: not trained on
    assert comp.estimates()[3] == trained
    for a, b in zip(before, weights_of(comp.law)):  # type: ignore[arg-type]
        np.testing.assert_array_equal(a, b)


def test_missing_or_corrupt_weights_file_is_refused_at_start(tmp_path):
    with pytest.raises(WeightsFileError, match='cannot read') as info:
        compensator(params(weights_file=str(tmp_path / 'none.yaml')))
    assert 'none.yaml' in str(info.value)
    bad = tmp_path / 'bad.yaml'
    bad.write_text('format: unicycle_friction.neural\nversion: 1\n')
    with pytest.raises(WeightsFileError, match='bad.yaml: missing key'):
        compensator(params(weights_file=str(bad)))


def test_weights_file_network_is_used_and_pruned_at_start(tmp_path, model):
    w = init_weights(('yaw_rate', 'wheel_speed', 'torque_gs'), 5, [0, 3, 0], [0.3, 1.5, 0.3],
                     4.0, seed=3)
    path = save_weights(tmp_path / 'w.yaml', w)
    law_ = law(model, weights_file=str(path), prune_threshold=0.5)
    assert law_.net.inputs == w.inputs
    assert law_.pruned > 0 and law_.net.weights().kept_weights < 20
    law_.reset()                                    # back to the file's weights, pruned again
    assert law_.net.weights().kept_weights < 20


def test_gains_change_keeps_the_network_structure_change_is_refused(model):
    comp = compensator(params(learning_rate=0.5))
    for k in range(5):
        comp.step(meas(0.1 + 0.01 * k), 0.02)
    w = weights_of(comp.law)                       # type: ignore[arg-type]
    comp.set_params(params(learning_rate=0.1, online_learning=False))
    assert comp.params.nn_learning_rate == 0.1
    for a, b in zip(w, weights_of(comp.law)):      # type: ignore[arg-type]
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match='nn_hidden cannot change'):
        comp.set_params(params(hidden=7))
