"""The compiled hot path of the linear plant (``unicycle_plant/_kernels.c``, issue 13).

``linear_advance`` and ``filter_substep`` must give the numbers of the Python code they
replace bit for bit (signed zeros included), on random states and inputs covering every
contact mode, and fail as that code fails (an infinite heading: ``math domain error``).
``test/test_kernels_runs.py`` checks the same on whole closed-loop runs.
"""

from __future__ import annotations

import math
import random
import struct

import pytest

from unicycle_plant import dynamics as dynamics_module
from unicycle_plant import kernels
from unicycle_plant import sensors as sensors_module
from unicycle_plant.dynamics import LinearizedDynamics
from unicycle_plant.plant import Plant
from unicycle_plant.sensors import SensorSuite


def bits(values: object) -> bytes:
    """Exact bit pattern of a tuple/list of floats (-0.0 != 0.0)."""
    return b''.join(struct.pack('<d', float(v)) for v in values)  # type: ignore[attr-defined]


def test_the_extension_is_built_and_used():
    """The workspace build compiles it (setup.py); a missing build would fall back to the
    Python code silently, 2.5x slower, so this fails instead."""
    assert kernels.KERNELS is not None, 'unicycle_plant._kernels was not built'
    assert kernels.load() is kernels.KERNELS


def test_switched_off_by_the_lean_off_variable(monkeypatch):
    monkeypatch.setenv('UNICYCLE_LEAN_OFF', f'raw,{kernels.LEAN_MEASURE}')
    assert kernels.load() is None


def _random_state(rng: random.Random) -> tuple[float, ...]:
    scale = (2.0, 0.3, 1.5, 6.0, 20.0, 50.0, 6.0, 2.0, 0.3, 100.0, 30.0, 30.0)
    return tuple(rng.uniform(-s, s) if rng.random() > 0.1 else 0.0 for s in scale)


@pytest.mark.parametrize('seed', range(4))
def test_linear_advance_is_bit_identical_to_the_python_code(robot, seed):
    rng = random.Random(seed)
    compiled = LinearizedDynamics(robot)
    reference = LinearizedDynamics(robot)
    reference._kernel = None
    assert compiled._kernel is not None
    for _ in range(2500):
        state = _random_state(rng)
        args = (rng.choice((rng.uniform(1e-5, 3e-3), 2.5e-3)),
                tuple(rng.uniform(-5, 5) for _ in range(3)),
                tuple(rng.uniform(-2, 2) for _ in range(3)),
                rng.random() < 0.5, rng.random() < 0.5,
                rng.uniform(-3, 3), rng.uniform(-1, 1))
        compiled.restore(state)
        reference.restore(state)
        compiled.advance(*args)
        reference.advance(*args)
        assert bits(compiled.save()) == bits(reference.save()), (state, args)


def _contacts(friction) -> tuple[object, ...]:
    y, t = friction.yaw, friction.turntable
    return (y.stuck, y.direction, y.torque, t.stuck, t.direction, t.torque)


def _random_nonlinear_state(rng: random.Random) -> list[float]:
    """(psi, phi, theta, alpha, beta, x, y, u1, ..., u5, wheel_torque) near upright."""
    return [rng.uniform(-3, 3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
            rng.uniform(-50, 50), rng.uniform(-3, 3), rng.uniform(-5, 5), rng.uniform(-5, 5),
            rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-6, 6),
            rng.uniform(-4, 4), rng.uniform(-3, 3)]


