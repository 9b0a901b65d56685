"""What holds for the MRAC laws as implemented: the discrete gain limit and P of eq 3.59.

* The discrete limit.  With the error reset every sample (eq 3.97, z = 1) the Coulomb
  update is a one-step gradient on the eq 3.12 residual; its error contracts by
  :func:`unicycle_friction.mrac.coulomb_contraction` per sample and the loop is stable only
  below :func:`unicycle_friction.mrac.coulomb_gain_limit`.  :func:`gain_limits` gives each
  MRAC law's limit for a parameter set, :func:`configured_gains` every Coulomb gain that
  config/friction.yaml and the scenarios set (the test asserts each is inside its limit).
* P of eq 3.59.  The full-lateral law's update ``xi_dot = -Gamma L' B' P e`` (eq 3.61)
  weighs the error by the third row of P, the solution of ``A_m' P + P A_m = -Q``
  (eq 3.59) with A_m the chapter's closed loop (eq 3.49: the lateral model of eq 4.84-4.85
  closed with the eq 2.6-2.8 gains; with heading and its integral as eq 3.48's five-state
  vector, the outer gains of :func:`unicycle_control.lateral_design.design_outer_gains`).
  :func:`lyapunov_p` solves it with :func:`scipy.linalg.solve_continuous_lyapunov`.

Command: ``python -m unicycle_experiments.mrac_analysis [--write-docs]`` prints (or writes
into docs/thesis.md) the generated blocks ``gain_limits`` and ``lyapunov_p``;
:func:`check_block` re-derives them.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from unicycle_control.lateral_design import design_outer_gains, thesis_inner_gains
from unicycle_control.params import LateralParams
from unicycle_friction.compensator import CompensatorParams, FrictionCompensator
from unicycle_friction.mrac import coulomb_contraction
from unicycle_model.lateral import lateral_coefficients, lateral_matrices
from unicycle_model.params import RobotParams
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim.inprocess import node_paramset

from .doc_blocks import write_block

__all__ = ['MRAC_METHODS', 'ConfiguredGain', 'robot_params', 'friction_params', 'gain_limits',
           'configured_gains', 'lyapunov_p', 'block_text', 'check_block', 'main']

#: The MRAC laws (``friction.method``) whose Coulomb gain has a discrete limit.
MRAC_METHODS = ('mrac_yaw', 'mrac_lateral', 'mrac_turntable')
#: The speeds [rad/s] at which P of eq 3.59 is tabulated.
P_SPEEDS = (3.3, 4.0)
#: Where the blocks of this module live.
DOC_PAGE = Path('docs') / 'thesis.md'
_COMMAND = 'python -m unicycle_experiments.mrac_analysis --write-docs'


def robot_params() -> RobotParams:
    """The plant's physical parameters (config/robot.yaml)."""
    return node_paramset(default_params_files(), 'plant', RobotParams, 'robot')


def friction_params(overrides: dict[str, object] | None = None) -> CompensatorParams:
    """``friction.*`` of config/friction.yaml with flat overrides applied."""
    flat = {k: v for k, v in (overrides or {}).items() if k.startswith('friction.')}
    return node_paramset(default_params_files(), 'friction_compensator', CompensatorParams,
                         'friction', flat)


def gain_limits(params: CompensatorParams | None = None,
                robot: RobotParams | None = None, gain: str = 'gain') -> dict[str, float]:
    """The discrete limit of ``friction.mrac.<gain>`` under each MRAC law for this
    parameter set [N*m*kg*m^2/rad]: the law's ``gain_limit`` (the Coulomb gain; the
    Papadopoulos gains per unit regressor, :data:`GAINS`) or, for ``turntable_gain``,
    ``mrac_turntable``'s ``turntable_gain_limit`` (NaN for the laws without it)."""
    robot = robot or robot_params()
    params = params or friction_params()
    out = {}
    for method in MRAC_METHODS:
        comp = FrictionCompensator(params.replace(method=method), robot.drive.yaw_gear_ratio,
                                   robot.actuators.yaw_torque_limit, robot)
        name = 'turntable_gain_limit' if gain == 'turntable_gain' else 'gain_limit'
        out[method] = float(getattr(comp.law, name, math.nan))
    return out


