"""Yaw reference model (eq 3.8, 3.10-3.11), error reset (eq 3.97), teacher (eq 3.12)."""

import math

import numpy as np
import pytest

from unicycle_friction.yaw_model import (
    FrictionTeacher,
    YawModel,
    YawReferenceModel,
    friction_teacher,
)
from unicycle_model.lateral import lateral_matrices


@pytest.fixture
def model(robot):
    return YawModel.from_robot(robot)


def test_from_robot_takes_eq_4_100_coefficients(robot, model):
    assert model.inertia == pytest.approx(0.1898, abs=5e-5)  # m22, eq 4.100
    assert model.viscous == pytest.approx(0.0245)
    assert model.gear_ratio == 25.0
    assert model.period == pytest.approx(1.0 / 18.2)


@pytest.mark.parametrize('omega', [1.0, 3.3, 5.5])
def test_acceleration_is_the_yaw_row_of_the_lateral_model(robot, model, omega):
    a, b = lateral_matrices(robot, omega)
    x = np.array([0.3, 0.02, -0.4])  # roll rate, roll, yaw rate
    gamma = 0.07
    expected = float((a @ x)[2] + b[2, 0] * gamma)
    assert model.acceleration(x[2], x[0], omega, gamma) == pytest.approx(expected, rel=1e-12)


def test_friction_enters_with_a_minus_sign(model):
    a0 = model.acceleration(0.1, 0.0, 3.0, 0.05)
    a1 = model.acceleration(0.1, 0.0, 3.0, 0.05, friction=1.0)
    assert a1 - a0 == pytest.approx(-1.0 / model.inertia)


def test_teacher_recovers_the_friction_of_an_euler_plant(model):
    # plant = eq 3.10 with a known friction: eq 3.12 must give it back exactly
    rng = np.random.default_rng(1)
    for _ in range(50):
        r, p, w, g = rng.normal(size=4) * (0.5, 0.5, 3.0, 0.1)
        f_true = rng.normal() * 2.0
        nxt = model.predict(r, p, w, g, friction=f_true)
        assert friction_teacher(model, r, p, w, g, nxt) == pytest.approx(f_true, abs=1e-9)


def test_teacher_is_nan_on_non_finite_input(model):
    assert math.isnan(friction_teacher(model, math.nan, 0.0, 3.0, 0.0, 0.1))
    assert math.isnan(friction_teacher(model, 0.1, 0.0, 3.0, 0.0, math.inf))


def test_stateful_teacher_lags_one_sample_and_survives_a_bad_sample(model):
    teacher = FrictionTeacher(model)
    f_true = 1.3
    r = 0.2
    assert math.isnan(teacher.update(r, 0.0, 3.0, 0.02))  # nothing to compare yet
    r = model.predict(r, 0.0, 3.0, 0.02, friction=f_true)
    assert teacher.update(r, 0.0, 3.0, 0.02) == pytest.approx(f_true)
    assert math.isnan(teacher.update(math.nan, 0.0, 3.0, 0.02))  # refused
    assert math.isnan(teacher.update(r, 0.0, 3.0, 0.02))          # no valid predecessor
    r2 = model.predict(r, 0.0, 3.0, 0.02, friction=-0.4)
    assert teacher.update(r2, 0.0, 3.0, 0.02) == pytest.approx(-0.4)


def test_reset_every_sample_makes_the_reference_follow_the_measurement(model):
    ref = YawReferenceModel(model, reset_every=1)
    meas = [0.1, -0.3, 0.7, 0.0]
    for r in meas:
        out = ref.step(r, 0.0, 3.0, 0.01)
        assert out == model.predict(r, 0.0, 3.0, 0.01)  # eq 3.97 with z = 1


def test_without_reset_the_reference_ignores_later_measurements(model):
    ref = YawReferenceModel(model, reset_every=0)
    first = ref.step(0.1, 0.0, 3.0, 0.0)
    second = ref.step(5.0, 0.0, 3.0, 0.0)  # measurement far off: not used
    assert second == model.predict(first, 0.0, 3.0, 0.0)


def test_reset_every_z_samples(model):
    ref = YawReferenceModel(model, reset_every=3)
    outs = [ref.step(float(k), 0.0, 3.0, 0.0) for k in range(7)]
    for k in (0, 3, 6):   # reset from the measurement
        assert outs[k] == model.predict(float(k), 0.0, 3.0, 0.0)
    for k in (1, 2, 4, 5):  # propagated from the previous reference
        assert outs[k] == model.predict(outs[k - 1], 0.0, 3.0, 0.0)


def test_drifting_gyro_bias_accumulates_without_reset_only(model):
    # a measured yaw rate with a slowly growing bias b(k): a model that propagates forever
    # accumulates the error, a reset model sees one sample's worth (fig 3.12's mechanism)
    errors = {}
    for z in (0, 1):
        ref = YawReferenceModel(model, reset_every=z)
        true = 0.0
        e = 0.0
        for k in range(200):
            bias = 1e-4 * k
            if k:
                e = ref.tracking_error(true + bias)
            ref.step(true + bias, 0.0, 3.0, 0.0)
        errors[z] = abs(e)
    assert errors[1] < 3e-4
    assert errors[0] > 50 * errors[1]


def test_negative_z_is_refused(model):
    with pytest.raises(ValueError, match='z of eq 3.97'):
        YawReferenceModel(model, reset_every=-1)


def test_bad_model_coefficients_are_refused():
    with pytest.raises(ValueError, match='inertia'):
        YawModel(0.0, 0.0245, 0.0893, 25.0, 0.055)
    with pytest.raises(ValueError, match='period'):
        YawModel(0.19, 0.0245, 0.0893, 25.0, math.nan)
