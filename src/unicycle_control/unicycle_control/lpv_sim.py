"""Small LPV lateral simulator: the eq 4.85 model under a prescribed wheel speed Omega(t).

This is the thesis's chapter-4 simulation setting (fig 4.13-4.15): the linear lateral
model ``[phidot, phi, psidot]`` plus heading ``psi``, wheel speed a prescribed function
of time (the longitudinal loop is not simulated), no friction, no sensor noise.  The
controller is a real :class:`~unicycle_control.lateral.LateralController` core, called
once per sample period with ZOH output; the plant is integrated by RK4 with ``substeps``
steps per period using the exact ``Omega(t)`` at every stage.

:func:`thesis_robot` returns a copy of the robot with the yaw torque limit raised (the
thesis's simulations are linear: no saturation) and optionally a different controller
sample rate.  :func:`growth_rate` turns a trajectory into a decay/growth exponent.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np

from unicycle_model.lateral import lateral_matrices
from unicycle_model.params import RobotParams
from unicycle_model.signals import Measurement, Setpoint

if TYPE_CHECKING:
    from .lateral import LateralController

__all__ = ['LpvRun', 'simulate', 'thesis_robot', 'growth_rate', 'sinusoid', 'first_order']

#: Default initial state ``[phidot, phi, psidot, psi]`` of :func:`simulate`: 1 deg of roll.
_X0 = (0.0, math.radians(1.0), 0.0, 0.0)


def thesis_robot(robot: RobotParams, torque_limit: float = 100.0,
                 sample_rate: float | None = None) -> RobotParams:
    """``robot`` with the yaw torque limit ``torque_limit`` [N*m motor shaft] and, if given,
    the controller sample rate ``sample_rate`` [Hz]."""
    act = dataclasses.replace(robot.actuators, yaw_torque_limit=float(torque_limit))
    out = dataclasses.replace(robot, actuators=act)
    if sample_rate is not None:
        out = dataclasses.replace(out, sensors=dataclasses.replace(out.sensors,
                                                                   sample_rate=sample_rate))
    return out


def sinusoid(mean: float, amplitude: float, freq_hz: float) -> Callable[[float], float]:
    """``Omega(t) = mean + amplitude sin(2 pi f t)`` [rad/s] (fig 4.14-4.15)."""
    w = 2.0 * math.pi * freq_hz
    return lambda t: mean + amplitude * math.sin(w * t)


def first_order(start: float, end: float, tau: float) -> Callable[[float], float]:
    """``Omega(t) = end + (start - end) exp(-t/tau)`` [rad/s] (fig 4.13, eq 4.121)."""
    return lambda t: end + (start - end) * math.exp(-t / tau)


@dataclass(frozen=True)
class LpvRun:
    """One simulated run, sampled at the controller instants t_k.

    :param t: times [s]; :param x: (n, 4) ``[phidot, phi, psidot, psi]``;
    :param u: torque [N*m motor shaft]; :param omega: Omega(t_k) [rad/s];
    :param x_used: (n, 3) state the inner law used (the estimate for lti_lqg);
    :param fell: ``True`` if |roll| exceeded the fall limit (run stopped there).
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    omega: np.ndarray
    x_used: np.ndarray
    fell: bool


def simulate(robot: RobotParams, controller: LateralController,
             omega_fn: Callable[[float], float], duration: float,
             x0: Sequence[float] = _X0, *,
             heading_ref: float = 0.0, substeps: int = 8,
             fall_limit: float = 1.0) -> LpvRun:
    """Run ``controller`` (a LateralController core) against eq 4.85 under ``omega_fn``.

    :param robot: physical parameters (model, sample period).
    :param controller: object with ``reset()``, ``step(Measurement, Setpoint) -> float`` and
        ``state_estimate``.
    :param omega_fn: ``t -> Omega`` [rad/s].
    :param duration: [s]; :param x0: initial ``[phidot, phi, psidot, psi]``;
    :param heading_ref: heading setpoint [rad]; :param substeps: RK4 steps per period;
    :param fall_limit: |roll| [rad] that ends the run.
    """
    period = robot.sample_period_s
    n = int(round(duration / period))
    a0, b = lateral_matrices(robot, 0.0)
    a1, _ = lateral_matrices(robot, 1.0)
    da = a1 - a0                      # A(Omega) = a0 + Omega * da (eq 4.85 is affine)
    b = b[:, 0]
    h = period / substeps

    def deriv(tt: float, x: np.ndarray, u: float) -> np.ndarray:
        a = a0 + omega_fn(tt) * da
        d = np.empty(4)
        d[:3] = a @ x[:3] + b * u
        d[3] = x[2]
        return d

    controller.reset(float(x0[3]))
    x = np.array(x0, dtype=float)
    ts = np.empty(n)
    xs = np.empty((n, 4))
    us = np.empty(n)
    ws = np.empty(n)
    xu = np.empty((n, 3))
    fell = False
    k = 0
    for k in range(n):
        t = k * period
        w = omega_fn(t)
        m = Measurement(roll_rate=x[0], pitch_rate=0.0, yaw_rate=x[2], roll=x[1], pitch=0.0,
                        wheel_speed=w, turntable_speed=0.0)
        u = float(controller.step(m, Setpoint(wheel_speed=w, heading=heading_ref)))
        ts[k], xs[k], us[k], ws[k] = t, x, u, w
        xu[k] = controller.state_estimate
        if abs(x[1]) > fall_limit or not np.all(np.isfinite(x)):
            fell = True
            break
        tt = t
        for _ in range(substeps):
            k1 = deriv(tt, x, u)
            k2 = deriv(tt + 0.5 * h, x + 0.5 * h * k1, u)
            k3 = deriv(tt + 0.5 * h, x + 0.5 * h * k2, u)
            k4 = deriv(tt + h, x + h * k3, u)
            x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            tt += h
    m_ = k + 1
    return LpvRun(ts[:m_], xs[:m_], us[:m_], ws[:m_], xu[:m_], fell)


def growth_rate(run: LpvRun, window: float = 2.0) -> float:
    """Exponent [1/s] of the envelope of ``|[phidot, phi, psidot]|``: log of the peak in
    the last ``window`` seconds over the peak in the first, per second between them.
    ``+inf`` when the run fell.  Negative: decaying (stable); positive: growing."""
    if run.fell:
        return math.inf
    nrm = np.linalg.norm(run.x[:, :3], axis=1)
    t = run.t
    first = nrm[t <= t[0] + window]
    last = nrm[t >= t[-1] - window]
    span = (t[-1] - window) - t[0]
    lo = max(float(np.max(first)), 1e-300)
    hi = max(float(np.max(last)), 1e-300)
    return cast(float, math.log(hi / lo) / span)
