"""The generated C of the nonlinear model (``unicycle_plant/_threebody.c``): ``rk4`` and
``constrained`` give the numbers of the generated Python closures bit for bit (signed zeros
included) and fail as they fail; the committed C is what the translator makes of today's
generated module.  ``test/test_kernels_runs.py`` checks the same on whole closed-loop runs.
"""

from __future__ import annotations

import math
import random
import struct

import pytest

from unicycle_model import threebody_generated as gen
from unicycle_plant import kernels
from unicycle_plant.nonlinear import NonlinearDynamics


def bits(values: object) -> bytes:
    """Exact bit pattern of a tuple/list of floats (-0.0 != 0.0)."""
    return b''.join(struct.pack('<d', float(v)) for v in values)  # type: ignore[attr-defined]


def test_the_extension_is_built_and_used(robot):
    """The workspace build compiles it (setup.py); a missing build would fall back to the
    Python closures silently, several times slower, so this fails instead."""
    assert kernels.KERNELS is not None, 'unicycle_plant._threebody was not built'
    assert kernels.load() is kernels.KERNELS
    assert NonlinearDynamics(robot)._kernel is kernels.KERNELS


def test_objects_built_with_the_kernel_off_use_the_python_closures(robot, monkeypatch):
    monkeypatch.setattr(kernels, 'KERNELS', None)
    assert NonlinearDynamics(robot)._kernel is None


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
def test_rk4_is_bit_identical_to_the_generated_python(robot, seed):
    dyn = NonlinearDynamics(robot)
    rk4 = gen.bind(dyn._k)[3]
    rng = random.Random(200 + seed)
    for _ in range(1500):
        state, h, w, g, fy, ft, flags, start = _nonlinear_case(rng)
        args = (h, *state, dyn._rw, *w, *g, fy, ft, *flags, start)
        want = rk4(*args)
        got = kernels.KERNELS.rk4(dyn._k, *args)
        assert bits(got) == bits(want), args


@pytest.mark.parametrize('seed', range(3))
def test_constrained_is_bit_identical_to_the_generated_python(robot, seed):
    dyn = NonlinearDynamics(robot)
    constrained = gen.bind(dyn._k)[2]
    rng = random.Random(300 + seed)
    for _ in range(1500):
        phi, theta = rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6)
        args = (math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta),
                *(rng.uniform(-3, 3) if rng.random() > 0.1 else 0.0 for _ in range(5)),
                rng.uniform(-5, 5), rng.uniform(-2, 2), rng.uniform(-3, 3), rng.uniform(-1, 1),
                rng.random() < 0.5, rng.random() < 0.8, rng.random() < 0.5)
        want = constrained(*args)
        got = kernels.KERNELS.constrained(dyn._k, *args)
        assert bits(got) == bits(want), args


def test_rk4_fails_as_the_python_code_does(robot):
    dyn = NonlinearDynamics(robot)
    rk4 = gen.bind(dyn._k)[3]
    upright = (0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0)
    tilted_inf = (0.0, math.inf, *upright[2:])
    tail = (dyn._rw, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True, True, True, None)
    with pytest.raises(ValueError, match='math domain error'):
        rk4(1e-3, *tilted_inf, *tail)
    with pytest.raises(ValueError, match='math domain error'):
        kernels.KERNELS.rk4(dyn._k, 1e-3, *tilted_inf, *tail)
    zero_mass = tuple(0.0 for _ in dyn._k)   # every mass-matrix entry 0: 1/m44 fails
    with pytest.raises(ZeroDivisionError):
        gen.bind(zero_mass)[3](1e-3, *upright, *tail)
    with pytest.raises(ZeroDivisionError, match='float division by zero'):
        kernels.KERNELS.rk4(zero_mass, 1e-3, *upright, *tail)
    with pytest.raises(TypeError, match='rk4 expects 27 arguments'):
        kernels.KERNELS.rk4(dyn._k, 1e-3, *upright)
    with pytest.raises(TypeError, match='constants'):
        kernels.KERNELS.rk4(dyn._k[:-1], 1e-3, *upright, *tail)


def test_the_committed_c_translation_is_up_to_date():
    """``_threebody.c`` is what the translator makes of today's generated module."""
    from unicycle_plant import kernels_codegen

    fresh = kernels_codegen.generate()
    committed = kernels_codegen.SOURCE_PATH.read_text()
    assert fresh == committed, ('_threebody.c is stale: run '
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