#: The gains the limits cover: the Coulomb level's, the Papadopoulos estimates' per unit
#: regressor (the factor is then ``1 - (gain_k1 alpha^2 + gain_k2 (psidot/Omega)^2)
#: dT^2/(I_law I_p)``: the same limit on ``gain_k1 alpha^2 + gain_k2 (psidot/Omega)^2``)
#: and the drive-train level's (``mrac_turntable``, coupled with the Coulomb level:
#: :func:`unicycle_friction.mrac.turntable_contraction`).
GAINS = ('gain', 'gain_k1', 'gain_k2', 'turntable_gain')


@dataclass(frozen=True)
class ConfiguredGain:
    """An adaptation gain some configuration sets.

    :param source: ``config/friction.yaml`` or ``scenario <name>``
    :param name: ``friction.mrac.<name>`` (one of :data:`GAINS`)
    :param gain: its value [N*m*kg*m^2/rad per unit regressor^2]
    :param limits: the MRAC laws' limits with that configuration
    """

    source: str
    name: str
    gain: float
    limits: dict[str, float]


def _scenario_names() -> list[str]:
    config = Path(default_params_files()[0]).parent
    return sorted(p.stem for p in (config / 'scenarios').glob('*.yaml'))


def configured_gains() -> list[ConfiguredGain]:
    """config/friction.yaml's :data:`GAINS` and every scenario's that sets one (with the
    scenario's other ``friction.*`` values, which the limit may depend on)."""
    robot = robot_params()
    base = friction_params()
    out = [ConfiguredGain('config/friction.yaml', g, getattr(base.mrac, g),
                          gain_limits(base, robot, g)) for g in GAINS]
    for name in _scenario_names():
        values = resolve_scenario(name).node_params.get('friction_compensator', {})
        set_here = [g for g in GAINS if f'friction.mrac.{g}' in values]
        if set_here:
            p = friction_params(dict(values))
            out.extend(ConfiguredGain(f'scenario {name}', g, getattr(p.mrac, g),
                                      gain_limits(p, robot, g)) for g in set_here)
    return out


def lyapunov_p(omega: float, robot: RobotParams | None = None, states: int = 3,
               q: float = 1.0) -> np.ndarray:
    """P of eq 3.59, ``A_m' P + P A_m = -q I``, on the chapter's closed loop at ``omega``.

    :param omega: wheel speed [rad/s].
    :param states: 3 (``[roll rate, roll, yaw rate]``, eq 4.84) or 5 (eq 3.48's vector with
        heading and its integral, the outer gains of the controller's design).
    :returns: P (states x states), symmetric positive definite.
    :raises ValueError: when ``states`` is not 3 or 5.
    """
    robot = robot or robot_params()
    a, b = lateral_matrices(robot, omega)
    k_in = thesis_inner_gains(omega)
    if states == 3:
        a_m = a - b @ k_in[None, :]
    elif states == 5:
        lat = node_paramset(default_params_files(), 'lateral_controller', LateralParams,
                            'lateral')
        sched = design_outer_gains(robot, lat)
        k = np.r_[k_in, np.polyval(sched.heading_coeffs, omega),
                  np.polyval(sched.integrator_coeffs, omega)]
        a5 = np.zeros((5, 5))
        a5[:3, :3] = a
        a5[3, 2] = 1.0
        a5[4, 3] = 1.0
        b5 = np.zeros((5, 1))
        b5[:3] = b
        a_m = a5 - b5 @ k[None, :]
    else:
        raise ValueError(f'lyapunov_p: states = {states!r}, expected 3 or 5')
    return np.asarray(solve_continuous_lyapunov(a_m.T, -q * np.eye(states)))


