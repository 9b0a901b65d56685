"""Longitudinal controller core: LQ servo on wheel speed with pitch stabilization.

Structure of eq 2.3-2.4 (lead network on the torque path, wheel-speed error integrator),
designed by :func:`unicycle_control.longitudinal_design.design_longitudinal` at
construction.  :meth:`LongitudinalController.step` is plain float arithmetic.
"""

from __future__ import annotations

import math

import numpy as np

from unicycle_model.params import RobotParams
from unicycle_model.signals import Measurement, Setpoint

from .longitudinal_design import LongitudinalDesign, design_longitudinal
from .params import LongitudinalParams

__all__ = ['LongitudinalController']


class LongitudinalController:
    """Pitch-motor torque from wheel speed, pitch rate and pitch, servoing wheel speed.

    ``Gamma = -K [v, Omega, thetadot, theta, e] + N Omega_ref`` (lead state v, error
    integral ``e = integral(Omega - Omega_ref)``), applied torque
    ``u = Gamma + (p - z0) v`` saturated to ``robot.actuators.pitch_torque_limit``.

    Anti-windup: ``|e|`` is clamped to ``params.integrator_limit`` and does not integrate
    while the output saturates in the direction the error would push it; the lead state is
    advanced with the torque actually applied.

    Tachometer at its A/D rail (``robot.sensors.wheel_speed_limit``, 5.7 rad/s, ch 5): a
    reading at the rail only says that the wheel turns at least that fast.  Taken as the
    speed, it biases the error low (the noise above the rail is clipped away), the
    integrator winds the wheel faster than the rail, and the loop no longer sees it: 600 s
    at 5.7 rad/s fell after two minutes with the wheel running away.  While the reading is
    at the rail the speed is instead the one-step prediction of the design's discrete
    plant (``A_d``, ``B_d``: last step's speed, measured pitch rate and pitch, applied
    torque), never below the rail.  The thesis's robot had no such guard; it says its top
    speed was set by this saturation (ch 5).  Below the rail nothing changes.

    :param robot: physical parameters.
    :param params: design parameters (``longitudinal.`` in ``config/control.yaml``).
    """

    def __init__(self, robot: RobotParams, params: LongitudinalParams) -> None:
        self._params = params
        self._design = design_longitudinal(robot, params)
        k = self._design.gain
        self._k_lead, self._k_speed, self._k_rate, self._k_pitch, self._k_int = (
            float(x) for x in k)
        self._n = self._design.reference_gain
        self._pole = params.lead_pole
        self._lead_out = params.lead_pole - params.lead_zero
        self._period = self._design.period
        self._limit = robot.actuators.pitch_torque_limit
        self._int_limit = params.integrator_limit
        self._sp_min = params.speed_setpoint_min
        self._sp_max = params.speed_setpoint_max
        self._rail = robot.sensors.wheel_speed_limit
        a_row = self._design.plant_a[0]
        self._a_speed, self._a_rate, self._a_pitch = (float(x) for x in a_row)
        self._b_speed = float(self._design.plant_b[0, 0])
        self.reset()

    # ----------------------------------------------------------------- read-only design
    @property
    def design(self) -> LongitudinalDesign:
        """The full design (matrices, gains, poles)."""
        return self._design

    @property
    def gain(self) -> np.ndarray:
        """LQR gain K (5,), read-only, for ``[v, Omega, thetadot, theta, e]``."""
        return self._design.gain

    @property
    def reference_gain(self) -> float:
        """Reference feedforward N [N*m per rad/s]."""
        return self._n

    @property
    def closed_loop_poles(self) -> np.ndarray:
        """Designed closed-loop poles (z-plane), read-only."""
        return self._design.closed_loop_poles

    # ----------------------------------------------------------------- state
    @property
    def lead_state(self) -> float:
        """Lead-network state v [N*m]."""
        return self._v

    @property
    def integrator(self) -> float:
        """Wheel-speed error integral e [rad]."""
        return self._e

    @property
    def saturated(self) -> bool:
        """``True`` when the last output was clipped to the torque limit."""
        return self._saturated

    @property
    def speed_predicted(self) -> bool:
        """``True`` when the last step's wheel speed was predicted: tachometer at its rail."""
        return self._predicted

    @property
    def speed_used(self) -> float:
        """Wheel speed the last step used [rad/s]: the reading, or the prediction at the rail."""
        return self._speed

    @property
    def fault(self) -> str:
        """Why the last step held its previous output (``''`` when it did not)."""
        return self._fault

    @property
    def fault_count(self) -> int:
        """Number of steps that held their output since :meth:`reset`."""
        return self._fault_count

    def reset(self) -> None:
        """Zero the lead state, the integrator and the held output."""
        self._v = 0.0
        self._e = 0.0
        self._last = 0.0
        self._saturated = False
        self._fault = ''
        self._fault_count = 0
        self._predicted = False
        self._speed = math.nan   # speed used at the last step (nan: none yet)
        self._rate = 0.0
        self._pitch = 0.0

    # ----------------------------------------------------------------- step
    def step(self, meas: Measurement, setpoint: Setpoint) -> float:
        """One control period.

        :param meas: measurement at this sample (uses wheel_speed, pitch_rate, pitch).
        :param setpoint: wheel_speed [rad/s] is clamped to the configured setpoint range.
        :returns: pitch-motor torque [N*m, motor shaft], within ``+-pitch_torque_limit``;
            on a non-finite input the previous output is held and :attr:`fault` says why.
        """
        speed = meas.wheel_speed
        rate = meas.pitch_rate
        pitch = meas.pitch
        ref = setpoint.wheel_speed
        if not (math.isfinite(speed) and math.isfinite(rate) and math.isfinite(pitch)
                and math.isfinite(ref)):
            return self._hold(f'non-finite input: wheel_speed={speed!r}, pitch_rate={rate!r}, '
                              f'pitch={pitch!r}, setpoint.wheel_speed={ref!r}')
        if ref < self._sp_min:
            ref = self._sp_min
        elif ref > self._sp_max:
            ref = self._sp_max
        rail = self._rail
        predicted = (speed >= rail or speed <= -rail) and math.isfinite(self._speed)
        if predicted:
            pred = (self._a_speed * self._speed + self._a_rate * self._rate
                    + self._a_pitch * self._pitch + self._b_speed * self._last)
            speed = (pred if pred > rail else rail) if speed > 0.0 else (
                pred if pred < -rail else -rail)
        v = self._v
        gamma = (self._n * ref - self._k_lead * v - self._k_speed * speed - self._k_rate * rate
                 - self._k_pitch * pitch - self._k_int * self._e)
        u = gamma + self._lead_out * v
        if not math.isfinite(u):  # pragma: no cover - finite inputs and gains give finite u
            return self._hold('non-finite torque computed')
        limit = self._limit
        saturated = u > limit or u < -limit
        out = limit if u > limit else (-limit if u < -limit else u)
        # integrator with conditional integration (no windup into the saturation)
        de = self._period * (speed - ref)
        if not (saturated and -self._k_int * de * u > 0.0):
            e = self._e + de
            lim = self._int_limit
            self._e = lim if e > lim else (-lim if e < -lim else e)
        # lead state advanced with the Gamma that produced the applied torque
        self._v = self._pole * v + (out - self._lead_out * v)
        self._saturated = saturated
        self._fault = ''
        self._last = out
        self._predicted = predicted
        self._speed = speed
        self._rate = rate
        self._pitch = pitch
        return out

    def _hold(self, reason: str) -> float:
        self._fault = reason
        self._fault_count += 1
        return self._last
