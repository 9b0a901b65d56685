"""Derive the linear longitudinal (pitch) model and generate its numerical code.

``python -m unicycle_model.longitudinal_derive --write`` rewrites
:mod:`unicycle_model.longitudinal_generated`; ``--check`` exits 1 if the committed module
differs from a fresh generation (``test_longitudinal_generated.py`` does the same
in-process).  Build/test time only: sympy is not imported at run time.

Model: a planar wheeled inverted pendulum, Lagrange's method
(:mod:`sympy.physics.mechanics`), linearized about upright.

* wheel: mass ``m_w`` [kg], spin inertia ``I_w`` [kg*m^2] about the axle, radius
  ``r_w`` [m], rolling without slip (axle at ``x = r_w (theta + alpha)``);
* body = frame + turntable, rigid together: mass ``m_b`` [kg], centre of mass ``l_b`` [m]
  above the axle, pitch inertia ``I_b`` [kg*m^2] about the axle;
* pitch-motor rotor reflected to the wheel-frame joint, ``J_r = n_p^2 I_rotor``
  [kg*m^2] (kinetic energy ``J_r alphadot^2 / 2``);
* viscous damping ``c`` [N*m*s/rad] between wheel and frame;
* motor torque ``n_p Gamma_w`` on the wheel about +y, the reaction on the frame
  (``n_p`` = 72, ``Gamma_w`` [N*m] at the pitch-motor shaft); gravity ``g`` [m/s^2].

Generalized coordinates ``q = [alpha, theta]`` (wheel angle relative to the frame, pitch;
rad)::

    M qddot + D qdot + K q = Bq Gamma_w

Generated code
--------------
The four matrices are printed entry by entry with the printer :func:`sympy.lambdify`
uses for ``modules='numpy'`` (:class:`sympy.printing.numpy.NumPyPrinter`, lambdify's
settings), so the generated function evaluates the same expression trees in the same
operation order as the former run-time ``lambdify`` -- bit-identical floats.
:func:`generate` checks that the printed matrices are, character for character, the body
of ``lambdify``'s own source; the tests compare the values at random parameter points
with ``==``.  Why the generated code is bit-identical:
``docs/design.md#packages-and-their-rules``; the start-up time it saved over sympy at run
time: ``docs/history.md#the-plant-period``.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from pathlib import Path
from typing import Any

import sympy as sp
from sympy.physics import mechanics as me
from sympy.printing.numpy import NumPyPrinter

from .codegen import generator_main

__all__ = ['GENERATED_PATH', 'MATRICES', 'PARAMETERS', 'derive', 'generate', 'lambdified',
           'main']

#: physical parameters, in the order of ``longitudinal_generated.matrices(...)``
PARAMETERS = ('m_w', 'r_w', 'I_w', 'm_b', 'l_b', 'I_b', 'J_r', 'c', 'n_p', 'g')
#: the derived matrices, in the order :func:`derive` returns them
MATRICES = ('mass', 'damping', 'stiffness', 'input_gain')

GENERATED_PATH = Path(__file__).with_name('longitudinal_generated.py')

#: the printer settings of :func:`sympy.lambdify` (sympy 1.14, ``modules='numpy'``)
_LAMBDIFY_SETTINGS = {'fully_qualified_modules': False, 'inline': True,
                      'allow_unknown_functions': True, 'user_functions': {}}


def derive() -> list[sp.Matrix]:
    """Lagrange's equations of the planar model, linearized about upright.

    :returns: ``[M, D, K, Bq]`` as sympy matrices in the symbols :data:`PARAMETERS`
        (M, D, K 2x2; Bq 2x1).
    """
    m_w, r_w, i_w, m_b, l_b, i_b, j_r, c, n_p, g = sp.symbols(' '.join(PARAMETERS))
    gamma = sp.Symbol('Gamma_w')
    alpha, theta = me.dynamicsymbols('alpha theta')
    alphad, thetad = me.dynamicsymbols('alpha theta', 1)

    ground = me.ReferenceFrame('N')
    body_frame = ground.orientnew('B', 'Axis', (theta, ground.y))       # pitch about +y
    wheel_frame = body_frame.orientnew('W', 'Axis', (alpha, body_frame.y))  # relative to frame
    origin = me.Point('O')
    origin.set_vel(ground, 0)
    axle = origin.locatenew('A', r_w * (theta + alpha) * ground.x + r_w * ground.z)  # no slip
    axle.set_vel(ground, axle.pos_from(origin).dt(ground))
    body_com = axle.locatenew('Gb', l_b * body_frame.z)
    body_com.v2pt_theory(axle, ground, body_frame)

    wheel = me.RigidBody('wheel', axle, wheel_frame, m_w,
                         (me.inertia(wheel_frame, 0, i_w, 0), axle))
    # I_b is about the axle: centroidal = I_b - m_b l_b^2
    body = me.RigidBody('body', body_com, body_frame, m_b,
                        (me.inertia(body_frame, 0, i_b - m_b * l_b ** 2, 0), body_com))
    for rb in (wheel, body):
        rb.potential_energy = rb.mass * g * rb.masscenter.pos_from(origin).dot(ground.z)
    lagrangian = me.Lagrangian(ground, wheel, body) + j_r * alphad ** 2 / 2  # reflected rotor

    joint_torque = (n_p * gamma - c * alphad) * ground.y   # on the wheel, reaction on frame
    loads = [(wheel_frame, joint_torque), (body_frame, -joint_torque)]
    lm = me.LagrangesMethod(lagrangian, [alpha, theta], forcelist=loads, frame=ground)
    lm.form_lagranges_equations()

    q, qd = [alpha, theta], [alphad, thetad]
    upright = {alpha: 0, theta: 0, alphad: 0, thetad: 0}
    mass = lm.mass_matrix.subs(upright)
    forcing = lm.forcing
    damping = -forcing.jacobian(qd).subs(upright)
    stiffness = -forcing.jacobian(q).subs(upright)
    inp = forcing.jacobian([gamma]).subs(upright)
    return [mass, damping, stiffness, inp]


def lambdified(matrices: list[sp.Matrix] | None = None) -> Callable[..., list[Any]]:
    """The former run-time path: ``sympy.lambdify(PARAMETERS, [M, D, K, Bq], 'numpy')``.

    :param matrices: the output of :func:`derive` (derived when omitted).
    :returns: a function of the :data:`PARAMETERS` returning four numpy arrays.
    """
    exprs = derive() if matrices is None else matrices
    fn: Callable[..., list[Any]] = sp.lambdify(sp.symbols(' '.join(PARAMETERS)), exprs,
                                               modules='numpy')
    return fn


def _printer() -> NumPyPrinter:
    return NumPyPrinter(dict(_LAMBDIFY_SETTINGS, user_functions={}))


def generate() -> str:
    """Derive and return the source text of :mod:`unicycle_model.longitudinal_generated`.

    :raises RuntimeError: if the printed matrices are not exactly the expressions of
        ``lambdify``'s generated source (a sympy version that prints differently).
    """
    matrices = derive()
    printer = _printer()
    # the printed matrices must be lambdify's own text (same expressions, same order)
    whole = f'return [{", ".join(printer.doprint(m) for m in matrices)}]'
    lambdify_source = inspect.getsource(lambdified(matrices))
    if whole not in lambdify_source:
        raise RuntimeError('the NumPyPrinter text differs from lambdify\'s source:\n'
                           f'{whole}\nnot in\n{lambdify_source}')

    out: list[str] = []
    w = out.append
    w('"""GENERATED by ``python -m unicycle_model.longitudinal_derive --write`` -- do not edit.')
    w('')
    w('Linear longitudinal (pitch) model about upright, derived with Lagrange\'s method in')
    w(':mod:`unicycle_model.longitudinal_derive` (model, signs and assumptions documented')
    w('there)::')
    w('')
    w('    M qddot + D qdot + K q = Bq Gamma_w,    q = [alpha, theta] [rad]')
    w('')
    w('Regenerate with ``python -m unicycle_model.longitudinal_derive --write`` (sympy needed at')
    w('build/test time only); ``--check`` compares.  Printed with lambdify\'s NumPyPrinter: the')
    w('same floats as ``sympy.lambdify`` of the derivation.  Plain numpy, no sympy.')
    w('"""')
    w('')
    w('from __future__ import annotations')
    w('')
    w('from typing import TYPE_CHECKING')
    w('')
    w('from numpy import array')
    w('')
    w('if TYPE_CHECKING:')
    w('    from numpy import float64')
    w('    from numpy.typing import NDArray')
    w('')
    w(f'PARAMETERS = {PARAMETERS!r}')
    w('')
    w('')
    w('def matrices(')
    w(f'    {": float, ".join(PARAMETERS)}: float,')
    w(') -> tuple[NDArray[float64], NDArray[float64], NDArray[float64], NDArray[float64]]:')
    w('    """``(M, D, K, Bq)`` as float arrays (M, D, K 2x2; Bq 2x1).')
    w('')
    w('    Parameters [SI]: wheel mass m_w [kg], radius r_w [m], spin inertia I_w [kg*m^2];')
    w('    body mass m_b [kg], centre-of-mass height above the axle l_b [m], pitch inertia')
    w('    about the axle I_b [kg*m^2]; reflected rotor inertia J_r [kg*m^2]; wheel-joint')
    w('    damping c [N*m*s/rad]; pitch gear ratio n_p [-]; gravity g [m/s^2].')
    w('    Units of the result: M [kg*m^2], D [N*m*s/rad], K [N*m/rad], Bq [N*m per N*m].')
    w('    """')
    for name, mat in zip(MATRICES, matrices):
        rows = [f'[{", ".join(printer.doprint(mat[i, j]) for j in range(mat.cols))}]'
                for i in range(mat.rows)]
        w(f'    {name} = array([')
        for row in rows:
            w(f'        {row},')
        w('    ], dtype=float)')
    w(f'    return {", ".join(MATRICES)}')
    return '\n'.join(out) + '\n'


def main(argv: list[str] | None = None) -> int:
    """Write (or with ``--check`` compare) the generated module
    (:func:`unicycle_model.codegen.generator_main`)."""
    return generator_main(generate, GENERATED_PATH, (__doc__ or '').splitlines()[0], argv)


if __name__ == '__main__':  # pragma: no cover
    raise SystemExit(main())
