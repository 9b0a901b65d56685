"""The plant's hot path: the fast forms give the same numbers, bit for bit.

``YawAxisFriction.select`` / ``crossing``, ``Motor.advance_many`` and the unrolled
``SensorSuite.substep`` were rewritten with fewer Python calls per sub-step.  Each is
compared here with the straightforward form it replaced (the references below are the
code as it was before the rewrite, written with the laws' methods), on random states
covering every branch: stuck / sliding contacts, break-away, asymmetric stall, gear high
spot, no friction, external torque.  The in-process and DDS baselines check the same at
the scale of whole runs.
"""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest

from unicycle_model.friction_laws import coulomb
from unicycle_plant.actuators import Motor
from unicycle_plant.dynamics import LinearizedDynamics, RigidBodyState
from unicycle_plant.filters import DiscreteFilter2, butterworth2
from unicycle_plant.friction import (
    PapadopoulosTire,
    TireYawFriction,
    TurntableDriveFriction,
    YawAxisFriction,
    _excess,
)
from unicycle_plant.sensors import SensorSuite


def bits(values: object) -> bytes:
    """Exact bit pattern of a (nested) tuple of floats and bools (-0.0 != 0.0)."""
    if isinstance(values, (tuple, list)):
        return b''.join(bits(v) for v in values)
    if values is None:
        return b'none'
    return struct.pack('<d', float(values))  # type: ignore[arg-type]



# ---- the forms before the rewrite (references)

def reference_select(self: YawAxisFriction, dynamics: LinearizedDynamics,
                     turntable_motor_torque: float, external_yaw: float = 0.0,
                     turntable_angle: float = 0.0,
                     heading: float = 0.0) -> tuple[bool, bool, float, float]:
    yaw, tt = self.yaw, self.turntable
    wheel_speed = dynamics.wheel_speed
    ext = external_yaw
    if yaw.law is not None:
        sy = yaw.law.sliding_level(wheel_speed)
        by = yaw.law.breakaway_level(wheel_speed)
    else:
        sy = by = 0.0
    ttlaw = tt.law
    if not yaw.stuck:
        v = dynamics.yaw_rate
        if v > 0.0:
            yaw.direction = 1.0
        elif v < 0.0:
            yaw.direction = -1.0
    if not tt.stuck:
        v = dynamics.turntable_speed
        if v > 0.0:
            tt.direction = 1.0
        elif v < 0.0:
            tt.direction = -1.0
    if self.papadopoulos is not None:
        fy = self.papadopoulos.torque(dynamics.yaw_rate, wheel_speed, heading)
    else:
        fy = 0.0 if yaw.stuck else -coulomb(sy, yaw.direction)
    if ttlaw is None:
        st = 0.0
    elif isinstance(ttlaw, TurntableDriveFriction):
        st = ttlaw.levels(tt.direction, turntable_motor_torque, turntable_angle)[0]
    else:  # pragma: no cover - only drive-train laws act on the turntable
        st = ttlaw.sliding_level(wheel_speed)
    ft = 0.0 if tt.stuck else -coulomb(st, tt.direction)
    while yaw.stuck or tt.stuck:
        hy, ht = dynamics.hold_torques(turntable_motor_torque, yaw.stuck, tt.stuck,
                                       fy + ext, ft)
        if yaw.stuck:
            hy -= ext
        over_y = _excess(hy, by) if yaw.stuck else 0.0
        if tt.stuck:
            impending = -1.0 if ht > 0.0 else 1.0
            bt = (ttlaw.levels(impending, turntable_motor_torque, turntable_angle)[1]
                  if isinstance(ttlaw, TurntableDriveFriction) else 0.0)
            over_t = _excess(ht, bt)
        else:
            impending = tt.direction
            over_t = 0.0
        if over_y <= 0.0 and over_t <= 0.0:
            if yaw.stuck:
                yaw.torque = hy
            if tt.stuck:
                tt.torque = ht
            break
        if over_y >= over_t:      # release the tire; it slides away from its hold torque
            yaw.stuck = False
            yaw.direction = -1.0 if hy > 0.0 else 1.0
            fy = -coulomb(sy, yaw.direction)
        else:
            tt.stuck = False
            tt.direction = impending
            st = (ttlaw.levels(impending, turntable_motor_torque, turntable_angle)[0]
                  if isinstance(ttlaw, TurntableDriveFriction) else 0.0)
            ft = -coulomb(st, tt.direction)
    if not yaw.stuck:
        yaw.torque = fy
    if not tt.stuck:
        tt.torque = ft
    return yaw.stuck, tt.stuck, (0.0 if yaw.stuck else fy + ext), ft


def reference_crossing(self: YawAxisFriction, yaw_rate_start: float,
                       turntable_speed_start: float, yaw_rate_end: float,
                       turntable_speed_end: float) -> tuple[float, int] | None:
    best: tuple[float, int] | None = None
    for index, contact, v0, v1 in ((0, self.yaw, yaw_rate_start, yaw_rate_end),
                                   (1, self.turntable, turntable_speed_start,
                                    turntable_speed_end)):
        if contact.stuck or contact.law is None:
            continue
        d = contact.direction
        if v1 * d > 0.0:
            continue
        a0 = v0 * d
        fraction = (0.0 if v1 != 0.0 else 1.0) if a0 <= 0.0 else a0 / (a0 - v1 * d)
        if best is None or fraction < best[0]:
            best = (fraction, index)
    return best