@pytest.mark.parametrize('fidelity', ['linear', 'nonlinear'])
@pytest.mark.parametrize('seed', range(3))
def test_compiled_substep_is_bit_identical_to_the_python_code(robot, plant_params, seed,
                                                              fidelity):
    """The compiled sub-step (select, hold torques, segments, zero-slip events) on random
    states, contact modes, torques, surfaces and pushes: the same state, contact modes and
    torques (and, nonlinear, the same hold-torque cache its first RK4 stage reuses)."""
    rng = random.Random(seed)
    params = plant_params.replace(fidelity=fidelity)
    compiled = Plant(robot, params, 0)
    reference = Plant(robot, params, 0)
    reference._fast_substep = None
    assert compiled._fast_substep is not None, 'the default plant takes the compiled sub-step'
    nonlinear = fidelity == 'nonlinear'
    yaw, tt = (2, 4) if not nonlinear else (7, 11)
    events = 0
    for _ in range(1500 if not nonlinear else 600):
        state = _random_nonlinear_state(rng) if nonlinear else list(_random_state(rng))
        for i in (yaw, tt):             # slip velocities near (or at) zero: events happen
            state[i] = rng.choice((0.0, rng.uniform(-0.05, 0.05), state[i]))
        contacts = (rng.random() < 0.5, rng.choice((1.0, -1.0)), rng.uniform(-1, 1),
                    rng.random() < 0.5, rng.choice((1.0, -1.0)), rng.uniform(-1, 1))
        scale = rng.choice((1.0, rng.uniform(0.2, 3.0)))
        ext = rng.choice((0.0, rng.uniform(-2, 2)))
        torques = (tuple(rng.uniform(-5, 5) for _ in range(3)),
                   tuple(rng.uniform(-2, 2) for _ in range(3)))
        for plant in (compiled, reference):
            plant._dynamics.restore(tuple(state))
            f = plant._friction
            (f.yaw.stuck, f.yaw.direction, f.yaw.torque, f.turntable.stuck,
             f.turntable.direction, f.turntable.torque) = contacts
            plant._tire_law.scale = scale
            plant._external_yaw = ext
            plant._substep(*torques)
        assert bits(compiled._dynamics.save()) == bits(reference._dynamics.save()), state
        assert _contacts(compiled._friction) == _contacts(reference._friction), state
        assert compiled.stick_events == reference.stick_events
        if nonlinear:
            for name in ('_hold_key', '_hold_acc'):
                got, want = getattr(compiled._dynamics, name), getattr(reference._dynamics, name)
                assert (got is None) == (want is None), name
                if got is not None:
                    assert bits(v for v in got) == bits(v for v in want), name
        events = compiled.stick_events
    assert events > 100, f'only {events} stick events: the event path was hardly taken'


def test_the_compiled_sub_step_is_switched_off_by_its_lean_off_name(robot, plant_params,
                                                                  monkeypatch):
    monkeypatch.setattr(kernels, 'SUBSTEP', False)
    assert Plant(robot, plant_params, 0)._fast_substep is None
    monkeypatch.setattr(kernels, 'SUBSTEP', True)
    monkeypatch.setattr(kernels, 'KERNELS', None)
    assert Plant(robot, plant_params, 0)._fast_substep is None


@pytest.mark.parametrize('fidelity', ['linear', 'nonlinear'])
@pytest.mark.parametrize('config', ['papadopoulos', 'asymmetric', 'high_spot'])
def test_other_contact_laws_run_the_python_sub_step(robot, plant_params, config, fidelity):
    """The compiled sub-step implements the Coulomb tire and a constant-level drive train;
    every other configuration keeps the Python code."""
    changes = {'papadopoulos': {'tire_model': 'papadopoulos'},
               'asymmetric': {'turntable_stall_model': 'asymmetric'},
               'high_spot': {'turntable_high_spot_depth': 0.2}}[config]
    params = plant_params.replace(fidelity=fidelity, **changes)
    assert Plant(robot, params, 0)._fast_substep is None
    assert Plant(robot, plant_params.replace(fidelity=fidelity), 0)._fast_substep is not None


