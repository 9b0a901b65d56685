"""The compensation-law seam: protocol, registry, reset, switching methods while running."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import pytest

from unicycle_friction.compensator import (
    METHODS,
    BaselineCompensation,
    CompensatorParams,
    FrictionCompensator,
    NoCompensation,
)
from unicycle_friction.law import (
    LAWS,
    CompensationLaw,
    CompensatorOutput,
    YawDrive,
    law_names,
    make_law,
    register,
    unregister,
)
from unicycle_model.config import load_paramset, load_robot_params
from unicycle_model.paramset import param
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


N_T, LIMIT = 25.0, 0.6
ROBOT = load_robot_params([CONFIG / 'robot.yaml'])
DRIVE = YawDrive(N_T, LIMIT, ROBOT)
MEAS = Measurement(0.0, 0.0, 0.1, 0.0, 0.0, 4.0, 0.0)     # Omega = 4 rad/s (eq 2.14 tuning)
INPUTS = [0.01, -0.2, 0.0, 0.55, -0.7, 0.3]              # N*m at the shaft


def params(method: str = 'baseline', c: float = 1.25) -> CompensatorParams:
    return friction_params(method=method, baseline_c=c)


# ------------------------------------------------------------- a stateful law for the tests
@dataclass(frozen=True)
class ToyParams(CompensatorParams):
    """``friction.*`` with one more (test-only) method and its gain."""

    method: str = param('', doc='compensation law', source='test',
                        choices=(*METHODS, 'toy'), read_only=False)
    toy_gain: float = param('1', 0.0, 10.0, doc='toy integrator gain', source='test',
                            read_only=False, default=1.0)


class ToyIntegrator:
    """Adapts an estimate by integrating Gamma_gs: stands in for an MRAC law's state."""

    def __init__(self, params: ToyParams, drive: YawDrive) -> None:
        self.parameters = params
        self._drive = drive
        self.estimate = 0.0

    def step(self, measurement: Measurement, gamma_gs: float) -> CompensatorOutput:
        if gamma_gs == 0.5:
            return CompensatorOutput(math.nan, 0.0, 0.0, 0.0, False, '')   # a broken law
        self.estimate += self.parameters.toy_gain * gamma_gs
        gamma, sat = self._drive.saturate(gamma_gs + self.estimate / self._drive.gear_ratio)
        return CompensatorOutput(gamma, self.estimate, 0.0, 0.0, sat, '')

    def reset(self) -> None:
        self.estimate = 0.0

    @property
    def estimate_names(self) -> list[str]:
        return ['toy [N*m yaw axis]']

    def estimates(self) -> list[float]:
        return [self.estimate]

    @property
    def fixes(self) -> tuple[str, ...]:
        return ()


@pytest.fixture
def toy():
    register('toy')(ToyIntegrator)
    yield
    unregister('toy')


def toy_params(method: str = 'toy', gain: float = 1.0) -> ToyParams:
    base = friction_params()
    return ToyParams(method=method, baseline_c=1.25, turntable_model=False,
                     turntable_stick_speed=base.turntable_stick_speed, mrac=base.mrac,
                     toy_gain=gain)


def run(comp_or_law, inputs=INPUTS) -> list[CompensatorOutput]:
    return [comp_or_law.step(MEAS, g) for g in inputs]


# ------------------------------------------------------------------------------ protocol
def test_registered_methods_are_the_parameter_choices():
    assert law_names() == METHODS
    assert METHODS[:2] == ('none', 'baseline')
    for name in ('mrac_yaw', 'mrac_lateral', 'mrac_turntable'):
        assert name in METHODS
    assert [s.choices for name, _, s, _ in CompensatorParams.specs() if name == 'method'] == [
        METHODS]
    assert LAWS['none'] is NoCompensation and LAWS['baseline'] is BaselineCompensation


@pytest.mark.parametrize('method', METHODS)
def test_every_registered_law_implements_the_protocol(method):
    law = make_law(params(method), DRIVE)
    assert isinstance(law, CompensationLaw)
    assert law.parameters == params(method)
    assert len(law.estimate_names) == len(law.estimates())
    assert all('[' in name for name in law.estimate_names)            # names carry units


def test_an_object_missing_a_member_is_not_a_law():
    class StepOnly:
        def step(self, measurement, gamma_gs):
            return None
    assert not isinstance(StepOnly(), CompensationLaw)


