"""Derive the nonlinear three-body unicycle (Kane's method) and generate its numerical code.

``python -m unicycle_model.threebody_derive`` rewrites :mod:`unicycle_model.threebody_generated`;
``python -m unicycle_model.threebody_derive --check`` exits 1 if the committed module differs
from a fresh generation (the test ``test_threebody_generated.py`` does the same in-process).
The derivation and generation take about 5-10 s (sympy 1.14; Kane's equations ~1.5 s, the
trigonometric reduction, coefficient extraction and CSE the rest).

Model (signs of :mod:`unicycle_model.conventions`, REP 103: x forward, y left, z up)
-----------------------------------------------------------------------------------
Three rigid bodies: wheel W, frame F (fork, pitch motor, electronics), turntable T.

Reference frames, each a single right-handed rotation of the previous one:

* ``N`` ground (inertial), ``N.z`` up;
* ``A = N`` rotated by the heading ``psi`` about ``N.z`` (``A.x``: the wheel's rolling
  direction over the floor);
* ``B = A`` rotated by the roll ``phi`` about ``A.x`` (positive: right side down);
  ``B.y`` is the axle, ``B.z`` points from the contact point to the wheel centre;
* ``F = B`` rotated by the frame pitch ``theta`` about ``B.y`` (positive: top forward);
* ``W = F`` rotated by the wheel angle ``alpha`` about ``F.y`` (relative to the frame,
  the wheel tachometer's angle; ``alphadot = Omega``);
* ``T = F`` rotated by the turntable angle ``beta`` about ``F.z`` (relative to the frame).

Generalized coordinates ``q = (psi, phi, theta, alpha, beta)`` plus the contact point
``(x, y)`` on the floor; generalized speeds ``u = qdot`` of the five angles,
``u1 = psidot, u2 = phidot, u3 = thetadot, u4 = alphadot = Omega, u5 = betadot``.

Rolling without slip: the wheel's material point at the contact has zero velocity, so the
wheel centre moves with ``v_Wo = omega_W x (r_w B.z)`` -- this embeds the two nonholonomic
constraints (the third, vertical one is holonomic: the centre is ``r_w`` above the contact
along ``B.z``).  The contact point then moves with ``v_C = r_w (u3 + u4) A.x``, i.e.
``xdot = r_w (thetadot + Omega) cos psi``, ``ydot = r_w (thetadot + Omega) sin psi``
(checked symbolically here).  The five speeds are independent; x and y are ignorable.

Bodies (parameters of :class:`unicycle_model.threebody.ThreeBodyParams`):

* wheel: mass ``m_w`` at the axle, axisymmetric (spin ``I_ws`` about the axle, diametral
  ``I_wd``), radius ``r_w`` -- a thin rolling disk (knife-edge contact);
* frame: mass ``m_f``, centre of mass ``l_f`` above the axle on ``F.z``, principal
  inertias ``I_fx, I_fy, I_fz`` in ``F`` about its centre of mass;
* turntable: mass ``m_t``, centre of mass ``l_t`` above the axle on ``F.z``, axisymmetric
  about ``F.z`` (``I_txy``, spin ``I_tz``), spinning on its bearing by ``beta``.

Because wheel and turntable are axisymmetric, ``alpha`` and ``beta`` do not appear in the
equations; the heading does not either: only ``phi`` and ``theta`` do.

Loads:

* gravity ``-m g N.z`` at each centre of mass;
* pitch motor: ``n_p Gamma_w`` [``Gamma_w`` N*m, pitch-motor shaft, gear 72:1] on the wheel
  about ``F.y``, the reaction on the frame; wheel-joint viscous damping
  ``-c_w alphadot`` likewise;
* yaw motor: ``n_t Gamma_t`` [``Gamma_t`` N*m, yaw-motor shaft, gear 25:1] on the FRAME about
  ``F.z``, the turntable receives ``-n_t Gamma_t`` (the sign of eq 4.100's B = +131.72);
  turntable-joint viscous damping ``-c_t betadot`` and the drive-train Coulomb/stiction
  torque ``T_t`` on the turntable about ``F.z``, reactions on the frame;
* tire-floor yaw friction: the torque ``T_y - f_y psidot`` about the vertical acting on
  the heading frame ``A`` (reaction on the ground).  It is the generalized force of the
  heading coordinate and does no work on any other speed -- the friction of eq 3.8 /
  eq 4.84, ``F(psidot, Omega)`` plus ``f psidot`` in the yaw equation, which is a function
  of the heading rate.  (A pivot torque on the wheel through the contact patch would act
  on the drilling rate ``omega_W . N.z = psidot + (thetadot + Omega) sin phi`` instead; the
  two agree upright, and eq 4.100 -- no roll term in the yaw row -- needs this choice.)

Motor rotors: the rotor inertias enter reflected to their joints, as kinetic energy
``J_p alphadot^2/2`` (``J_p = 72^2 I_rotor,p``) and ``J_y betadot^2/2``
(``J_y = 25^2 I_rotor,y``), exactly as the parameter set (docs/thesis.md) and
:mod:`unicycle_model.longitudinal` / :mod:`unicycle_model.lateral` use them.  Assumption:
the rotors' own gyroscopic moments (spin axes fixed in the frame, cross terms of order
``I_rotor n``) are left out -- they are not in the thesis's model either, and the
parameter set reproduces eq 4.100 without them.

Equations of motion (Kane): ``M(phi, theta) udot = f(phi, theta, u, inputs)``, M 5x5
symmetric positive definite.  Heading and roll are Euler angles (z then x): the model is
singular only at ``phi = +-pi/2`` (wheel lying flat), far beyond a fall.

Validation (tests ``test_threebody_*.py``): linearized about upright rolling at
Omega = 0.5, 2.5, 5 rad/s the roll and yaw rows are eq 4.100 (within its printed
rounding, and equal to :func:`unicycle_model.lateral.lateral_matrices` with the exact
rotor-loss input gain to 1e-6), the longitudinal block is
:func:`unicycle_model.longitudinal.longitudinal_model` (poles +3.53, -3.70, -0.16 rad/s,
eq 2.3 / docs/thesis.md); frictionless energy is conserved; upright rolling is a straight
line and a steady turn a circle; the rolling-disk limit gives the textbook critical speed
``sqrt(g/(3a))`` and lean-oscillation frequency; mirrored initial conditions give mirrored
trajectories; the eigenvalues against wheel speed follow fig 2.3.

Generated code
--------------
Each entry of M and f is reduced modulo ``sin^2 + cos^2 = 1``, expanded into a polynomial in
``sin/cos(phi), sin/cos(theta), u1..u5`` and the inputs; every distinct coefficient (a
function of the parameters only) becomes a constant ``k_i``, computed once by
``constants(...)``; the terms are grouped by products of speeds and the state-dependent
part is reduced by common-subexpression elimination (``sympy.cse``).  The mass-matrix
system is solved in closed form on plain floats, using its structure (checked here):
``M[phi, theta] = M[phi, alpha] = M[theta, beta] = M[alpha, beta] = 0`` and constant
``M[alpha, alpha]``, ``M[beta, beta]`` -- the turntable speed and the (pitch, wheel) pair
are eliminated, then a 2x2 system of heading and roll is solved.  A held speed (locked
contact, prescribed wheel) has zero acceleration and drops out of the solve; the torque
that holds it is ``(M udot - f)_i`` (``constrained``).  ``bind(k)`` returns closures over
the constants: ``mass_forcing``, ``accelerations``, ``constrained`` and ``rk4`` (one
classical Runge-Kutta step with the acceleration code inlined at each stage -- the
plant's hot path, ~30 us per step on the development machine).

Derivation and generation are deterministic (checked under different ``PYTHONHASHSEED``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import sympy as sp
from sympy.physics import mechanics as me
from sympy.printing.pycode import PythonCodePrinter

from .codegen import generator_main

__all__ = ['PARAMETERS', 'INPUTS', 'derive', 'generate', 'main', 'GENERATED_PATH']

#: physical parameters, in the order of ``constants(...)``
PARAMETERS = ('g', 'r_w', 'm_w', 'I_ws', 'I_wd', 'm_f', 'l_f', 'I_fx', 'I_fy', 'I_fz', 'm_t',
              'l_t', 'I_txy', 'I_tz', 'J_p', 'J_y', 'n_p', 'n_t', 'c_w', 'c_t', 'f_y')
#: inputs: pitch-motor torque, yaw-motor torque (motor shafts), tire yaw friction on the
#: heading, drive-train friction on the turntable
INPUTS = ('Gamma_w', 'Gamma_t', 'T_y', 'T_t')
#: trigonometric state symbols and speeds, as the generated functions name them
TRIG = ('sphi', 'cphi', 'sth', 'cth')
SPEEDS = ('u1', 'u2', 'u3', 'u4', 'u5')

GENERATED_PATH = Path(__file__).with_name('threebody_generated.py')


def derive() -> dict[str, Any]:
    """Kane's equations of the three-body unicycle, in plain symbols.

    :returns: ``{'mass': 5x5 Matrix, 'forcing': 5x1 Matrix, 'energy': kinetic + potential,
        'body_rates': frame angular velocity in F axes (3-tuple), 'contact_velocity':
        (xdot, ydot)}``, in the symbols of :data:`PARAMETERS`, :data:`INPUTS`,
        :data:`TRIG`, :data:`SPEEDS` and ``cpsi, spsi``.
    """
    p = dict(zip(PARAMETERS, sp.symbols(' '.join(PARAMETERS))))
    gw, gt, ty, tt = sp.symbols(' '.join(INPUTS))
    g, r_w = p['g'], p['r_w']
    q = me.dynamicsymbols('psi phi theta alpha beta')
    u = me.dynamicsymbols('u1:6')
    psi, phi, theta, alpha, beta = q

    n = me.ReferenceFrame('N')
    a = n.orientnew('A', 'Axis', (psi, n.z))
    b = a.orientnew('B', 'Axis', (phi, a.x))
    f = b.orientnew('F', 'Axis', (theta, b.y))
    w = f.orientnew('W', 'Axis', (alpha, f.y))
    t = f.orientnew('T', 'Axis', (beta, f.z))
    a.set_ang_vel(n, u[0] * n.z)
    b.set_ang_vel(a, u[1] * a.x)
    f.set_ang_vel(b, u[2] * b.y)
    w.set_ang_vel(f, u[3] * f.y)
    t.set_ang_vel(f, u[4] * f.z)

    wo = me.Point('Wo')                       # wheel centre; no slip at the contact
    wo.set_vel(n, w.ang_vel_in(n).cross(r_w * b.z))
    fo = wo.locatenew('Fo', p['l_f'] * f.z)
    fo.v2pt_theory(wo, n, f)
    to = wo.locatenew('To', p['l_t'] * f.z)
    to.v2pt_theory(wo, n, f)

    # axisymmetric wheel and turntable: inertia dyadics written in B and F (alpha, beta drop)
    wheel = me.RigidBody('wheel', wo, w, p['m_w'],
                         (me.inertia(b, p['I_wd'], p['I_ws'], p['I_wd']), wo))
    frame = me.RigidBody('frame', fo, f, p['m_f'],
                         (me.inertia(f, p['I_fx'], p['I_fy'], p['I_fz']), fo))
    turntable = me.RigidBody('turntable', to, t, p['m_t'],
                             (me.inertia(f, p['I_txy'], p['I_txy'], p['I_tz']), to))

    pitch_joint = (p['n_p'] * gw - p['c_w'] * u[3]) * f.y          # on the wheel
    yaw_joint = (-p['n_t'] * gt + tt - p['c_t'] * u[4]) * f.z      # on the turntable
    loads = [(wo, -p['m_w'] * g * n.z), (fo, -p['m_f'] * g * n.z), (to, -p['m_t'] * g * n.z),
             (w, pitch_joint), (f, -pitch_joint), (t, yaw_joint), (f, -yaw_joint),
             (a, (ty - p['f_y'] * u[0]) * n.z)]
    kd = [qi.diff(me.dynamicsymbols._t) - ui for qi, ui in zip(q, u)]
    km = me.KanesMethod(n, q_ind=q, u_ind=u, kd_eqs=kd)
    km.kanes_equations([wheel, frame, turntable], loads)
    mass = km.mass_matrix.copy()
    forcing = km.forcing.copy()
    # reflected rotor inertias: kinetic energy J_p alphadot^2/2 + J_y betadot^2/2
    mass[3, 3] += p['J_p']
    mass[4, 4] += p['J_y']

    # kinetic + potential energy (rotors included), heights above the floor
    kinetic = sum((body.kinetic_energy(n) for body in (wheel, frame, turntable)), sp.S.Zero)
    kinetic += p['J_p'] * u[3] ** 2 / 2 + p['J_y'] * u[4] ** 2 / 2
    height = r_w * b.z.dot(n.z)
    potential = g * (p['m_w'] * height + p['m_f'] * (height + p['l_f'] * f.z.dot(n.z))
                     + p['m_t'] * (height + p['l_t'] * f.z.dot(n.z)))
    rates = f.ang_vel_in(n)
    body_rates = tuple(rates.dot(axis) for axis in (f.x, f.y, f.z))

    # contact point velocity: v_C = v_Wo - d/dt(r_w B.z) in N
    v_contact = wo.vel(n) - (r_w * b.z).dt(n)
    xdot, ydot = (sp.expand(sp.trigsimp(v_contact.dot(axis))) for axis in (n.x, n.y))

    sphi, cphi, sth, cth = sp.symbols(' '.join(TRIG))
    cpsi, spsi = sp.symbols('cpsi spsi')
    speeds = sp.symbols(' '.join(SPEEDS))
    trig = {sp.sin(phi): sphi, sp.cos(phi): cphi, sp.sin(theta): sth, sp.cos(theta): cth,
            sp.sin(psi): spsi, sp.cos(psi): cpsi}
    plain = dict(zip(u, speeds))

    def conv(expr: sp.Expr) -> sp.Expr:
        out = sp.sympify(expr).subs(trig).subs(plain)
        left = out.atoms(sp.Function) | (out.free_symbols & {me.dynamicsymbols._t})
        if left:  # pragma: no cover - derivation invariant
            raise RuntimeError(f'unexpected dependence on {left}')
        return out

    contact = (conv(xdot), conv(ydot))
    want = (r_w * (speeds[2] + speeds[3]) * cpsi, r_w * (speeds[2] + speeds[3]) * spsi)
    if any(sp.expand(got - exp) != 0 for got, exp in zip(contact, want)):  # pragma: no cover
        raise RuntimeError(f'contact-point kinematics {contact} != {want}')
    return {'mass': mass.applyfunc(conv), 'forcing': forcing.applyfunc(conv),
            'energy': conv(kinetic + potential), 'body_rates': tuple(conv(e) for e in body_rates),
            'contact_velocity': contact}


class _Printer(PythonCodePrinter):  # type: ignore[misc]  # sympy is untyped
    """Plain-Python printer: integer powers as products (faster than ``**`` on floats)."""

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:  # noqa: N802
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 2 <= int(exp) <= 4:
            b = self.parenthesize(base, 100)
            return '*'.join([b] * int(exp))
        return str(super()._print_Pow(expr, rational=rational))


def _print(expr: sp.Expr) -> str:
    return str(_Printer({'fully_qualified_modules': False, 'standard': 'python3'}).doprint(expr))


def _reduce_trig(expr: sp.Expr, trig: tuple[sp.Symbol, ...],
                 rest: tuple[sp.Symbol, ...]) -> sp.Expr:
    """Normal form modulo sin^2 + cos^2 = 1 (no sin(phi)^2, no sin(theta)^2): fewer terms."""
    sphi, cphi, sth, cth = trig
    expr = sp.expand(expr)
    if expr == 0:
        return sp.S.Zero
    ideal = [sphi ** 2 + cphi ** 2 - 1, sth ** 2 + cth ** 2 - 1]
    _, rem = sp.reduced(expr, ideal, sphi, sth, cphi, cth, *rest, order='lex')
    return sp.expand(rem)


def _split_constants(exprs: list[sp.Expr], state: tuple[sp.Symbol, ...],
                     coefficients: dict[sp.Expr, sp.Symbol]) -> list[sp.Expr]:
    """Rewrite each expression as sum(+-k_i * monomial(state)); k_i parameter-only."""
    out = []
    for expr in exprs:
        expr = sp.expand(expr)
        if expr == 0:
            out.append(sp.S.Zero)
            continue
        poly = sp.Poly(expr, *state)
        total = sp.S.Zero
        for monom, coeff in poly.terms():
            coeff = sp.factor(coeff)
            sign = 1
            if coeff.could_extract_minus_sign():
                coeff, sign = -coeff, -1
            if coeff.is_Number:
                k = coeff
            else:
                k = coefficients.setdefault(coeff, sp.Symbol(f'k{len(coefficients)}'))
            total += sign * k * sp.Mul(*[s ** e for s, e in zip(state, monom)])
        out.append(total)
    return out


#: Block solve of M a = f for the structure M[1,2] = M[1,3] = M[2,4] = M[3,4] = 0
#: (checked by :func:`generate`): eliminate the turntable speed (4) and the longitudinal
#: pair (2, 3) in closed form, then solve the 2x2 system of heading (0) and roll (1).
#: ``free0`` (heading), ``free23`` (pitch and wheel), ``free4`` (turntable): a held speed
#: has zero acceleration and drops out.
_BLOCK_SOLVE = """\
    if free4:
        r44 = 1.0 / m44
        t04 = m04 * r44
        t14 = m14 * r44
        b00 = m00 - m04 * t04
        b01 = m01 - m04 * t14
        b11 = m11 - m14 * t14
        g0 = f0 - t04 * f4
        g1 = f1 - t14 * f4
    else:
        b00, b01, b11, g0, g1 = m00, m01, m11, f0, f1
    if free23:
        rdet = 1.0 / (m22 * m33 - m23 * m23)
        s2 = (m33 * m02 - m23 * m03) * rdet        # S^-1 c, c = (m02, m03)
        s3 = (m22 * m03 - m23 * m02) * rdet
        b00 -= m02 * s2 + m03 * s3
        g0 -= s2 * f2 + s3 * f3
    if free0:
        rd = 1.0 / (b00 * b11 - b01 * b01)
        a0 = (b11 * g0 - b01 * g1) * rd
        a1 = (b00 * g1 - b01 * g0) * rd
    else:
        a0 = 0.0
        a1 = g1 / b11
    if free23:
        w2 = f2 - m02 * a0
        w3 = f3 - m03 * a0
        a2 = (m33 * w2 - m23 * w3) * rdet
        a3 = (m22 * w3 - m23 * w2) * rdet
    else:
        a2 = a3 = 0.0
    a4 = (f4 - m04 * a0 - m14 * a1) * r44 if free4 else 0.0