@pytest.mark.parametrize('fidelity', ['linear', 'nonlinear'])
def test_compiled_substep_fails_as_the_python_code_does(robot, plant_params, fidelity):
    """An infinite angle: ValueError from sin/cos in both (the compiled one leaves the
    state as it was)."""
    params = plant_params.replace(fidelity=fidelity)
    for fast in (True, False):
        plant = Plant(robot, params, 0)
        if not fast:
            plant._fast_substep = None
        if fidelity == 'linear':
            state = list(_random_state(random.Random(5)))
            state[3] = math.inf          # heading
        else:
            state = _random_nonlinear_state(random.Random(5))
            state[1] = math.inf          # roll
        plant._dynamics.restore(tuple(state))
        for stuck in (False, True):      # hold torques (stuck tire) or the segment first
            plant._friction.yaw.stuck = stuck
            with pytest.raises(ValueError, match='math domain error'):
                plant._substep((0.1, 0.1, 0.1), (0.0, 0.0, 0.0))
        if fast:
            assert plant._dynamics.save() == tuple(state)


def test_linear_advance_fails_as_the_python_code_does(robot):
    """An infinite heading: ``math.cos`` raises, so does the kernel (and nothing moves)."""
    compiled = LinearizedDynamics(robot)
    reference = LinearizedDynamics(robot)
    reference._kernel = None
    state = (0.1, 0.0, 0.0, math.inf, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for dyn in (compiled, reference):
        dyn.restore(state)
        with pytest.raises(ValueError, match='math domain error'):
            dyn.advance(1e-3, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), False, False, 0.0, 0.0)
    assert compiled.save() == reference.save() == state
    with pytest.raises(TypeError, match='state'):
        kernels.KERNELS.linear_advance(compiled._consts, (0.0,) * 4, 1e-3, (0.0,) * 3,
                                       (0.0,) * 3, False, False, 0.0, 0.0, (0.0,) * 11)


def test_a_nan_state_stays_nan_in_both(robot):
    compiled = LinearizedDynamics(robot)
    reference = LinearizedDynamics(robot)
    reference._kernel = None
    state = (math.nan, 0.0, 0.1, 0.2, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for dyn in (compiled, reference):
        dyn.restore(state)
        dyn.advance(1e-3, (0.1, 0.1, 0.1), (0.0, 0.0, 0.0), False, False, 0.0, 0.0)
    assert bits(compiled.save()) == bits(reference.save())


@pytest.mark.parametrize('seed', range(3))
def test_filter_substep_is_bit_identical_to_the_python_code(robot, seed, monkeypatch):
    rng = random.Random(100 + seed)
    compiled = SensorSuite(robot.sensors, 0.0025, noise=False)
    monkeypatch.setattr(sensors_module.kernels, 'KERNELS', None)
    reference = SensorSuite(robot.sensors, 0.0025, noise=False)
    assert compiled._kernel is not None and reference._kernel is None
    import numpy as np
    start = tuple(rng.uniform(-1, 1) for _ in range(7))
    compiled.reset(start, np.random.default_rng(0))
    reference.reset(start, np.random.default_rng(0))
    compiled.set_offsets([0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.0])
    reference.set_offsets([0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.0])
    for _ in range(3000):
        signals = tuple(rng.uniform(-3, 3) for _ in range(7))
        compiled.substep(signals)
        reference.substep(signals)
        assert bits(compiled._x) == bits(reference._x)
    assert bits(compiled.filtered()) == bits(reference.filtered())


def test_objects_built_with_the_kernel_off_use_the_python_code(robot, monkeypatch):
    monkeypatch.setattr(dynamics_module.kernels, 'KERNELS', None)
    assert LinearizedDynamics(robot)._kernel is None


# ---- the nonlinear model's rk4 (translated by kernels_codegen)

def _nonlinear_case(rng: random.Random):
    state = (rng.uniform(-6, 6), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6),
             rng.uniform(-100, 100), rng.uniform(-50, 50), rng.uniform(-30, 30),
             rng.uniform(-30, 30), *(rng.uniform(-3, 3) if rng.random() > 0.1 else 0.0
                                     for _ in range(3)),
             rng.uniform(-8, 8), rng.uniform(-20, 20))
    flags = (rng.random() < 0.7, rng.random() < 0.8, rng.random() < 0.7)
    start = tuple(rng.uniform(-5, 5) for _ in range(5)) if rng.random() < 0.3 else None
    return (state, rng.uniform(1e-5, 6e-3), tuple(rng.uniform(-5, 5) for _ in range(3)),
            tuple(rng.uniform(-2, 2) for _ in range(3)), rng.uniform(-3, 3),
            rng.uniform(-1, 1), flags, start)