@pytest.mark.parametrize('method', METHODS)
def test_reset_restores_the_initial_state(method):
    fresh, used = make_law(params(method), DRIVE), make_law(params(method), DRIVE)
    run(used)
    used.reset()
    assert run(used) == run(fresh)


def test_reset_restores_an_adapted_state(toy):
    fresh, used = make_law(toy_params(), DRIVE), make_law(toy_params(), DRIVE)
    run(used)
    assert used.estimates() != [0.0]
    used.reset()
    assert used.estimates() == [0.0]
    assert run(used) == run(fresh)


def test_compensator_reset_forgets_the_held_command():
    comp = FrictionCompensator(params(), N_T, LIMIT, ROBOT)
    assert comp.step(MEAS, 0.2).gamma != 0.0
    comp.reset()
    assert comp.step(MEAS, math.nan).gamma == 0.0


# -------------------------------------------------------------------------------- units
def test_baseline_output_units_at_4_rad_s_on_tile_eq_2_14():
    out = make_law(params(), DRIVE).step(MEAS, 0.1)
    assert out.friction_estimate == 1.25                               # N*m, yaw axis
    assert out.gamma == pytest.approx(0.1 + 1.25 / N_T)                # N*m, shaft
    assert (out.gamma - 0.1) * N_T == pytest.approx(out.friction_estimate)
    assert math.isnan(out.reference_yaw_rate) and math.isnan(out.tracking_error)
    assert make_law(params(), DRIVE).estimates() == [1.25]


def test_yaw_drive_clamps_at_the_motor_limit():
    assert DRIVE.saturate(0.59) == (0.59, False)
    assert DRIVE.saturate(0.61) == (0.6, True)
    assert DRIVE.saturate(-7.0) == (-0.6, True)


# ---------------------------------------------------------------- switching while running
def test_compensator_follows_the_selected_law_bit_for_bit():
    for method in METHODS:
        comp = FrictionCompensator(params(method), N_T, LIMIT, ROBOT)
        assert run(comp) == run(make_law(params(method), DRIVE))
        assert comp.params.method == method and type(comp.law) is LAWS[method]


def test_switching_methods_back_and_forth_applies_at_the_next_step():
    comp = FrictionCompensator(params('baseline'), N_T, LIMIT, ROBOT)
    for method in ('none', 'baseline', 'none'):
        comp.set_params(params(method))
        assert comp.params.method == method
        assert comp.step(MEAS, 0.1) == make_law(params(method), DRIVE).step(MEAS, 0.1)
        assert comp.estimates() == make_law(params(method), DRIVE).estimates()


def test_new_gains_apply_at_the_next_step_without_rebuilding_the_law():
    comp = FrictionCompensator(params(c=1.25), N_T, LIMIT, ROBOT)
    law = comp.law
    comp.set_params(params(c=2.5))
    assert comp.law is law and comp.estimates() == [2.5]
    assert comp.step(MEAS, 0.1).gamma == pytest.approx(0.1 + 2.5 / N_T)


def test_new_gains_keep_the_adapted_state_a_new_method_starts_fresh(toy):
    comp = FrictionCompensator(toy_params(), N_T, LIMIT, ROBOT)
    run(comp, [0.1, 0.1])
    assert comp.estimates() == [pytest.approx(0.2)]
    comp.set_params(toy_params(gain=2.0))                    # same method: state kept
    assert comp.step(MEAS, 0.1).friction_estimate == pytest.approx(0.4)
    comp.set_params(toy_params('baseline'))
    assert comp.estimates() == [1.25]
    comp.set_params(toy_params())                            # back: a fresh law
    assert comp.estimates() == [0.0]


def test_a_non_finite_command_from_a_law_is_refused_and_the_last_held(toy):
    comp = FrictionCompensator(toy_params(), N_T, LIMIT, ROBOT)
    good = comp.step(MEAS, 0.1).gamma
    out = comp.step(MEAS, 0.5)
    assert out.gamma == good and "friction.method 'toy'" in out.refused


# -------------------------------------------------------------------------------- registry
def test_a_name_can_be_registered_once():
    with pytest.raises(ValueError, match="'baseline'.*already registered"):
        register('baseline')(ToyIntegrator)
    assert LAWS['baseline'] is BaselineCompensation


def test_an_unregistered_method_names_the_parameter_and_the_choices():
    with pytest.raises(ValueError, match=r"friction.method = 'mrac' .* 'none', 'baseline'"):
        make_law(SimpleNamespace(method='mrac'), DRIVE)