# ------------------------------------------------------------------ documentation

def _limits_text() -> str:
    robot = robot_params()
    c = lateral_coefficients(robot)
    dt = robot.sample_period_s
    slope = 1.0 - coulomb_contraction(1.0, dt, c.m22, c.m22)
    lines = [f'Per-sample factor with I_law = I_p = m22 = {c.m22:.4f} kg·m² and '
             f'Δt = 1/{1 / dt:.1f} s: λ = 1 − {slope:.4f} γ; the error decays monotonically '
             f'for γ < {1 / slope:.1f} and at all for γ < {2 / slope:.1f}.', '',
             '| configuration | gain | value | '
             + ' | '.join(f'limit `{m}`' for m in MRAC_METHODS)
             + ' | value / smallest limit |',
             '|---|---|---:|' + '---:|' * len(MRAC_METHODS) + '---:|']
    for g in configured_gains():
        lim = [g.limits[m] for m in MRAC_METHODS]
        finite = [x for x in lim if math.isfinite(x)]
        lines.append(f'| {g.source} | `{g.name}` | {g.gain:g} | '
                     + ' | '.join(f'{x:.1f}' if math.isfinite(x) else '–' for x in lim)
                     + f' | {100 * g.gain / min(finite):.0f} % |')
    return '\n'.join(lines) + '\n'


def _p_text() -> str:
    robot = robot_params()
    c = lateral_coefficients(robot)
    lines = ['| Ω [rad/s] | states | third row of P (Q = I) | B3·P33 [1/(kg·m²)] | '
             'B3·P33 · m22 |', '|---:|---:|---|---:|---:|']
    for omega in P_SPEEDS:
        for n in (3, 5):
            row = lyapunov_p(omega, robot, n)[2]
            b3p33 = c.n_t / c.m22 * row[2]
            lines.append(f'| {omega:g} | {n} | [{", ".join(f"{x:.3g}" for x in row)}] | '
                         f'{b3p33:.2f} | {b3p33 * c.m22:.2f} |')
    return '\n'.join(lines) + '\n'


_BLOCKS = {'gain_limits': _limits_text, 'lyapunov_p': _p_text}


def block_text(name: str) -> str:
    """The body of generated block ``name`` (``gain_limits`` or ``lyapunov_p``).

    :raises KeyError: for an unknown block.
    """
    return _BLOCKS[name]()


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """Re-derive block ``name`` and compare it with the documented ``body`` (exact: the
    block is computed, not measured; ``fast`` changes nothing, it is cheap).

    :returns: the problems (empty: the page agrees with the code).
    """
    if name not in _BLOCKS:
        return [f'{DOC_PAGE}: block mrac_analysis:{name}: unknown block']
    derived = block_text(name)
    if derived.strip() == body.strip():
        return []
    doc, new = body.strip().splitlines(), derived.strip().splitlines()
    diff = [f'documented {a!r}, derived {b!r}' for a, b in zip(doc, new) if a != b]
    if len(doc) != len(new):
        diff.append(f'{len(doc)} documented lines, {len(new)} derived')
    return [f'{DOC_PAGE}: block unicycle_experiments.mrac_analysis:{name}: ' + d for d in diff]


def main(argv: Sequence[str] | None = None) -> int:
    """Print the blocks, or write them into docs/thesis.md (``--write-docs``)."""
    ap = argparse.ArgumentParser(prog='mrac_analysis', description=__doc__.splitlines()[0])
    ap.add_argument('--write-docs', action='store_true',
                    help=f'rewrite the blocks in {DOC_PAGE}')
    ap.add_argument('--root', type=Path, default=Path('.'), help='repository root')
    args = ap.parse_args(argv)
    for name in _BLOCKS:
        text = block_text(name)
        if args.write_docs:
            write_block(args.root / DOC_PAGE, f'unicycle_experiments.mrac_analysis:{name}', text)
        else:
            print(f'## {name}\n{text}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