@pytest.mark.parametrize('seed', range(3))
def test_threebody_rk4_is_bit_identical_to_the_generated_python(robot, seed):
    from unicycle_model import threebody_generated as gen
    from unicycle_plant.nonlinear import NonlinearDynamics

    dyn = NonlinearDynamics(robot)
    rk4 = gen.bind(dyn._k)[3]
    rng = random.Random(200 + seed)
    for _ in range(1500):
        state, h, w, g, fy, ft, flags, start = _nonlinear_case(rng)
        want = rk4(h, *state, dyn._rw, *w, *g, fy, ft, *flags, start)
        got = kernels.KERNELS.threebody_rk4(dyn._k, h, state, dyn._rw, w, g, fy, ft, *flags,
                                            start)
        assert bits(got) == bits(want), (state, h, w, g, fy, ft, flags, start)


def test_threebody_rk4_fails_as_the_python_code_does(robot):
    from unicycle_model import threebody_generated as gen
    from unicycle_plant.nonlinear import NonlinearDynamics

    dyn = NonlinearDynamics(robot)
    rk4 = gen.bind(dyn._k)[3]
    upright = (0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0)
    tilted_inf = (0.0, math.inf, *upright[2:])
    for state, error, text in ((tilted_inf, ValueError, 'math domain error'),):
        with pytest.raises(error, match=text):
            rk4(1e-3, *state, dyn._rw, 0, 0, 0, 0, 0, 0, 0.0, 0.0, True, True, True, None)
        with pytest.raises(error, match=text):
            kernels.KERNELS.threebody_rk4(dyn._k, 1e-3, state, dyn._rw, (0.0,) * 3,
                                          (0.0,) * 3, 0.0, 0.0, True, True, True, None)
    zero_mass = tuple(0.0 for _ in dyn._k)   # every mass-matrix entry 0: 1/m44 fails
    with pytest.raises(ZeroDivisionError):
        gen.bind(zero_mass)[3](1e-3, *upright, dyn._rw, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, True, True, True, None)
    with pytest.raises(ZeroDivisionError, match='float division by zero'):
        kernels.KERNELS.threebody_rk4(zero_mass, 1e-3, upright, dyn._rw, (0.0,) * 3,
                                      (0.0,) * 3, 0.0, 0.0, True, True, True, None)


def test_the_committed_c_translation_is_up_to_date():
    """``_threebody_rk4.h`` is what the translator makes of today's generated module."""
    from unicycle_plant import kernels_codegen

    fresh = kernels_codegen.generate()
    committed = kernels_codegen.HEADER_PATH.read_text()
    assert fresh == committed, ('_threebody_rk4.h is stale: run '
                                '`PYTHONPATH=src/unicycle_plant python -m '
                                'unicycle_plant.kernels_codegen`')


def test_the_translator_refuses_what_it_does_not_know():
    import ast

    from unicycle_plant.kernels_codegen import _Translator

    fn = ast.parse('def rk4(h, free0, free23, free4, start):\n    a = h ** 2.0\n'
                   '    return (a,)\n').body[0]
    assert isinstance(fn, ast.FunctionDef)
    with pytest.raises(ValueError, match=r'line 2: operator Pow is not translated'):
        _Translator(fn, 0).function()