"""


def generate() -> str:
    """Source text of :mod:`unicycle_model.threebody_generated` (deterministic)."""
    eq = derive()
    mass, forcing = eq['mass'], eq['forcing']
    trig = tuple(sp.symbols(' '.join(TRIG)))
    speeds = tuple(sp.symbols(' '.join(SPEEDS)))
    inputs = tuple(sp.symbols(' '.join(INPUTS)))
    state = trig + speeds + inputs
    upper = [(i, j) for i in range(5) for j in range(i, 5)]
    for i in range(5):
        for j in range(i):
            if sp.expand(mass[i, j] - mass[j, i]) != 0:  # pragma: no cover - invariant
                raise RuntimeError('mass matrix is not symmetric')
    for i, j in ((1, 2), (1, 3), (2, 4), (3, 4)):        # the block solve relies on these
        if sp.expand(mass[i, j]) != 0:  # pragma: no cover - invariant
            raise RuntimeError(f'mass matrix entry ({i}, {j}) is not zero: {mass[i, j]}')
    # inputs enter linearly, each in one row only (checked; the adapter relies on it)
    jac = forcing.jacobian(list(inputs))
    want = sp.Matrix([[0, 0, 1, 0], [0, 0, 0, 0], [0, 0, 0, 0], [sp.Symbol('n_p'), 0, 0, 0],
                      [0, -sp.Symbol('n_t'), 0, 1]])
    if (jac - want).applyfunc(sp.expand) != sp.zeros(5, 4):  # pragma: no cover - invariant
        raise RuntimeError(f'unexpected input structure {jac}')

    coefficients: dict[sp.Expr, sp.Symbol] = {}
    reduced = [_reduce_trig(e, trig, speeds + inputs)
               for e in [mass[i, j] for i, j in upper] + list(forcing)]
    exprs = _split_constants(reduced, state, coefficients)
    # group by speed monomials (quadratic velocity terms), then eliminate common parts
    monomials = [a * b for n, a in enumerate(speeds) for b in speeds[n:]] + list(speeds)
    exprs = [sp.collect(e, monomials) for e in exprs]
    ksyms = list(coefficients.values())
    kexprs = list(coefficients.keys())

    out: list[str] = []
    w = out.append
    w('"""GENERATED by ``python -m unicycle_model.threebody_derive`` -- do not edit.')
    w('')
    w('Equations of motion of the three-body unicycle (wheel, frame, turntable), derived with')
    w("Kane's method in :mod:`unicycle_model.threebody_derive` (coordinates, frames, signs and")
    w('assumptions are documented there)::')
    w('')
    w('    M(phi, theta) udot = f(phi, theta, u, Gamma_w, Gamma_t, T_y, T_t)')
    w('')
    w('u = (psidot, phidot, thetadot, alphadot = Omega, betadot) [rad/s]; Gamma_w, Gamma_t')
    w('motor-shaft torques [N*m]; T_y tire yaw friction on the heading [N*m]; T_t drive-train')
    w('friction on the turntable [N*m].  Contact point: xdot = r_w (u3 + u4) cos psi,')
    w('ydot = r_w (u3 + u4) sin psi.  Plain floats and :mod:`math` only (hot path):')
    w(':func:`bind` closes the functions over the constants of one parameter set.')
    w('"""')
    w('')
    w('from __future__ import annotations')
    w('')
    w('import math')
    w('')
    w(f'PARAMETERS = {PARAMETERS!r}')
    w(f'N_CONSTANTS = {len(ksyms)}')
    w('')
    w('')
    # ---------------------------------------------------------------- constants
    w(f'def constants({", ".join(PARAMETERS)}):')
    w('    """Parameter-only coefficients ``k`` of the equations (compute once)."""')
    red, kred = sp.cse(kexprs, symbols=sp.numbered_symbols('c'), order='canonical')
    for sym, e in red:
        w(f'    {sym} = {_print(e)}')
    w('    return (')
    for sym, e in zip(ksyms, kred):
        w(f'        {_print(e)},  # {sym}')
    w('    )')
    w('')
    w('')
    # ---------------------------------------------------------------- bound functions
    args = ', '.join(TRIG + SPEEDS + INPUTS)
    red, body = sp.cse(exprs, symbols=sp.numbered_symbols('x'), order='canonical')
    names = [f'm{i}{j}' for i, j in upper] + [f'f{i}' for i in range(5)]
    lower_zero = {'m12', 'm13', 'm24', 'm34'}

    def header(name: str, extra: str, doc: list[str]) -> None:
        w(f'    def {name}({args}{extra}):')
        for line in doc:
            w('        ' + line if line else '')
        for sym, e in red:
            w(f'        {sym} = {_print(e)}')
        for nm, e in zip(names, body):
            if nm not in lower_zero:
                w(f'        {nm} = {_print(e)}')

    def solve() -> None:
        out.extend('    ' + line if line else '' for line in _BLOCK_SOLVE.splitlines())

    w('def bind(k):')
    w('    """The equations of one parameter set: ``(mass_forcing, accelerations, constrained,')
    w('    rk4)``.')
    w('')
    w('    :param k: :func:`constants` of the parameter set.')
    w('    """')
    if ksyms:
        w(f'    ({", ".join(str(s) for s in ksyms)},) = k')
    w('    sin, cos = math.sin, math.cos')
    w('')
    header('mass_forcing', '', [
        '"""Mass matrix (upper triangle, row by row) and forcing vector.',
        '',
        ':returns: ``(m00, m01, m02, m03, m04, m11, ..., m44, f0, ..., f4)``.',
        '"""'])
    w(f'        return ({", ".join("0.0" if nm in lower_zero else nm for nm in names)})')
    w('')
    header('accelerations', ', free0, free23, free4', [
        '"""``udot`` from ``M udot = f``; held speeds (``free*`` false) have udot = 0.',
        '',
        '``free0``: heading rate, ``free23``: pitch rate and wheel speed, ``free4``: turntable',
        'speed (the roll rate is always free).',
        '',
        ':returns: ``(u1dot, ..., u5dot)`` [rad/s^2].',
        '"""'])
    solve()
    w('        return (a0, a1, a2, a3, a4)')
    w('')
    header('constrained', ', free0, free23, free4', [
        '"""As ``accelerations``, plus the generalized force each held speed needs.',
        '',
        ':returns: ``(u1dot, ..., u5dot, h0, h4)``; ``h0``, ``h4`` [N*m] are the torques',
        '    ``(M udot - f)_i`` that keep a held heading rate / turntable speed at zero',
        '    acceleration (0 for a free one).',
        '"""'])
    solve()
    w('        h0 = 0.0 if free0 else m00 * a0 + m01 * a1 + m02 * a2 + m03 * a3 + m04 * a4 - f0')
    w('        h4 = 0.0 if free4 else m04 * a0 + m14 * a1 + m44 * a4 - f4')
    w('        return (a0, a1, a2, a3, a4, h0, h4)')
    w('')
    # one classical RK4 step, the acceleration code inlined at each stage
    w('    def rk4(h, psi, phi, theta, alpha, beta, x, y, u1, u2, u3, u4, u5, r_w, tw0, twm,')
    w('            tw1, gt0, gtm, gt1, T_y, T_t, free0, free23, free4, start=None):')
    w('        """One classical Runge-Kutta step of length ``h`` [s] of the 12-state model.')
    w('')
    w('        Motor torques at the step start, middle and end (``tw*``: pitch, ``gt*``: yaw,')
    w('        N*m motor shaft); friction inputs ``T_y``, ``T_t`` constant; ``r_w`` wheel')
    w('        radius [m] (contact-point kinematics).  Held speeds keep their values.')
    w('        ``start``: the accelerations at the step start if already known (from')
    w('        ``constrained`` with the same state, inputs and flags: identical numbers).')
    w('')
    w('        :returns: the new ``(psi, phi, theta, alpha, beta, x, y, u1, ..., u5)``.')
    w('        """')
    w('        hh = 0.5 * h')
    w('        q0, q1, q2, q3, q4, q5, q6 = psi, phi, theta, alpha, beta, x, y')
    w('        v0, v1, v2, v3, v4 = u1, u2, u3, u4, u5')
    for st in (1, 2, 3, 4):
        if st == 1:
            w('        ps, ph, th, u1, u2, u3, u4, u5 = q0, q1, q2, v0, v1, v2, v3, v4')
            w('        Gamma_w, Gamma_t = tw0, gt0')
        else:
            c = 'hh' if st in (2, 3) else 'h'
            p = st - 1
            w(f'        ps, ph, th = q0 + {c} * s{p}u1, q1 + {c} * s{p}u2, q2 + {c} * s{p}u3')
            w(f'        u1, u2, u3 = v0 + {c} * s{p}a0, v1 + {c} * s{p}a1, v2 + {c} * s{p}a2')
            w(f'        u4, u5 = v3 + {c} * s{p}a3, v4 + {c} * s{p}a4')
            tq = 'twm, gtm' if st in (2, 3) else 'tw1, gt1'
            w(f'        Gamma_w, Gamma_t = {tq}')
        mark = len(out)
        w('        sphi, cphi, sth, cth = sin(ph), cos(ph), sin(th), cos(th)')
        for sym, e in red:
            w(f'        {sym} = {_print(e)}')
        for nm, e in zip(names, body):
            if nm not in lower_zero:
                w(f'        {nm} = {_print(e)}')
        solve()
        if st == 1:         # skip the first evaluation when the caller has it
            stage = out[mark:]
            del out[mark:]
            w('        if start is None:')
            out.extend('    ' + line if line else '' for line in stage)
            w('        else:')
            w('            a0, a1, a2, a3, a4 = start')
        for i in range(5):
            w(f'        s{st}u{i + 1} = u{i + 1}')
        for i in range(5):
            w(f'        s{st}a{i} = a{i}')
        w('        vel = r_w * (u3 + u4)')
        w(f'        s{st}x = vel * cos(ps)')
        w(f'        s{st}y = vel * sin(ps)')
    w('        h6 = h / 6.0')
    for q, name in (('q0', 'u1'), ('q1', 'u2'), ('q2', 'u3'), ('q3', 'u4'), ('q4', 'u5')):
        w(f'        n{q} = {q} + h6 * (s1{name} + 2.0 * (s2{name} + s3{name}) + s4{name})')
    for q, name in (('q5', 'x'), ('q6', 'y')):
        w(f'        n{q} = {q} + h6 * (s1{name} + 2.0 * (s2{name} + s3{name}) + s4{name})')
    for i in range(5):
        w(f'        nv{i} = v{i} + h6 * (s1a{i} + 2.0 * (s2a{i} + s3a{i}) + s4a{i})')
    w('        return (nq0, nq1, nq2, nq3, nq4, nq5, nq6, nv0, nv1, nv2, nv3, nv4)')
    w('')
    w('    return mass_forcing, accelerations, constrained, rk4')
    w('')
    w('')
    # ---------------------------------------------------------------- energy, body rates
    w(f'def energy({", ".join(PARAMETERS)}, {", ".join(TRIG)}, {", ".join(SPEEDS)}):')
    w('    """Kinetic (rotors included) + potential energy [J], height zero at the floor."""')
    red, (e_body,) = sp.cse([eq['energy']], symbols=sp.numbered_symbols('x'), order='canonical')
    for sym, e in red:
        w(f'    {sym} = {_print(e)}')
    w(f'    return {_print(e_body)}')
    w('')
    w('')
    w(f'def body_rates({", ".join(TRIG)}, u1, u2, u3):')
    w('    """Frame angular velocity in frame axes (rate gyros): roll, pitch, yaw [rad/s]."""')
    rates = [sp.collect(sp.expand(e), sp.symbols('u1 u2 u3')) for e in eq['body_rates']]
    w(f'    return ({", ".join(_print(e) for e in rates)})')
    return '\n'.join(out) + '\n'


def main(argv: list[str] | None = None) -> int:
    """Write (or with ``--check`` compare) the generated module
    (:func:`unicycle_model.codegen.generator_main`)."""
    return generator_main(generate, GENERATED_PATH, (__doc__ or '').splitlines()[0], argv)


if __name__ == '__main__':  # pragma: no cover
    raise SystemExit(main())
