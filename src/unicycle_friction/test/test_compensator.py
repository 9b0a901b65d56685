"""Friction compensator laws (eq 2.14) and their input handling."""

import math
from pathlib import Path

import pytest

from unicycle_friction.compensator import CompensatorParams, FrictionCompensator
from unicycle_model.config import load_paramset
from unicycle_model.paramset import ParameterError
from unicycle_model.signals import Measurement

CONFIG = Path(__file__).resolve().parents[3] / 'config'
# The laws' tests start from the pre-chapter-3 configuration (baseline, no turntable
# layer); config/friction.yaml's default is the chapter-3 MRAC (docs/results/chapter3.md).
BASE = load_paramset([CONFIG / 'friction.yaml'], '/unicycle/friction_compensator',
                     CompensatorParams, 'friction').replace(method='baseline',
                                                           turntable_model=False)


def friction_params(**changes) -> CompensatorParams:
    """``friction.*`` of config/friction.yaml with some top-level fields changed."""
    return BASE.replace(**changes) if changes else BASE


MEAS = Measurement(0.0, 0.0, 0.1, 0.0, 0.0, 3.3, 0.0)


def make(method='baseline', c=1.25, limit=0.6):
    return FrictionCompensator(friction_params(method=method, baseline_c=c), 25.0, limit)


def test_baseline_adds_c_over_nt_with_the_sign_of_gamma_gs():
    comp = make()
    for g in (0.01, -0.01, 0.2, -0.3):
        out = comp.step(MEAS, g)
        assert out.gamma == pytest.approx(g + math.copysign(1.25 / 25.0, g))  # eq 2.14
        assert out.friction_estimate == pytest.approx(math.copysign(1.25, g))
        assert not out.saturated


def test_baseline_leaves_zero_command_at_zero():
    assert make().step(MEAS, 0.0).gamma == 0.0


def test_none_passes_gamma_gs_through():
    comp = make('none')
    assert comp.step(MEAS, 0.123).gamma == 0.123
    assert comp.estimates() == []


def test_output_saturates_at_the_motor_limit():
    out = make(limit=0.3).step(MEAS, 0.29)
    assert out.saturated and out.gamma == pytest.approx(0.3)
    out = make(limit=0.3).step(MEAS, -5.0)
    assert out.saturated and out.gamma == pytest.approx(-0.3)


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_non_finite_input_never_reaches_the_output(bad):
    comp = make()
    good = comp.step(MEAS, 0.1).gamma
    out = comp.step(MEAS, bad)
    assert math.isfinite(out.gamma) and out.gamma == good
    assert 'non-finite' in out.refused


def test_method_switch_applies_at_next_step():
    comp = make()
    assert comp.step(MEAS, 0.1).gamma != 0.1
    comp.set_params(friction_params(method='none', baseline_c=1.25))
    assert comp.step(MEAS, 0.1).gamma == 0.1


def test_bad_parameters_are_refused_with_name_value_and_range():
    with pytest.raises(ParameterError, match=r"method = 'mrac' is not allowed"):
        friction_params(method='mrac')
    with pytest.raises(ParameterError, match=r'baseline_c = -1.0 is out of range \[0.0, 20.0\]'):
        friction_params(method='baseline', baseline_c=-1.0)
