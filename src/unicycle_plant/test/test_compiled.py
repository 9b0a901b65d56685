"""The physics modules compiled by mypyc from their Python source (``setup.py``) give the
numbers of the same source run by the interpreter, bit for bit (signed zeros included): on
random segments and sub-steps of both rigid-body models covering every contact mode, the
zero-slip events and every contact law, on the sensor filters, on the failures (an infinite
angle), and on whole closed-loop runs of scenarios that take each path of the plant's step
(a static floor; surface changes and pushes, sub-step by sub-step).
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.machinery
import math
import random
import struct

import numpy as np
import pytest

from unicycle_plant.dynamics import LinearizedDynamics
from unicycle_plant.plant import Plant
from unicycle_plant.sensors import SensorSuite

#: the modules setup.py compiles
COMPILED = ('actuators', 'disturbances', 'dynamics', 'filters', 'friction', 'nonlinear',
            'plant', 'sensors', 'surfaces')


def bits(values: object) -> bytes:
    """Exact bit pattern of a sequence of floats (-0.0 != 0.0)."""
    return b''.join(struct.pack('<d', float(v)) for v in values)  # type: ignore[attr-defined]


@pytest.mark.parametrize('name', COMPILED)
def test_the_physics_is_compiled(name, interpreted):
    """The workspace build compiles each module (a missing build would run the Python
    silently, 2-5x slower, so this fails instead); the reference is its source."""
    module = importlib.import_module(f'unicycle_plant.{name}')
    assert module.__file__ is not None
    assert module.__file__.endswith(tuple(importlib.machinery.EXTENSION_SUFFIXES)), \
        f'unicycle_plant.{name} is not compiled: {module.__file__}'
    assert interpreted(name).__file__.endswith(f'{name}.py')


def _random_state(rng: random.Random) -> tuple[float, ...]:
    scale = (2.0, 0.3, 1.5, 6.0, 20.0, 50.0, 6.0, 2.0, 0.3, 100.0, 30.0, 30.0)
    return tuple(rng.uniform(-s, s) if rng.random() > 0.1 else 0.0 for s in scale)


def _random_nonlinear_state(rng: random.Random) -> list[float]:
    """(psi, phi, theta, alpha, beta, x, y, u1, ..., u5, wheel_torque) near upright."""
    return [rng.uniform(-3, 3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
            rng.uniform(-50, 50), rng.uniform(-3, 3), rng.uniform(-5, 5), rng.uniform(-5, 5),
            rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-6, 6),
            rng.uniform(-4, 4), rng.uniform(-3, 3)]


@pytest.mark.parametrize('seed', range(4))
def test_linear_advance_is_bit_identical(robot, interpreted, seed):
    rng = random.Random(seed)
    compiled = LinearizedDynamics(robot)
    reference = interpreted('dynamics').LinearizedDynamics(robot)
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


#: contact laws: the default (Coulomb tire, constant-level drive train) and the others
LAWS = {'default': {}, 'papadopoulos': {'tire_model': 'papadopoulos'},
        'asymmetric': {'turntable_stall_model': 'asymmetric'},
        'high_spot': {'turntable_high_spot_depth': 0.2}}


@pytest.mark.parametrize('fidelity', ['linear', 'nonlinear'])
@pytest.mark.parametrize('law', list(LAWS))
@pytest.mark.parametrize('seed', range(3))
def test_substep_is_bit_identical(robot, plant_params, interpreted, seed, law, fidelity):
    """``Plant._substep`` (mode selection, hold torques, segments, zero-slip events) on
    random states, contact modes, torques, surfaces and pushes: the same state, contact
    modes and torques (and, nonlinear, the same hold-torque cache its first RK4 stage
    reuses)."""
    rng = random.Random(seed)
    params = plant_params.replace(fidelity=fidelity, **LAWS[law])
    compiled = Plant(robot, params, 0)
    reference = interpreted('plant').Plant(robot, params, 0)
    nonlinear = fidelity == 'nonlinear'
    yaw, tt = (2, 4) if not nonlinear else (7, 11)
    events = 0
    n = (1500 if not nonlinear else 600) if law == 'default' else 300
    for _ in range(n):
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
    if law != 'papadopoulos':           # the smooth tire never sticks
        assert events > 50, f'only {events} stick events: the event path was hardly taken'


@pytest.mark.parametrize('fidelity', ['linear', 'nonlinear'])
def test_substep_fails_as_the_python_code_does(robot, plant_params, interpreted, fidelity):
    """An infinite angle: ValueError from sin/cos in both, and the same state after it."""
    params = plant_params.replace(fidelity=fidelity)
    if fidelity == 'linear':
        state = list(_random_state(random.Random(5)))
        state[3] = math.inf          # heading
    else:
        state = _random_nonlinear_state(random.Random(5))
        state[1] = math.inf          # roll
    for stuck in (False, True):      # hold torques (stuck tire) or the segment first
        after = []
        for plant in (Plant(robot, params, 0), interpreted('plant').Plant(robot, params, 0)):
            plant._dynamics.restore(tuple(state))
            plant._friction.yaw.stuck = stuck
            with pytest.raises(ValueError, match='math domain error'):
                plant._substep((0.1, 0.1, 0.1), (0.0, 0.0, 0.0))
            after.append(bits(plant._dynamics.save()))
        assert after[0] == after[1]


def test_a_nan_state_stays_nan_in_both(robot, interpreted):
    state = (math.nan, 0.0, 0.1, 0.2, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    out = []
    for dyn in (LinearizedDynamics(robot), interpreted('dynamics').LinearizedDynamics(robot)):
        dyn.restore(state)
        dyn.advance(1e-3, (0.1, 0.1, 0.1), (0.0, 0.0, 0.0), False, False, 0.0, 0.0)
        out.append(bits(dyn.save()))
    assert out[0] == out[1]


@pytest.mark.parametrize('seed', range(3))
def test_sensor_filters_are_bit_identical(robot, interpreted, seed):
    rng = random.Random(100 + seed)
    compiled = SensorSuite(robot.sensors, 0.0025, noise=False)
    reference = interpreted('sensors').SensorSuite(robot.sensors, 0.0025, noise=False)
    start = tuple(rng.uniform(-1, 1) for _ in range(7))
    for suite in (compiled, reference):
        suite.reset(start, np.random.default_rng(0))
        suite.set_offsets([0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.0])
    for _ in range(3000):
        signals = tuple(rng.uniform(-3, 3) for _ in range(7))
        compiled.substep(signals)
        reference.substep(signals)
        assert bits(compiled._x) == bits(reference._x)
    assert bits(compiled.filtered()) == bits(reference.filtered())


# ---- whole closed-loop runs (the in-process runner with either plant)

def _run_bits(run) -> bytes:
    out = []
    for series in (run.truth, run.measurements):
        for sample in series:
            for v in dataclasses.astuple(sample):
                if isinstance(v, float):
                    out.append(struct.pack('<d', v))
                else:
                    out.append(repr(v).encode())
    out += [struct.pack('<d', float(v)) for v in (*run.wheel_torque, *run.turntable_torque)]
    return b''.join(out)


@pytest.mark.parametrize('fidelity', ['linear', 'nonlinear'])
@pytest.mark.parametrize('name', ['default', 'push', 'surface_transition'])
def test_whole_runs_are_bit_identical(name, fidelity, interpreted, monkeypatch):
    """Every sample of the truth and of the measurements and every command of a
    closed-loop run, compiled plant against interpreted plant."""
    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.spec import resolve_scenario
    from unicycle_sim import inprocess

    files = default_params_files()
    scenario = resolve_scenario(name)
    over = {'plant.fidelity': fidelity}
    compiled = inprocess.run_inprocess(files, scenario, plant_overrides=over)
    monkeypatch.setattr(inprocess, 'Plant', interpreted('plant').Plant)
    reference = inprocess.run_inprocess(files, scenario, plant_overrides=over)
    assert len(compiled.truth) == len(reference.truth) > 300
    assert _run_bits(compiled) == _run_bits(reference)