def _axis(robot, tire: str, drive: str) -> YawAxisFriction:
    # stiction_ratio 1.5 (config: 1.0) so that break-away and sliding differ
    tire_law = (TireYawFriction(robot.tire.replace(stiction_ratio=1.5), scale=1.3)
                if tire == 'coulomb' else None)
    pap = (PapadopoulosTire(TireYawFriction(robot.tire), 133.0, 21.5, 0.04,
                            robot.wheel.radius, 1.0, 0.0025) if tire == 'papadopoulos' else None)
    drive_law = {
        'none': None,
        'plain': TurntableDriveFriction(robot.turntable_friction),
        'asymmetric': TurntableDriveFriction(robot.turntable_friction, asymmetric=True),
        'high_spot': TurntableDriveFriction(robot.turntable_friction, high_spot_depth=0.4,
                                            high_spot_angle=0.3),
    }[drive]
    return YawAxisFriction(tire_law, drive_law, pap)


def _contacts(axis: YawAxisFriction) -> tuple[object, ...]:
    return tuple((c.stuck, c.direction, c.torque) for c in (axis.yaw, axis.turntable))


@pytest.mark.parametrize('tire', ['coulomb', 'papadopoulos', 'none'])
@pytest.mark.parametrize('drive', ['plain', 'asymmetric', 'high_spot', 'none'])
def test_select_and_crossing_match_the_reference_bit_for_bit(robot, tire, drive):
    rng = np.random.default_rng(13)
    fast, ref = _axis(robot, tire, drive), _axis(robot, tire, drive)
    if tire == 'papadopoulos':
        for axis in (fast, ref):
            assert axis.papadopoulos is not None
            axis.papadopoulos.reset(0.1)
    dyn = LinearizedDynamics(robot)
    outcomes = set()
    for _ in range(600):
        yaw_rate = float(rng.choice([0.0, -0.0, rng.normal(0.0, 0.3)]))
        tt_speed = float(rng.choice([0.0, rng.normal(0.0, 3.0)]))
        dyn.reset(RigidBodyState(roll=float(rng.normal(0, 0.02)),
                                 roll_rate=float(rng.normal(0, 0.2)), yaw_rate=yaw_rate,
                                 wheel_speed=float(rng.choice([0.0, rng.normal(3.0, 2.0)])),
                                 turntable_speed=tt_speed,
                                 turntable_angle=float(rng.uniform(-4, 4))))
        for axis in (fast, ref):          # same modes and directions on both
            # (a contact without a friction law never sticks)
            axis.yaw.stuck = (bool(rng.integers(2)) and axis.yaw.law is not None
                              if axis is fast else fast.yaw.stuck)
            axis.turntable.stuck = (bool(rng.integers(2)) and axis.turntable.law is not None
                                    if axis is fast else fast.turntable.stuck)
            axis.yaw.direction = (float(rng.choice([-1.0, 1.0])) if axis is fast
                                  else fast.yaw.direction)
            axis.turntable.direction = (float(rng.choice([-1.0, 1.0])) if axis is fast
                                        else fast.turntable.direction)
        gamma = float(rng.normal(0.0, 0.2) * rng.choice([0.1, 1.0, 10.0]))
        ext = float(rng.choice([0.0, rng.uniform(-8.0, 8.0)]))   # around the tire levels
        angle, heading = float(rng.uniform(-4, 4)), float(rng.normal(0.0, 0.1))
        got = fast.select(dyn, gamma, ext, angle, heading)
        want = reference_select(ref, dyn, gamma, ext, angle, heading)
        assert bits(got) == bits(want)
        assert bits(_contacts(fast)) == bits(_contacts(ref))
        outcomes.add(got[:2])
        v = [float(x) for x in rng.normal(0.0, 1.0, 4)]
        v[int(rng.integers(4))] = 0.0
        assert bits(fast.crossing(*v)) == bits(reference_crossing(ref, *v))
    if tire == 'coulomb' and drive != 'none':
        assert len(outcomes) == 4          # every mode combination was exercised


@pytest.mark.parametrize('gain', [1.0, 0.6])
@pytest.mark.parametrize('filtered', [True, False])
def test_motor_advance_many_is_advance_repeated(gain, filtered):
    a = Motor('yaw', 1.0, 25.0, 50.0 if filtered else None, 0.0025)
    b = Motor('yaw', 1.0, 25.0, 50.0 if filtered else None, 0.0025)
    for cmd in (0.3, -2.0, 0.05):
        for m in (a, b):
            m.command(cmd)
            m.gain = gain
        want = [a.advance() for _ in range(22)]
        assert bits(b.advance_many(22)) == bits(want)
        assert bits((a.torque, a._x2)) == bits((b.torque, b._x2))


def test_sensor_substep_is_the_filter_step_per_line(robot):
    h = 0.0025
    suite = SensorSuite(robot.sensors, h, noise=False)
    suite.reset((0.01, -0.02, 0.03, 0.004, -0.005, 3.0, 0.5), np.random.default_rng(0))
    flt = DiscreteFilter2(butterworth2(robot.sensors.antialias_hz), h, 'foh')
    x = list(suite._x)
    u = list(suite._u)
    rng = np.random.default_rng(1)
    for _ in range(50):
        signals = tuple(float(v) for v in rng.normal(0.0, 1.0, 7))
        suite.substep(signals)
        for i in range(7):
            x[2 * i], x[2 * i + 1] = flt.step(x[2 * i], x[2 * i + 1], u[i])
        u = list(signals)
        u[2] += suite.bias
        assert bits(suite._x) == bits(x)
        assert bits(suite._u) == bits(u)
    assert not math.isnan(suite.filtered()[0])
